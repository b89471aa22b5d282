//! `POST /ground/identify`.

use axum::extract::{Request, State};
use axum::response::Response;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use crate::api::http::body_problems::{BodyProblems, JsonBodyProblems};
use crate::api::http::problem::{ApiError, Problem};
use crate::api::input::ground_identification::dto::{IdentifyRequest, IdentifyResponse};
use crate::api::pooled_work::respond::respond_json;
use crate::api::state::AppState;

pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(identify_ground))
}

/// The ground whose TM_L, predicted with the site's own track, fits the site's measured TM_L.
///
/// For vehicles measured at different sites to be compared as at one (method §6), each force
/// density is transposed with the site's model, and the model needs the site's ground, which
/// nobody who measured a train knows: what they have is TM_L at a few distances from the hammer
/// tests of Eq. 1. This fits a homogeneous ground (S-wave speed, Poisson's ratio, damping; density
/// fixed) or layers over a half-space to them, least squares of the levels in dB weighted by each
/// band's standard deviation: a homogeneous ground profiled over Poisson's ratio, a layered one by
/// a quasi-random design and CMA-ES, each refined by Levenberg–Marquardt on the model at the band
/// centres corrected to band averages, and reported with the full band average. Each parameter has
/// its linearised 95 % interval; warnings name a parameter the data do not identify, a fit at a
/// bound, and bands the model cannot reach. The same request gives the same answer bit for bit;
/// identical requests are answered from the cache (`cached`). Seconds (a homogeneous ground) to a
/// minute (layers) of CPU: send it as a job (`Prefer: respond-async`) to follow its progress.
#[utoipa::path(
    post,
    path = "/ground/identify",
    tag = "ground",
    request_body(content = IdentifyRequest, content_type = "application/json",
        examples(
            ("soft_soil" = (summary = "TM_L of a soft soil under the Table 2 track at 8, 16 and 32 m", value = json!(crate::api::examples::ground_identify_request()))),
        )),
    responses(
        (status = 200, description = "The fitted ground (in the shape `POST /transfer-mobility/predict` takes), each parameter's interval, the misfit per distance and band, TM_L at the asked distances, warnings", 
            content((IdentifyResponse = "application/json", examples(
                ("soft_soil" = (summary = "TM_L of a soft soil under the Table 2 track at 8, 16 and 32 m", value = json!(crate::api::examples::answers::ground_identify()))))))),
        JsonBodyProblems,
        (status = 422, description = "TM_L no ground gives (at or above 0 dB, or rising with distance in every band), a layered model from one distance, too few bands for the parameters, bands above 250 Hz, bad distances, bounds or fixed values; an identification estimated to outlast the request timeout (send it as a job)", body = Problem, content_type = "application/problem+json"),
        BodyProblems,
    )
)]
pub(crate) async fn identify_ground(
    State(state): State<AppState>,
    request: Request,
) -> Result<Response, ApiError> {
    let cache = state.model_cache.clone();
    let budget = state.model_budget(&request);
    respond_json(&state, request, move |body| {
        crate::api::ground::compute::compute_json(&body, &cache, &budget)
    })
    .await
}
