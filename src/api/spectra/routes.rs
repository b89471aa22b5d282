//! `POST /spectra/third-octave`.

use axum::extract::{Request, State};
use axum::http::header;
use axum::response::Response;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use crate::api::http::body::{JSON_CSV_OR_WAV_BODY, is_csv, is_wav};
use crate::api::http::body_problems::{BodyProblems, JsonBodyProblems};
use crate::api::http::negotiation::wants_csv;
use crate::api::http::problem::{ApiError, Problem};
use crate::api::http::query_string::query;
use crate::api::http::typed_answer::CSV;
use crate::api::input::spectrum::spectra_csv;
use crate::api::input::time_history::dto::TimeHistoryRequest;
use crate::api::pooled_work::receive::receive;
use crate::api::pooled_work::respond::{respond_json_or_csv, respond_received};
use crate::api::spectra::dto::TimeHistoryQuery;
use crate::api::spectra::dto::TimeHistoryResponse;
use crate::api::spectra::dto::{ThirdOctaveRequest, ThirdOctaveResponse};
use crate::api::spectra::third_octave;
use crate::api::spectra::time_history::BodyFormat;
use crate::api::spectra::time_history::compute_body;
use crate::api::state::AppState;

pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new()
        .routes(routes!(third_octave))
        .routes(routes!(time_history))
}

/// Narrowband data to one-third-octave band levels (1–315 Hz, exact IEC 61260-1 band edges).
///
/// `velocity_psd` ((m/s)²/Hz): band power is the integral over the band, linear between lines and
/// interpolated at the edges. `velocity_rms` (m/s per line): line powers summed, a line's bin
/// shared between bands in proportion to its overlap. `transfer_function` (|H| in `unit`): band
/// mean of |H|². A band is returned only when the data covers its edges with at least two lines
/// per bandwidth; `dropped` says why others were not.
#[utoipa::path(
    post,
    path = "/spectra/third-octave",
    tag = "spectra",
    request_body(content = ThirdOctaveRequest, content_type = "application/json",
        example = json!(crate::api::examples::third_octave_request())),
    responses(
        (status = 200, description = "Band levels with their reference, and the bands dropped; with `Accept: text/csv`, the bands as a table (`frequency_hz,level_db,reference`)",
            content((ThirdOctaveResponse = "application/json", example = json!(crate::api::examples::answers::third_octave())), (String = "text/csv", example = json!(crate::api::examples::answers::THIRD_OCTAVE_CSV)))),
        JsonBodyProblems,
        (status = 422, description = "Empty or mismatched arrays, non-increasing frequencies, negative values, no band resolved", body = Problem, content_type = "application/problem+json"),
        BodyProblems,
    )
)]
pub async fn third_octave(
    State(state): State<AppState>,
    request: Request,
) -> Result<Response, ApiError> {
    respond_json_or_csv(&state, request, third_octave::compute, |answer| {
        spectra_csv(&[], &[(Vec::new(), &answer.spectrum)])
    })
    .await
}

/// A recorded time signal of a passage to one-third-octave velocity levels (1–315 Hz).
///
/// The filter bank meets IEC 61260-1:2014 class 1: order-6 Butterworth band-passes (6
/// second-order sections in f64) at the exact base-10 band edges, each run at the lowest rate of a
/// half-band decimation cascade that holds its band. The levels are the L_eq over the window, re
/// 5e-8 m/s: a `velocity_level` that `POST /tvi` takes as it is (a measurement of `POST /tvi` may
/// also give its `velocity_time_history` directly). With a time weighting, the maximum running
/// r.m.s. level per band is added. An acceleration record is integrated band by band. Bands the
/// sampling rate or the record cannot hold are left out, each with why; bands whose filter has not
/// settled at the window's start, or whose window is short for their bandwidth, are warned about.
///
/// Bodies: JSON; CSV (`text/csv`: a `time_s,value` table, or one column of values with
/// `?sampling_rate_hz=`); WAV (`audio/wav`: PCM 8–32 bit or 32-bit float, `?calibration=` the
/// value in `unit` of full scale, `?channel=`). CSV and WAV take their options from the query.
/// The default body limit of 32 MiB holds a minute at 51.2 kHz as JSON; the analysis stops at
/// the request timeout (a 503).
#[utoipa::path(
    post,
    path = "/spectra/time-history",
    tag = "spectra",
    params(TimeHistoryQuery),
    request_body(
        description = "A TimeHistoryRequest as JSON; or the samples as CSV (`text/csv`) or WAV (`audio/wav`) with the options in the query. CSV errors point at `/csv/line/{line}/{column}` (line 1 is the first line), WAV errors at `/wav` or `/wav/sample/{index}`, query options at `/query/{name}`.",
        content(
            (TimeHistoryRequest = "application/json", example = json!(crate::api::examples::time_history_request())),
            (String = "text/csv", example = json!(crate::api::examples::TIME_HISTORY_CSV)),
            (Vec<u8> = "audio/wav", example = json!("RIFF…WAVE: 16-bit PCM, one channel")),
        )
    ),
    responses(
        (status = 200, description = "Band levels (L_eq over the window, and with a time weighting the maximum running level), the window, the bands left out and why, warnings; with `Accept: text/csv`, the L_eq spectrum as a table (`frequency_hz,level_db,reference`)",
            content(
                (TimeHistoryResponse = "application/json", example = json!(crate::api::examples::answers::time_history())),
                (String = "text/csv", example = json!(crate::api::examples::answers::TIME_HISTORY_CSV)),
            )),
        (status = 400, description = "Malformed JSON, CSV or WAV, a wrong type or an unknown field; an unknown query parameter; a query parameter with a JSON body", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Content type is not JSON, CSV or WAV", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "A sampling rate ≤ 0, a sample that is not finite, fewer than 2 samples, a window outside the record, a unit of the other quantity, a time weighting longer than the window, unevenly spaced CSV times, a WAV channel the file lacks; a record whose analysis is estimated to take longer than the request timeout (at `/samples`, `/csv` or `/wav`)", body = Problem, content_type = "application/problem+json"),
        BodyProblems,
    )
)]
pub async fn time_history(
    State(state): State<AppState>,
    request: Request,
) -> Result<Response, ApiError> {
    let query: TimeHistoryQuery = query(&request)?;
    let content_type = request
        .headers()
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .unwrap_or("");
    let format = if is_csv(content_type) {
        BodyFormat::Csv
    } else if is_wav(content_type) {
        BodyFormat::Wav
    } else {
        BodyFormat::Json
    };
    if format == BodyFormat::Json
        && let Some(name) = query.body_option()
    {
        return Err(ApiError::WrongType {
            detail: format!(
                "query parameter {name} is an option of CSV and WAV bodies; a JSON body gives it in itself"
            ),
            pointer: format!("/query/{name}"),
        });
    }
    let csv = wants_csv(&request);
    let budget = state.model_budget(&request);
    let body = receive(&state, request, JSON_CSV_OR_WAV_BODY).await?;
    respond_received(
        &state,
        body,
        if csv { CSV } else { "application/json" },
        move |bytes| compute_body(&bytes, format, &query, csv, &budget),
    )
    .await
}
