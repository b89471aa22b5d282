//! Running a request's CPU work in the worker pool and answering its JSON.

use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};

use crate::api::problem::ApiError;
use crate::state::AppState;
use crate::worker_pool::PoolError;

/// Seconds a client is asked to wait when the worker queue is full.
pub const RETRY_AFTER_SECONDS: u64 = 1;

/// Runs `job` (body bytes to response bytes) on a worker; 503 when the queue is full.
pub async fn respond_json<F>(state: &AppState, job: F) -> Result<Response, ApiError>
where
    F: FnOnce() -> Result<Vec<u8>, ApiError> + Send + 'static,
{
    let json = match state.pool.run(job).await {
        Ok(result) => result?,
        Err(PoolError::Saturated) => {
            state.metrics.record_shed();
            return Err(ApiError::Overloaded {
                retry_after_seconds: RETRY_AFTER_SECONDS,
            });
        }
        Err(PoolError::Panicked(message)) => return Err(ApiError::Internal(message)),
    };
    Ok((
        [(
            header::CONTENT_TYPE,
            HeaderValue::from_static("application/json"),
        )],
        json,
    )
        .into_response())
}
