//! `POST /force-density/predict`.

use axum::extract::{Request, State};
use axum::response::Response;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use crate::api::force_density::compute::compute_json;
use crate::api::force_density::dto::ForceDensityRequest;
use crate::api::force_density::dto::ForceDensityResponse;
use crate::api::http::body_problems::{BodyProblems, JsonBodyProblems};
use crate::api::http::problem::{ApiError, Problem};
use crate::api::pooled_work::respond::respond_json;
use crate::api::state::AppState;

pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(predict_force_density))
}

/// Force density predicted from vehicle parameters (the paper's numerical route, §4–5).
///
/// A train of identical vehicles (`vehicle`: a preset of `GET /vehicles/presets` with any
/// parameter overridden, as a 10-DOF, 3-DOF-per-axle or wheelset model) runs at `speed_km_h` over
/// the combined track unevenness and wheel roughness. Axle forces follow from
/// F = −(A_vehicle + A_track + A_contact)⁻¹·r, with the vehicle's receptance matrix at its axles,
/// linearised Hertz contact, and the track's receptance from the 2.5-D track–ground model of the
/// `site` (as in `POST /transfer-mobility/predict`; default the nominal site) including the
/// coupling of all the train's axles through the track. The force density is
/// L_F = 10·lg(Σ_j F_j²/L) per band (axles incoherent), 1–250 Hz. The track's receptance is
/// computed once per site (seconds) and cached; a vehicle then takes milliseconds.
#[utoipa::path(
    post,
    path = "/force-density/predict",
    tag = "vehicles",
    request_body(content = ForceDensityRequest, content_type = "application/json",
        examples(
            ("intercity" = (summary = "Paper T1: intercity coach at 100 km/h on the nominal site", value = json!(crate::api::examples::force_density_request()))),
            ("heavier wheelsets on soft pads" = (summary = "Paper T3 on site S2, with the passage level at 16 m", value = json!(crate::api::examples::force_density_soft_pads_request()))),
        )),
    responses(
        (status = 200, description = "Force density, axle forces, receptances, the parameters used", content((ForceDensityResponse = "application/json", examples(
            ("intercity" = (summary = "Paper T1: intercity coach at 100 km/h on the nominal site", value = json!(crate::api::examples::answers::force_density_intercity()))),
            ("heavier wheelsets on soft pads" = (summary = "Paper T3 on site S2, with the passage level at 16 m", value = json!(crate::api::examples::answers::force_density_soft_pads()))))))),
        JsonBodyProblems,
        (status = 422, description = "Unknown preset, a parameter that does not enter the model, unphysical values, a speed out of range, unevenness that does not cover the wavelengths the speed needs (each band named), a site without a track", body = Problem, content_type = "application/problem+json"),
        BodyProblems,
    )
)]
pub(crate) async fn predict_force_density(
    State(state): State<AppState>,
    request: Request,
) -> Result<Response, ApiError> {
    let cache = state.model_cache.clone();
    let budget = state.model_budget(&request);
    respond_json(&state, request, move |body| {
        compute_json(&body, &cache, &budget)
    })
    .await
}
