//! The router with its OpenAPI document, assembled from one `OpenApiRouter` per resource.

use axum::Router;
use utoipa::OpenApi;
use utoipa_axum::router::OpenApiRouter;

use super::routes;
use crate::state::AppState;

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
        license(name = "MIT OR Apache-2.0"),
    ),
    tags(
        (name = "tvi", description = "Force densities, indicators, classes and rankings"),
        (name = "transfer mobility", description = "Line-source transfer mobilities from hammer impacts"),
        (name = "spectra", description = "Narrowband data to one-third-octave bands"),
        (name = "vehicles", description = "Force densities predicted from vehicle parameters; vehicle and unevenness presets"),
        (name = "buildings", description = "Vibration and noise in buildings at any site; the building catalogue"),
        (name = "profiles", description = "Weighting profiles: nominal track, soil, distance and building"),
        (name = "operations", description = "Health and problem types"),
    )
)]
struct ApiDoc;

/// Every route of the API, with the OpenAPI document describing them.
pub fn api_router() -> OpenApiRouter<AppState> {
    OpenApiRouter::with_openapi(ApiDoc::openapi())
        .merge(routes::tvi::router())
        .merge(routes::transfer_mobility::router())
        .merge(routes::spectra::router())
        .merge(routes::profiles::router())
        .merge(routes::force_density::router())
        .merge(routes::vehicles::router())
        .merge(routes::studies::router())
        .merge(routes::levels::router())
        .merge(routes::buildings::router())
        .merge(routes::health::router())
        .merge(routes::metrics::router())
}

/// The routes and the OpenAPI document.
pub fn split() -> (Router<AppState>, utoipa::openapi::OpenApi) {
    let (router, mut document) = api_router().split_for_parts();
    declare_api_keys(&mut document);
    (router, document)
}

/// The bearer API-key scheme of `--api-keys` (`src/auth.rs`), on every operation that needs a key
/// when keys are configured, with its 401 and 403 answers: Swagger UI shows *Authorize* and
/// generated clients send the key. A service started without keys asks for none, so the key is
/// optional in the contract (`security: [{bearer: []}, {}]`).
fn declare_api_keys(document: &mut utoipa::openapi::OpenApi) {
    use utoipa::openapi::security::{
        HttpAuthScheme, HttpBuilder, SecurityRequirement, SecurityScheme,
    };
    use utoipa::openapi::{Content, Ref, RefOr, ResponseBuilder};
    document
        .components
        .get_or_insert_with(Default::default)
        .add_security_scheme(
            "bearer",
            SecurityScheme::Http(
                HttpBuilder::new()
                    .scheme(HttpAuthScheme::Bearer)
                    .description(Some(
                        "An API key of the service (`--api-keys`, `--api-keys-file`), as \
                         `Authorization: Bearer <key>`; needed only where the service was started \
                         with keys.",
                    ))
                    .build(),
            ),
        );
    let problem = |description: &str| -> RefOr<utoipa::openapi::Response> {
        RefOr::T(
            ResponseBuilder::new()
                .description(description)
                .content(
                    crate::api::problem::PROBLEM_JSON,
                    Content::new(Some(Ref::from_schema_name("Problem"))),
                )
                .build(),
        )
    };
    for (path, item) in document.paths.paths.iter_mut() {
        if crate::auth::is_public(path) {
            continue;
        }
        let operations = [
            &mut item.get,
            &mut item.post,
            &mut item.put,
            &mut item.delete,
            &mut item.patch,
        ];
        for operation in operations.into_iter().flatten() {
            operation.security = Some(vec![
                SecurityRequirement::new("bearer", Vec::<String>::new()),
                SecurityRequirement::default(),
            ]);
            let responses = &mut operation.responses.responses;
            responses
                .entry("401".into())
                .or_insert_with(|| problem("The service has API keys and the request sent none"));
            responses
                .entry("403".into())
                .or_insert_with(|| problem("The API key is not one the service accepts"));
        }
    }
}

/// The OpenAPI document as committed in `openapi/openapi.json` (pretty-printed, trailing newline).
pub fn document_json() -> String {
    let (_, document) = split();
    let mut json = document
        .to_pretty_json()
        .expect("the OpenAPI document serialises");
    json.push('\n');
    json
}
