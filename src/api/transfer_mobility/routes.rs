//! `POST /transfer-mobility/line`.

use axum::extract::{Request, State};
use axum::response::Response;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use crate::api::http::body_problems::{BodyProblems, JsonBodyProblems};
use crate::api::http::csv::json_number;
use crate::api::http::problem::{ApiError, Problem};
use crate::api::input::prediction::dto::{PredictRequest, PredictResponse};
use crate::api::input::spectrum::spectra_csv;
use crate::api::pooled_work::respond::respond_json_or_csv;
use crate::api::state::AppState;
use crate::api::transfer_mobility::dto::{LineMobilityRequest, LineMobilityResponse};
use crate::api::transfer_mobility::line;

pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new()
        .routes(routes!(line_transfer_mobility))
        .routes(routes!(predict_transfer_mobility))
}

/// Line-source transfer mobility TM_L from hammer impacts.
///
/// `impacts` (default): impacts along the track at any spacing; TM_L = 10·lg Σ w_i·10^(TM_P,i/10)
/// with trapezoidal weights w_i (metres) from the impact positions, representing the line from the
/// first to the last impact. `regression` (FTA/FRA detailed procedure): impacts at several
/// distances; each band's TM_P is fitted against lg(distance) (degree 1 or 2, least squares) and
/// the fit integrated over a line of `line_length_m` centred opposite the receiver.
#[utoipa::path(
    post,
    path = "/transfer-mobility/line",
    tag = "transfer mobility",
    request_body(content = LineMobilityRequest, content_type = "application/json",
        examples(
            ("impacts" = (summary = "Impacts along the line", value = json!(crate::api::examples::line_impacts_request()))),
            ("regression" = (summary = "Regression over distance", value = json!(crate::api::examples::line_regression_request()))),
        )),
    responses(
        (status = 200, description = "TM_L per band, the length of line it represents, and the fit; with `Accept: text/csv`, the bands as a table (`frequency_hz,level_db,reference`)",
            content(
                (LineMobilityResponse = "application/json", examples(
                    ("impacts" = (summary = "Impacts along the line", value = json!(crate::api::examples::answers::line_impacts()))),
                    ("regression" = (summary = "Regression over distance", value = json!(crate::api::examples::answers::line_regression()))))),
                (String = "text/csv", example = json!(crate::api::examples::answers::LINE_IMPACTS_CSV)))),
        JsonBodyProblems,
        (status = 422, description = "Too few impacts or points, duplicate positions, bad distances, unknown references", body = Problem, content_type = "application/problem+json"),
        BodyProblems,
    )
)]
pub async fn line_transfer_mobility(
    State(state): State<AppState>,
    request: Request,
) -> Result<Response, ApiError> {
    respond_json_or_csv(&state, request, line::compute, |answer| {
        spectra_csv(&[], &[(Vec::new(), &answer.line_transfer_mobility)])
    })
    .await
}

/// Line-source transfer mobility TM_L predicted by the 2.5-D track–ground model.
///
/// A track (`ballasted` or `slab` with any paper Table 2 parameter overridden, or `none`: a load on
/// the bare ground) on a homogeneous or layered visco-elastic ground; a harmonic vertical load on
/// the rails; |TM_L(y)|² = (1/2π)∫|ṽ(k_x, y)|²dk_x at each receiver distance y. Band values are
/// energy means over several frequencies per band (or the centre only). Also returns the rail
/// receptance and every parameter used. Identical requests are answered from a cache (`cached`).
/// Seconds of CPU for a full 1–250 Hz spectrum; the work runs in the worker pool.
#[utoipa::path(
    post,
    path = "/transfer-mobility/predict",
    tag = "transfer mobility",
    request_body(content = PredictRequest, content_type = "application/json",
        examples(
            ("ballasted" = (summary = "Ballasted track of Table 2 on the medium soil, three distances", value = json!(crate::api::examples::predict_request()))),
            ("layered" = (summary = "Slab track on a soft layer over stiffer ground, 10–80 Hz", value = json!(crate::api::examples::predict_layered_request()))),
        )),
    responses(
        (status = 200, description = "TM_L per band per distance, rail receptance, the parameters used; with `Accept: text/csv`, the bands as a table (`distance_m,frequency_hz,level_db,reference`)",
            content(
                (PredictResponse = "application/json", examples(
                    ("ballasted" = (summary = "Ballasted track of Table 2 on the medium soil, three distances", value = json!(crate::api::examples::answers::predict_ballasted()))),
                    ("layered" = (summary = "Slab track on a soft layer over stiffer ground, 10–80 Hz", value = json!(crate::api::examples::answers::predict_layered()))))),
                (String = "text/csv", example = json!(crate::api::examples::answers::PREDICT_LAYERED_CSV)))),
        JsonBodyProblems,
        (status = 422, description = "Unphysical or out-of-range parameters, parameters of another track type, bad distances or bands", body = Problem, content_type = "application/problem+json"),
        BodyProblems,
    )
)]
pub(crate) async fn predict_transfer_mobility(
    State(state): State<AppState>,
    request: Request,
) -> Result<Response, ApiError> {
    let cache = state.model_cache.clone();
    let budget = state.model_budget(&request);
    respond_json_or_csv(
        &state,
        request,
        move |request: &PredictRequest| {
            crate::api::model_runs::prediction::compute(request, &cache, &budget)
        },
        |answer| {
            let spectra: Vec<_> = (answer.transfer_mobilities.iter())
                .map(|d| (vec![json_number(d.distance_m)], &d.line_transfer_mobility))
                .collect();
            spectra_csv(&["distance_m"], &spectra)
        },
    )
    .await
}
