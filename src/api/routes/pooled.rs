//! Running a request's CPU work in the worker pool and answering its JSON.

use axum::body::Bytes;
use axum::extract::{FromRequest, Request};
use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};

use crate::api::json_body::JsonBytes;
use crate::api::problem::ApiError;
use crate::state::AppState;
use crate::worker_pool::JobPanicked;

/// Seconds a client is asked to wait when the worker queue is full.
pub const RETRY_AFTER_SECONDS: u64 = 1;

/// Admits the request to the worker pool (503 at once when the queue is full, before its body
/// is read), reads its JSON body, and runs `job` on the body on a worker.
pub async fn respond_json<F>(
    state: &AppState,
    request: Request,
    job: F,
) -> Result<Response, ApiError>
where
    F: FnOnce(Bytes) -> Result<Vec<u8>, ApiError> + Send + 'static,
{
    let admission = state.pool.try_admit().map_err(|_| {
        state.metrics.record_shed();
        ApiError::Overloaded {
            retry_after_seconds: RETRY_AFTER_SECONDS,
        }
    })?;
    let limit = state.limits.body_read_timeout;
    let JsonBytes(body) = tokio::time::timeout(limit, JsonBytes::from_request(request, state))
        .await
        .map_err(|_| ApiError::SlowBody {
            limit_seconds: limit.as_secs_f64(),
        })??;
    let json = admission
        .run(move || job(body))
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
