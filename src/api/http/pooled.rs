//! Running a request's CPU work in the worker pool and answering its JSON.

use axum::body::Bytes;
use axum::extract::Request;
use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};

use std::sync::Arc;
use std::time::Duration;

use crate::api::http::body::{
    BodyLimit, BodyTypes, JSON_BODY, JSON_OR_CSV_BODY, check_media_type, read_body_reserving,
};
use crate::api::http::problem::ApiError;
use crate::domain::progress::{self, WorkProgress};
use crate::jobs::JobContext;
use crate::state::AppState;
use crate::streamed_answer::{self, ChunkWriter, Head};
use crate::upload_buffer::Reservation;
use crate::worker_pool::{Admission, JobPanicked, panic_message};

/// Seconds a client is asked to wait when the worker queue is full.
pub const RETRY_AFTER_SECONDS: u64 = 1;

/// The declared body length, if the request declares one.
fn content_length(request: &Request) -> Option<usize> {
    request
        .headers()
        .get(header::CONTENT_LENGTH)?
        .to_str()
        .ok()?
        .parse()
        .ok()
}

/// Whether the client asks for a CSV answer (`Accept: text/csv` before any JSON).
pub fn wants_csv(request: &Request) -> bool {
    let accept = request
        .headers()
        .get(header::ACCEPT)
        .and_then(|v| v.to_str().ok());
    crate::api::http::negotiation::AnswerFormat::from_accept(accept)
        == crate::api::http::negotiation::AnswerFormat::Csv
}

/// The query string as `T`; a value that does not parse is a 400 at its `/query/{name}`.
pub use crate::api::http::query_string::query;

/// The media type of a CSV answer.
pub const CSV: &str = "text/csv; charset=utf-8";

/// A request body that has arrived, with its room in the upload buffer and what its work is to
/// report to.
pub struct ReceivedBody {
    pub bytes: Bytes,
    reservation: Reservation,
    /// Where the request's computations count their progress (set by the request timeout's
    /// layer, or by a job).
    progress: Option<Arc<WorkProgress>>,
    /// The request runs as a job of this owner: it waits for a worker (in the job lane, in its
    /// owner's turn) instead of being refused.
    job: Option<crate::worker_pool::JobOwner>,
}

impl ReceivedBody {
    /// A place in the worker pool: at once or refused (503), or waited for by a job.
    async fn admission(&self, state: &AppState) -> Result<Admission, ApiError> {
        match self.job {
            Some(owner) => Ok(state.pool.admit_job(owner).await),
            None => state.pool.try_admit().map_err(|_| overloaded(state)),
        }
    }
}

/// Refuses at once what cannot be served (a declared length over the limit: 413; a full worker
/// queue: 503) and reads the JSON body under its own budget (room in the upload buffer for the
/// bytes that have arrived, the body-read timeout). A slow upload never holds a worker's place.
pub async fn receive_json(state: &AppState, request: Request) -> Result<ReceivedBody, ApiError> {
    receive(state, request, JSON_BODY).await
}

/// [`receive_json`] for a route that also takes `text/csv`.
pub async fn receive_json_or_csv(
    state: &AppState,
    request: Request,
) -> Result<ReceivedBody, ApiError> {
    receive(state, request, JSON_OR_CSV_BODY).await
}

/// [`receive_json`] for a route whose bodies are of the media types `accepted`.
pub async fn receive(
    state: &AppState,
    request: Request,
    accepted: BodyTypes,
) -> Result<ReceivedBody, ApiError> {
    refuse_declared_over_limit(&request)?;
    let job = request
        .extensions()
        .get::<JobContext>()
        .map(|job| job.owner);
    let progress = request.extensions().get::<Arc<WorkProgress>>().cloned();
    // Overloaded already: refuse before reading a body that could not be worked on (a job
    // waits its turn).
    if job.is_none() && !state.pool.has_room() {
        return Err(overloaded(state));
    }
    check_media_type(&request, accepted)?;
    let (bytes, reservation) = read_in_time(state, request).await?;
    Ok(ReceivedBody {
        bytes,
        reservation,
        progress,
        job,
    })
}

/// The request with its whole body read into memory under the limits of every body (as
/// [`receive`] reads it), for a job: the job's handler reads it again later, after the client has
/// had its answer, and checks its media type then.
pub async fn buffer_body(state: &AppState, request: Request) -> Result<Request, ApiError> {
    refuse_declared_over_limit(&request)?;
    let (parts, body) = request.into_parts();
    let mut reading = Request::new(body);
    if let Some(limit) = parts.extensions.get::<BodyLimit>() {
        reading.extensions_mut().insert(*limit);
    }
    // The room is given back once the job holds the bytes; its handler takes it again.
    let (bytes, _reservation) = read_in_time(state, reading).await?;
    Ok(Request::from_parts(parts, axum::body::Body::from(bytes)))
}

/// 413 at once for a declared length over the body limit.
fn refuse_declared_over_limit(request: &Request) -> Result<(), ApiError> {
    let body_limit = request
        .extensions()
        .get::<BodyLimit>()
        .map_or(usize::MAX, |limit| limit.0);
    match content_length(request) {
        Some(bytes) if bytes > body_limit => Err(ApiError::PayloadTooLarge {
            limit_bytes: body_limit,
        }),
        _ => Ok(()),
    }
}

