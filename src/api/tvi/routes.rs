//! `POST /tvi`.

use axum::extract::{Request, State};
use axum::http::header;
use axum::response::Response;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use crate::api::http::body::has_csv_body;
use crate::api::http::body_problems::BodyProblems;
use crate::api::http::canonical_request::CanonicalRequest;
use crate::api::http::negotiation::AnswerFormat;
use crate::api::http::problem::{ApiError, Problem};
use crate::api::http::query_string::query;
use crate::api::http::typed_answer::typed_response;
use crate::api::model_runs::ProfileSources;
use crate::api::pooled_work::receive::receive_json_or_csv;
use crate::api::pooled_work::respond::respond_streamed;
use crate::api::state::AppState;
use crate::api::tvi::compute::{TviInput, is_cheap_by_construction};
use crate::api::tvi::dto::request::{TviQuery, TviRequest};
use crate::api::tvi::dto::response::TviAnswer;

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
    request_body(
        description = "A TviRequest as JSON, or as CSV (`text/csv`) in the long format `vehicle_id,source,measurement,frequency_hz,level_db` with optional `reference` and `label` columns (`source`: `velocity_level`, `transfer_mobility` or `force_density`; `measurement` pairs a velocity level with its transfer mobility; empty for a force density). A CSV body takes its options from the query; its errors point at `/csv/line/{line}/{column}` (line 1 is the header) or `/query/{parameter}`.",
        content(
            (TviRequest = "application/json", example = json!(crate::api::examples::tvi_request())),
            (String = "text/csv", example = json!(crate::api::examples::TVI_REQUEST_CSV)),
        )
    ),
    responses(
        (status = 200, description = "Indicators, classes and rankings: a TviResponse (`detail` full or standard) or a TviSummary (`detail` summary); with `Accept: image/svg+xml`, the figure of the weighted force densities (paper Figure 4); with `Accept: text/csv`, the ranking table, one row per vehicle (`vehicle_id,label,tvi_1_db,tvi_2_dba,delta_tvi_1_db,delta_tvi_2_db,class_vibration,class_noise,rank_vibration,rank_noise`); with `Accept: text/html`, a self-contained printable report (inputs, profile and provenance, ranking, uncertainty, figure, warnings and notes, the service version and the SHA-256 of the request in the JSON Canonicalization Scheme, RFC 8785; `detail` does not apply)",
            content(
                (TviAnswer = "application/json", examples(
                    ("full" = (summary = "The example request's six vehicles", value = json!(crate::api::examples::answers::tvi()))),
                    ("summary" = (summary = "The same with `detail=summary`", value = json!(crate::api::examples::answers::tvi_summary()))))),
                (String = "image/svg+xml", example = json!(crate::api::examples::answers::TVI_SVG)),
                (String = "text/csv", example = json!(crate::api::examples::answers::TVI_CSV)),
                (String = "text/html", example = json!(crate::api::examples::answers::TVI_REPORT)),
            )),
        (status = 400, description = "Malformed JSON or CSV, a wrong type or an unknown field; an unknown query parameter or `detail` value; a CSV-only query parameter with a JSON body", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Content type is neither JSON nor `text/csv`", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Values that cannot be computed: every offending field is listed; `detail` different in the body and the query", body = Problem, content_type = "application/problem+json"),
        BodyProblems,
    )
)]
pub(crate) async fn compute_tvi(
    State(state): State<AppState>,
    request: Request,
) -> Result<Response, ApiError> {
    let query: TviQuery = query(&request)?;
    let csv_body = has_csv_body(&request);
    let format = AnswerFormat::from_accept(
        request
            .headers()
            .get(header::ACCEPT)
            .and_then(|v| v.to_str().ok()),
    );
    query.check(csv_body, format)?;
    // A CSV body's report names the query its options came from.
    let raw_query = request.uri().query().map(str::to_owned);
    let (catalogue, limits) = (state.catalogue()?, state.limits);
    let (model_cache, model_budget) = (state.model_cache.clone(), state.model_budget(&request));
    let body = receive_json_or_csv(&state, request).await?;
    // A small request that is cheap by construction (spectra only) is computed here, on the I/O
    // thread: it costs tens of microseconds, less than handing it to a worker and back
    // (BENCHMARKS.md). Time histories, impacts, models and figures wait for a worker.
    let parsed = (body.bytes.len() <= INLINE_BODY_BYTES)
        .then(|| TviInput::parse(&body.bytes, csv_body, &query))
        .transpose()?;
    if let Some(input) = parsed
        .as_ref()
        .filter(|i| is_cheap_by_construction(i.request(), format))
    {
        let sources = ProfileSources {
            catalogue: &catalogue,
            model_cache: &model_cache,
            model_budget: &model_budget,
        };
        // Room for the usual answer at once (about three times the request for spectra), not
        // a dozen doublings and copies of a growing buffer.
        let mut bytes = Vec::with_capacity(ANSWER_BYTES_PER_REQUEST_BYTE * body.bytes.len() + 1024);
        // Never a report: it draws figures, which is not cheap.
        input.respond(format, sources, limits, &query, None, &mut bytes)?;
        return Ok(typed_response(format.content_type(), bytes));
    }
    respond_streamed(&state, body, format.content_type(), move |bytes, out| {
        let input = match parsed {
            Some(input) => input,
            None => TviInput::parse(&bytes, csv_body, &query)?,
        };
        // What the report names the request by, computed only for a report.
        let canonical = match (format, csv_body) {
            (AnswerFormat::Html, false) => Some(CanonicalRequest::of_json(&bytes)?),
            (AnswerFormat::Html, true) => {
                // A UTF-16 table is canonicalised as the text it holds.
                let text = crate::api::input::csv_text::utf8_text(&bytes)?;
                Some(CanonicalRequest::of_csv(&text, raw_query.as_deref())?)
            }
            _ => None,
        };
        let sources = ProfileSources {
            catalogue: &catalogue,
            model_cache: &model_cache,
            model_budget: &model_budget,
        };
        input.respond(format, sources, limits, &query, canonical.as_ref(), out)
    })
    .await
}

/// Bodies up to this size, without models, are computed on the I/O thread.
const INLINE_BODY_BYTES: usize = 32 * 1024;

/// Bytes of answer to reserve per byte of an inline request (the README example: 4.6 kB in,
/// 13.5 kB out).
const ANSWER_BYTES_PER_REQUEST_BYTE: usize = 4;
