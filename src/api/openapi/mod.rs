//! The router with its OpenAPI document, assembled from one `OpenApiRouter` per resource.

use axum::Router;
use utoipa::OpenApi;
use utoipa_axum::router::OpenApiRouter;

use crate::api::{
    catalogue, force_density, ground, input, jobs, levels, ops, spectra, studies,
    transfer_mobility, tvi,
};

mod api_keys;
mod flat_one_of;
mod job_operations;
mod negotiation;
pub mod ordered_json;
mod request_examples;
mod spectrum_examples;
use crate::api::state::AppState;

#[derive(OpenApi)]
#[openapi(
    info(
        title = "tvi-service",
        description = "Classifies railway vehicles by the ground-borne vibration and noise they cause, \
with the track-independent vehicle indicator (TVI) of SILVARSTAR (Ntotsios, Thompson, Reumers, Nélain, \
Degrande, Bouvet). From one-third-octave velocity levels of train passages and line-source transfer \
mobilities it computes force densities, TVI_1 (W_m-weighted vibration in a nominal building) and TVI_2 \
(A-weighted ground-borne noise in it), and classifies and ranks vehicles by their differences to a \
reference vehicle. Force densities can also be predicted from vehicle parameters (the paper's \
numerical route), so that designs can be compared before they run.\n\nEvery error is `application/problem+json` (RFC 9457) with `errors`, a list of \
JSON pointers into the request and what is wrong at each.",
        license(name = "MIT OR Apache-2.0", identifier = "MIT OR Apache-2.0"),
    ),
    tags(
        (name = "tvi", description = "Force densities, indicators, classes and rankings"),
        (name = "transfer mobility", description = "Line-source transfer mobilities from hammer impacts, and predicted by the track–ground model"),
        (name = "ground", description = "A site's ground identified from its measured transfer mobilities (and its Rayleigh-wave dispersion)"),
        (name = "spectra", description = "Narrowband data to one-third-octave bands"),
        (name = "vehicles", description = "Force densities predicted from vehicle parameters; vehicle and unevenness presets"),
        (name = "studies", description = "The robustness of a ranking across sites (the paper's Table 5)"),
        (name = "buildings", description = "Vibration and noise in buildings at any site; the building catalogue"),
        (name = "profiles", description = "Weighting profiles: nominal track, soil, distance and building"),
        (name = "jobs", description = "Model requests computed in the background (`Prefer: respond-async`): state, progress, answer, cancelling"),
        (name = "operations", description = "Health and problem types"),
    )
)]
struct ApiDoc;

/// Every route of the API, with the OpenAPI document describing them.
pub(crate) fn api_router() -> OpenApiRouter<AppState> {
    OpenApiRouter::with_openapi(ApiDoc::openapi())
        .merge(tvi::routes::router())
        .merge(transfer_mobility::routes::router())
        .merge(ground::routes::router())
        .merge(spectra::routes::router())
        .merge(catalogue::profiles::router())
        .merge(force_density::routes::router())
        .merge(catalogue::vehicles::router())
        .merge(studies::routes::router())
        .merge(levels::routes::router())
        .merge(catalogue::buildings::router())
        .merge(jobs::routes::router())
        .merge(ops::health::router())
        .merge(ops::metrics::router())
}

/// The routes and the OpenAPI document.
/// A problem+json answer of the document, described by `description`.
fn problem_response(description: &str) -> utoipa::openapi::RefOr<utoipa::openapi::Response> {
    use utoipa::openapi::{Content, Ref, RefOr, ResponseBuilder};
    RefOr::T(
        ResponseBuilder::new()
            .description(description)
            .content(
                crate::api::http::problem::PROBLEM_JSON,
                Content::new(Some(Ref::from_schema_name("Problem"))),
            )
            .build(),
    )
}

use ordered_json::OrderedJson;

pub fn split() -> (Router<AppState>, utoipa::openapi::OpenApi) {
    let (router, mut document) = api_router().split_for_parts();
    api_keys::declare(&mut document);
    job_operations::declare(&mut document);
    negotiation::declare(&mut document);
    crate::api::http::exclusive_fields::declare(
        &mut document,
        &[
            &input::vehicles::VEHICLE_SOURCES,
            &input::measurements::MEASUREMENT_SOURCES,
            &input::vehicle_model::dto::WAVELENGTH_SPECTRUM_VALUES,
        ],
    );
    (router, document)
}

/// `document` as served and committed: serialised, with what utoipa's types cannot carry.
pub fn finished(document: &utoipa::openapi::OpenApi) -> OrderedJson {
    let text = document.to_json().expect("the OpenAPI document serialises");
    let mut json: OrderedJson = serde_json::from_str(&text).expect("utoipa writes JSON");
    spectrum_examples::declare(&mut json);
    flat_one_of::declare(&mut json);
    request_examples::declare(&mut json);
    json
}

/// The OpenAPI document as committed in `openapi/openapi.json` (pretty-printed, trailing newline).
pub fn document_json() -> String {
    let (_, document) = split();
    let mut json = serde_json::to_string_pretty(&finished(&document))
        .expect("the OpenAPI document serialises");
    json.push('\n');
    json
}
