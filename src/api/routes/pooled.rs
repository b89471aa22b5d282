//! Running a request's CPU work in the worker pool and answering its JSON.

use axum::body::Bytes;
use axum::extract::{FromRequest, Request};
use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};

use crate::api::json_body::{BodyLimit, JsonBytes};
use crate::api::problem::ApiError;
use crate::state::AppState;
use crate::worker_pool::JobPanicked;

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

/// Refuses at once what cannot be served (a declared length over the limit: 413; a full worker
/// queue or upload buffer: 503), reads the JSON body under its own budget (room in the upload
/// buffer, the body-read timeout), then admits the request to the worker pool (503 when its
/// queue filled meanwhile) and runs `job` on the body on a worker. A slow upload never holds a
/// worker's place.
pub async fn respond_json<F>(
    state: &AppState,
    request: Request,
    job: F,
) -> Result<Response, ApiError>
where
    F: FnOnce(Bytes) -> Result<Vec<u8>, ApiError> + Send + 'static,
{
    let body_limit = request
        .extensions()
        .get::<BodyLimit>()
        .map_or(usize::MAX, |limit| limit.0);
    let declared = content_length(&request);
    if declared.is_some_and(|bytes| bytes > body_limit) {
        return Err(ApiError::PayloadTooLarge {
            limit_bytes: body_limit,
        });
    }
    let overloaded = || {
        state.metrics.record_shed();
        ApiError::Overloaded {
            retry_after_seconds: RETRY_AFTER_SECONDS,
        }
    };
    // Overloaded already: refuse before reading a body that could not be worked on.
    if !state.pool.has_room() {
        return Err(overloaded());
    }
    let reservation = state
        .uploads
        .try_reserve(declared.unwrap_or(body_limit))
        .ok_or_else(overloaded)?;
    let limit = state.limits.body_read_timeout;
    let JsonBytes(body) = tokio::time::timeout(limit, JsonBytes::from_request(request, state))
        .await
        .map_err(|_| ApiError::SlowBody {
            limit_seconds: limit.as_secs_f64(),
        })??;
    let admission = state.pool.try_admit().map_err(|_| overloaded())?;
    let json = admission
        .run(move || {
            // The body's room is given back once the job no longer holds the body.
            let _reservation = reservation;
            job(body)
        })
        .await
        .map_err(|JobPanicked(message)| ApiError::Internal(message))??;
    Ok((
        [(
            header::CONTENT_TYPE,
            HeaderValue::from_static("application/json"),
        )],
        json,
    )
        .into_response())
}
