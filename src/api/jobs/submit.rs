//! The step of every route (`startup::route_layers`) that runs a model request as a job when it
//! asks for `Prefer: respond-async`.
//!
//! It sits under the route rules (undeclared query parameters and unservable `Accept` are
//! refused before a job is made) and over the handlers: the job's request is the same request,
//! its body read first, run by the same handler in a task of its own once the client has its
//! `202 Accepted`. Other requests, and a preference on an operation that is not a model one,
//! pass through (RFC 7240 §2: a preference may be ignored).

use std::sync::Arc;

use axum::extract::{MatchedPath, Request};
use axum::http::{HeaderValue, Method, StatusCode, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use tokio::task::JoinHandle;
use tracing::Instrument;

use crate::api::http::auth::CallerKey;
use crate::api::http::problem::{ApiError, TimedOutWork};
use crate::api::jobs::answer;
use crate::api::jobs::dto::{JobStatus, job_path};
use crate::api::jobs::preference::{AsyncPreference, PREFERENCE_APPLIED};
use crate::api::jobs::sharing;
use crate::api::pooled_work::receive::buffer_body;
use crate::api::state::AppState;
use crate::machinery::jobs::valkey_records::StoredRequest;
use crate::machinery::jobs::{AnswerRoom, Job, JobsFull, ResumedJob};

/// The operations that may run as jobs: those with model work (`POST /tvi` only has some with
/// model vehicles or sites, but any of its requests may be sent as a job).
pub(crate) const JOB_OPERATIONS: [&str; 6] = [
    "/tvi",
    "/ground/identify",
    "/levels",
    "/transfer-mobility/predict",
    "/force-density/predict",
    "/studies/robustness",
];

/// Seconds a client is asked to wait when every held job is unfinished.
const FULL_RETRY_AFTER_SECONDS: u64 = 5;

/// Seconds a client is asked to wait between looks at a job.
const POLL_AFTER_SECONDS: u64 = 1;

/// Runs a request that asks to (`Prefer: respond-async`) and may as a job; any other goes on to
/// `next`.
pub(crate) async fn respond_async(state: &AppState, request: Request, next: Next) -> Response {
    // A job taken over from another replica: already a job, its context set.
    if request.extensions().get::<ResumedJob>().is_some() {
        return next.run(request).await;
    }
    let (Some(preference), Some(operation)) = (
        AsyncPreference::of(request.headers()),
        job_operation(&request),
    ) else {
        return next.run(request).await;
    };
    submit(state, request, next, operation, preference)
        .await
        .unwrap_or_else(IntoResponse::into_response)
}

/// The operation (`POST /levels`) of a request that asks to run as a job and may: the layers
/// around job submission (the request timeout) let it through, since a job has its own time
/// limit and the client its 202 within its `wait`.
pub(crate) fn job_submission(request: &Request) -> Option<String> {
    AsyncPreference::of(request.headers())?;
    job_operation(request)
}

fn job_operation(request: &Request) -> Option<String> {
    let path = request.extensions().get::<MatchedPath>()?;
    (request.method() == Method::POST && JOB_OPERATIONS.contains(&path.as_str()))
        .then(|| format!("POST {}", path.as_str()))
}

/// Makes the job and starts it; answers 202 with its place, or its answer when it ends within
/// the client's `wait`.
async fn submit(
    state: &AppState,
    request: Request,
    next: Next,
    operation: String,
    preference: AsyncPreference,
) -> Result<Response, ApiError> {
    let owner = request
        .extensions()
        .get::<CallerKey>()
        .copied()
        .unwrap_or_default()
        .0;
    if state.jobs.is_stopping() {
        return Err(ApiError::Stopping {
            retry_after_seconds: crate::machinery::jobs::STOPPING_RETRY_AFTER_SECONDS,
        });
    }
    let request = buffer_body(state, request).await?;
    let body_bytes = http_body::Body::size_hint(request.body())
        .exact()
        .unwrap_or(0) as usize;
    let job = state
        .jobs
        .submit(owner, operation, body_bytes)
        .map_err(|full| match full {
            JobsFull::Stopping => ApiError::Stopping {
                retry_after_seconds: crate::machinery::jobs::STOPPING_RETRY_AFTER_SECONDS,
            },
            full => ApiError::TooManyJobs {
                full,
                retry_after_seconds: FULL_RETRY_AFTER_SECONDS,
            },
        })?;
    let mut request = if state.jobs.shared().is_some() {
        let (parts, body) = request.into_parts();
        // Whole already (buffered): this takes the bytes, it reads nothing.
        let bytes = axum::body::to_bytes(body, usize::MAX)
            .await
            .unwrap_or_default();
        job.keep_request(StoredRequest::new(
            parts.method.as_str(),
            &parts.uri.to_string(),
            &parts.headers,
            bytes.clone(),
        ));
        sharing::publish(state, &job).await;
        Request::from_parts(parts, axum::body::Body::from(bytes))
    } else {
        request
    };
    request.extensions_mut().insert(job.context());
    request.extensions_mut().insert(job.progress.clone());
    // The job's own span: what its work logs, on whatever task and after the request's span
    // ended with its 202, is found by the job's id (and the request id it was submitted with).
    let span = tracing::info_span!("job", id = %job.id, operation = %job.operation);
    let computing = tokio::spawn(next.run(request).instrument(span.clone()));
    job.attach(computing.abort_handle());
    tokio::spawn(keep_answer(state.clone(), job.clone(), computing).instrument(span));
    if let Some(wait) = preference.wait
        && let Some(kept) = job.answer_within(wait).await
    {
        return Ok(answer::response(&job.id, &kept));
    }
    Ok(accepted(&job))
}

/// Waits for the job's request within what is left of the job's time limit and keeps its
/// answer (and records it in the shared server, if there is one).
pub(crate) async fn keep_answer(state: AppState, job: Arc<Job>, computing: JoinHandle<Response>) {
    let abort = computing.abort_handle();
    let time_limit = job.time_limit();
    let remaining = job.remaining_time();
    let kept = match tokio::time::timeout(remaining, computing).await {
        Ok(Ok(response)) => answer::kept(response).await,
        // Cancelled (DELETE): the job is gone already.
        Ok(Err(error)) if error.is_cancelled() => return,
        Ok(Err(error)) => {
            answer::problem(ApiError::Internal(format!(
                "the job's task failed: {error}"
            )))
            .await
        }
        Err(_) => {
            job.progress.cancel();
            abort.abort();
            answer::problem(ApiError::Timeout {
                limit_seconds: time_limit.as_secs_f64(),
                work: TimedOutWork::from_progress(Some(job.progress()), None),
                job: true,
            })
            .await
        }
    };
    // The answer takes its body's room in the jobs' budget; one that does not fit is not kept.
    let kept = match state.jobs.hold_answer(&job, kept.body.len()) {
        Ok(()) => kept,
        Err(AnswerRoom::TooLarge { limit_bytes }) => {
            answer::problem(ApiError::JobAnswerTooLarge { limit_bytes }).await
        }
        Err(AnswerRoom::Full { limit_bytes }) => {
            answer::problem(ApiError::TooManyJobs {
                full: JobsFull::Memory { limit_bytes },
                retry_after_seconds: FULL_RETRY_AFTER_SECONDS,
            })
            .await
        }
    };
    job.finish(kept);
    sharing::publish_answer(&state, &job).await;
}

/// `202 Accepted`: where the job is (`Location`), that the preference was applied, when to look.
fn accepted(job: &Job) -> Response {
    let body = serde_json::to_vec(&JobStatus::of(&job.view())).expect("a job status serialises");
    let mut response = (StatusCode::ACCEPTED, body).into_response();
    let headers = response.headers_mut();
    headers.insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("application/json"),
    );
    if let Ok(location) = HeaderValue::from_str(&job_path(&job.id)) {
        headers.insert(header::LOCATION, location);
    }
    headers.insert(
        PREFERENCE_APPLIED,
        HeaderValue::from_static("respond-async"),
    );
    headers.insert(header::RETRY_AFTER, HeaderValue::from(POLL_AFTER_SECONDS));
    response
}