/// The body, read within the body-read timeout (408), its bytes taking room in the upload
/// buffer as they come (a head alone holds nothing; 503 when the buffer is full).
async fn read_in_time(
    state: &AppState,
    request: Request,
) -> Result<(Bytes, Reservation), ApiError> {
    let mut reservation = state.uploads.empty();
    let limit = state.limits.body_read_timeout;
    let bytes = tokio::time::timeout(
        limit,
        read_body_reserving(request, &mut reservation, || overloaded(state)),
    )
    .await
    .map_err(|_| ApiError::SlowBody {
        limit_seconds: limit.as_secs_f64(),
    })??;
    Ok((bytes, reservation))
}

fn overloaded(state: &AppState) -> ApiError {
    state.metrics.record_shed();
    ApiError::Overloaded {
        retry_after_seconds: RETRY_AFTER_SECONDS,
    }
}

/// Reads the JSON body ([`receive_json`]), then admits the request to the worker pool (503 when
/// its queue filled meanwhile) and runs `job` on the body on a worker.
pub async fn respond_json<F>(
    state: &AppState,
    request: Request,
    job: F,
) -> Result<Response, ApiError>
where
    F: FnOnce(Bytes) -> Result<Vec<u8>, ApiError> + Send + 'static,
{
    respond_typed(state, request, "application/json", job).await
}

/// [`respond_json`] for an answer of another media type (a CSV table).
pub async fn respond_typed<F>(
    state: &AppState,
    request: Request,
    content_type: &'static str,
    job: F,
) -> Result<Response, ApiError>
where
    F: FnOnce(Bytes) -> Result<Vec<u8>, ApiError> + Send + 'static,
{
    let body = receive_json(state, request).await?;
    respond_received(state, body, content_type, job).await
}

/// Admits a body that has arrived to the worker pool (503 when its queue is full) and answers
/// what `job` makes of it, as `content_type`.
pub async fn respond_received<F>(
    state: &AppState,
    body: ReceivedBody,
    content_type: &'static str,
    job: F,
) -> Result<Response, ApiError>
where
    F: FnOnce(Bytes) -> Result<Vec<u8>, ApiError> + Send + 'static,
{
    let admission = body.admission(state).await?;
    let ReceivedBody {
        bytes,
        reservation,
        progress,
        ..
    } = body;
    let json = admission
        .run(move || {
            // The body's room is given back once the job no longer holds the body.
            let _reservation = reservation;
            progress::reporting_to(progress, || job(bytes))
        })
        .await
        .map_err(|JobPanicked(message)| ApiError::Internal(message))??;
    Ok(typed_response(content_type, json))
}

/// How long a worker writing a streamed answer waits for a client that takes no more of it (as
/// the server's default write timeout).
const CLIENT_STALL_LIMIT: Duration = Duration::from_secs(10);

/// Runs `job` on a worker for a body that has arrived; the job writes its JSON answer into the
/// writer it is given, and the answer goes to the client as it is written
/// ([`crate::streamed_answer`]). An error before the first 8 MiB is answered as a problem; a
/// panic is caught and answered as one too (or cuts a streamed body, never ends it cleanly).
pub async fn respond_streamed<F>(
    state: &AppState,
    body: ReceivedBody,
    content_type: &'static str,
    job: F,
) -> Result<Response, ApiError>
where
    F: FnOnce(Bytes, &mut ChunkWriter<ApiError>) -> Result<(), ApiError> + Send + 'static,
{
    let admission = body.admission(state).await?;
    let ReceivedBody {
        bytes,
        reservation,
        progress,
        ..
    } = body;
    let (writer, head) = streamed_answer::channel::<ApiError>(CLIENT_STALL_LIMIT);
    let worker = tokio::spawn(admission.run(move || {
        let _reservation = reservation;
        let mut writer = writer;
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            progress::reporting_to(progress, || job(bytes, &mut writer))
        }))
        .unwrap_or_else(|payload| Err(ApiError::Internal(panic_message(payload.as_ref()))));
        writer.finish(result);
    }));
    match head.await {
        Ok(Head::Whole(result)) => Ok(typed_response(content_type, result?)),
        Ok(Head::Streamed(body)) => {
            Ok((answer_headers(content_type), axum::body::Body::new(body)).into_response())
        }
        // The job ended without a head: it can only have panicked outside `job`.
        Err(_) => Err(match worker.await {
            Ok(Err(JobPanicked(message))) => ApiError::Internal(message),
            _ => ApiError::Internal("the worker ended without an answer".into()),
        }),
    }
}

/// A whole answer of this media type.
pub fn typed_response(content_type: &'static str, body: Vec<u8>) -> Response {
    (answer_headers(content_type), body).into_response()
}

/// The headers of an answer of this media type: the type, `nosniff`, and for an HTML report
/// its Content-Security-Policy (no script, nothing fetched) as a header, which a browser
/// enforces before it reads the document.
fn answer_headers(content_type: &'static str) -> axum::http::HeaderMap {
    let mut headers = axum::http::HeaderMap::new();
    headers.insert(header::CONTENT_TYPE, HeaderValue::from_static(content_type));
    headers.insert(
        header::X_CONTENT_TYPE_OPTIONS,
        HeaderValue::from_static("nosniff"),
    );
    if content_type.starts_with("text/html") {
        headers.insert(
            header::CONTENT_SECURITY_POLICY,
            HeaderValue::from_static(crate::api::http::html_report::POLICY),
        );
    }
    headers
}
