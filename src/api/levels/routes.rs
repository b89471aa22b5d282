//! `POST /levels`.

use axum::extract::{Request, State};
use axum::http::header;
use axum::response::Response;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use crate::api::http::body_problems::{BodyProblems, JsonBodyProblems};
use crate::api::http::negotiation::AnswerFormat;
use crate::api::http::problem::{ApiError, Problem};
use crate::api::levels::compute::{compute_json, compute_report};
use crate::api::levels::dto::{LevelsRequest, LevelsResponse};
use crate::api::pooled_work::respond::{respond_json, respond_typed};
use crate::api::state::AppState;

pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(building_levels))
}

/// Vibration and ground-borne noise in buildings at the caller's sites (paper §7, Table 6).
///
/// Each vehicle's force density (from `measurements`, given as `force_density`, or predicted from a
/// `model`, by default on the nominal site: the paper combines "the same force densities" with
/// every site) is combined per band with each situation's line-source transfer mobility at each
/// distance (the 2.5-D track–ground model, computed once per site and distance set and cached)
/// and with its building's terms: floor velocity L_v = L_F + TM_L + 146.0206 + C_b^vib (dB re 5e-8
/// m/s) and room noise L_p = L_v + C_b4 (dB re 2e-5 Pa). The overall levels are W_m-weighted over
/// 1–80 Hz and A-weighted over 1–250 Hz, so at the nominal site, 16 m and building `nominal` they
/// are TVI_1 and TVI_2 of profile `nominal` (v4; with `vibration_weighting` `wm_velocity`, of
/// `nominal@3`). Differences are to the reference vehicle in the
/// same situation and distance; with `criteria`, every level is checked against the FTA impact
/// criteria and DIN 4150-2. Sites not yet cached are estimated together and refused up front
/// when they would outlast the request timeout.
#[utoipa::path(
    post,
    path = "/levels",
    tag = "buildings",
    request_body(content = LevelsRequest, content_type = "application/json",
        examples(
            ("nominal and soft soil" = (summary = "T1 and T6 at 16 m on the nominal site and on the soft soil, with criteria", value = json!(crate::api::examples::levels_request()))),
            ("paper table 6" = (summary = "T1–T6 at the paper's situations W1–W6, 8, 16 and 32 m", value = json!(crate::api::examples::paper_table_6_request()))),
        )),
    responses(
        (status = 200, description = "Levels per situation, distance and vehicle; with `Accept: text/html`, a self-contained printable report (inputs, each situation's site, building and levels with differences to the reference vehicle, figures, warnings, the service version and the SHA-256 of the request in the JSON Canonicalization Scheme, RFC 8785)",
            content(
                (LevelsResponse = "application/json", example = json!(crate::api::examples::answers::levels())),
                (String = "text/html", example = json!(crate::api::examples::answers::LEVELS_REPORT)),
            )),
        JsonBodyProblems,
        (status = 422, description = "No vehicle or more than 50, no situation or more than the limit (default 10), duplicate ids, a situation without distances or with more than the limit (default 10) or a repeated one, an unknown building id, a vehicle with none or several of measurements, force_density and model, bad vehicles or sites (as in POST /tvi and POST /transfer-mobility/predict), new sites estimated to outlast the request timeout together", body = Problem, content_type = "application/problem+json"),
        BodyProblems,
    )
)]
pub(crate) async fn building_levels(
    State(state): State<AppState>,
    request: Request,
) -> Result<Response, ApiError> {
    let accept = request.headers().get(header::ACCEPT);
    let format = AnswerFormat::from_accept_among(
        accept.and_then(|v| v.to_str().ok()),
        &[AnswerFormat::Json, AnswerFormat::Html],
    );
    let catalogue = state.catalogue()?;
    let cache = state.model_cache.clone();
    let budget = state.model_budget(&request);
    let limits = state.limits;
    if format == AnswerFormat::Html {
        return respond_typed(&state, request, format.content_type(), move |body| {
            compute_report(&body, &catalogue, &cache, &budget, limits)
        })
        .await;
    }
    respond_json(&state, request, move |body| {
        compute_json(&body, &catalogue, &cache, &budget, limits)
    })
    .await
}
