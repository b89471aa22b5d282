//! `POST /tvi`.

use axum::extract::{Query, Request, State};
use axum::response::Response;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use super::pooled::{json_response, receive_json, respond_streamed};
use crate::api::dto::tvi_request::{TviQuery, TviRequest};
use crate::api::dto::tvi_response::TviAnswer;
use crate::api::json_body::parse_json;
use crate::api::parse::ProfileSources;
use crate::api::problem::{ApiError, Problem};
use crate::api::tvi::{answer, may_need_models};
use crate::state::AppState;

pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(compute_tvi))
}

/// Force densities, both indicators, classes and rankings of the vehicles.
///
/// Each vehicle gives measurements (velocity level and line transfer mobility at the same
/// receiver; one or more passages or receivers) or a force density. The force density
/// L_F = L_v − TM_L − 146.0206 dB is weighted with the profile's W_F,1 (1–80 Hz) and W_F,2
/// (1–250 Hz) and summed into TVI_1 (dB(W_m) re 5e-8 m/s) and TVI_2 (dB(A) re 2e-5 Pa); vehicles
/// are classified by ΔTVI against the reference vehicle and ranked by ascending TVI.
#[utoipa::path(
    post,
    path = "/tvi",
    tag = "tvi",
    params(TviQuery),
    request_body(content = TviRequest, content_type = "application/json", example = json!(crate::api::examples::tvi_request())),
    responses(
        (status = 200, description = "Indicators, classes and rankings: a TviResponse (`detail` full or standard) or a TviSummary (`detail` summary)", body = TviAnswer),
        (status = 400, description = "Malformed JSON, a wrong type or an unknown field; an unknown query parameter or `detail` value", body = Problem, content_type = "application/problem+json"),
        (status = 408, description = "The body did not arrive within the body-read timeout (default 10 s)", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body over the size limit (default 32 MiB)", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Content type is not JSON", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Values that cannot be computed: every offending field is listed; `detail` different in the body and the query", body = Problem, content_type = "application/problem+json"),
        (status = 503, description = "Workers busy and queue full, or the request timeout (default 30 s) passed; retry after `Retry-After` seconds", body = Problem, content_type = "application/problem+json",
            headers(("Retry-After" = u64, description = "Seconds to wait"))),
    )
)]
pub async fn compute_tvi(
    State(state): State<AppState>,
    request: Request,
) -> Result<Response, ApiError> {
    let Query(query) = Query::<TviQuery>::try_from_uri(request.uri()).map_err(|rejection| {
        ApiError::WrongType {
            detail: format!("query string: {}", rejection.body_text()),
            pointer: String::new(),
        }
    })?;
    let (catalog, limits) = (state.catalog()?, state.limits);
    let (model_cache, model_budget) = (state.model_cache.clone(), state.model_budget());
    let body = receive_json(&state, request).await?;
    // A small request without models is computed here, on the I/O thread: it costs tens of
    // microseconds, less than handing it to a worker and back (BENCHMARKS.md).
    let parsed: Option<TviRequest> = if body.bytes.len() <= INLINE_BODY_BYTES {
        Some(parse_json(&body.bytes)?)
    } else {
        None
    };
    if let Some(request) = parsed.as_ref().filter(|r| !may_need_models(r)) {
        let sources = ProfileSources {
            catalog: &catalog,
            model_cache: &model_cache,
            model_budget,
        };
        let answer = answer(request, sources, limits, query.detail)?;
        return Ok(json_response(serde_json::to_vec(&answer).map_err(|e| {
            ApiError::Internal(format!("serialising the response: {e}"))
        })?));
    }
    respond_streamed(&state, body, move |bytes, out| {
        let request = match parsed {
            Some(request) => request,
            None => parse_json(&bytes)?,
        };
        let sources = ProfileSources {
            catalog: &catalog,
            model_cache: &model_cache,
            model_budget,
        };
        let answer = answer(&request, sources, limits, query.detail)?;
        serde_json::to_writer(out, &answer)
            .map_err(|e| ApiError::Internal(format!("writing the response: {e}")))
    })
    .await
}

/// Bodies up to this size, without models, are computed on the I/O thread.
const INLINE_BODY_BYTES: usize = 32 * 1024;
