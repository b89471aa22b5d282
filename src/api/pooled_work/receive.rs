//! Receiving a request body before any worker's place is held: a declared length over the limit
//! is refused at once (413), so is a full worker queue (503), and the bytes take room in the
//! upload buffer as they come, within the body-read timeout (408).

use std::sync::Arc;

use axum::body::Bytes;
use axum::extract::Request;
use axum::http::header;

use crate::api::http::body::{
    BodyLimit, BodyTypes, JSON_BODY, JSON_OR_CSV_BODY, check_media_type, read_body_reserving,
};
use crate::api::http::problem::ApiError;
use crate::api::state::AppState;
use crate::domain::progress::WorkProgress;
use crate::machinery::jobs::JobContext;
use crate::machinery::upload_buffer::Reservation;
use crate::machinery::worker_pool::Admission;

/// Seconds a client is asked to wait when the worker queue is full.
pub(crate) const RETRY_AFTER_SECONDS: u64 = 1;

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

/// A request body that has arrived, with its room in the upload buffer and what its work is to
/// report to.
pub(crate) struct ReceivedBody {
    pub bytes: Bytes,
    pub(super) reservation: Reservation,
    /// Where the request's computations count their progress (set by the request timeout's
    /// layer, or by a job).
    pub(super) progress: Option<Arc<WorkProgress>>,
    /// The request runs as a job of this owner: it waits for a worker (in the job lane, in its
    /// owner's turn) instead of being refused.
    job: Option<crate::machinery::worker_pool::JobOwner>,
}

impl ReceivedBody {
    /// A place in the worker pool: at once or refused (503), or waited for by a job.
    pub(super) async fn admission(&self, state: &AppState) -> Result<Admission, ApiError> {
        match self.job {
            Some(owner) => Ok(state.pool.admit_job(owner).await),
            None => state.pool.try_admit().map_err(|_| overloaded(state)),
        }
    }
}

/// Refuses at once what cannot be served (a declared length over the limit: 413; a full worker
/// queue: 503) and reads the JSON body under its own budget (room in the upload buffer for the
/// bytes that have arrived, the body-read timeout). A slow upload never holds a worker's place.
pub(crate) async fn receive_json(
    state: &AppState,
    request: Request,
) -> Result<ReceivedBody, ApiError> {
    receive(state, request, JSON_BODY).await
}

/// [`receive_json`] for a route that also takes `text/csv`.
pub(crate) async fn receive_json_or_csv(
    state: &AppState,
    request: Request,
) -> Result<ReceivedBody, ApiError> {
    receive(state, request, JSON_OR_CSV_BODY).await
}

/// [`receive_json`] for a route whose bodies are of the media types `accepted`.
pub(crate) async fn receive(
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
pub(crate) async fn buffer_body(state: &AppState, request: Request) -> Result<Request, ApiError> {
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
