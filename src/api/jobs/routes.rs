//! `GET /jobs/{id}`, `GET /jobs/{id}/result` and `DELETE /jobs/{id}`.

use axum::Json;
use axum::extract::rejection::PathRejection;
use axum::extract::{Path, State};
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use crate::api::http::auth::CallerKey;
use crate::api::http::problem::{ApiError, Problem, path_rejection};
use crate::api::jobs::answer;
use crate::api::jobs::dto::{JobAnswer, JobStatus};
use crate::api::jobs::sharing;
use crate::api::state::AppState;
use crate::machinery::jobs::JobView;

pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new()
        .routes(routes!(job_status, cancel_job))
        .routes(routes!(job_result))
}

/// The job `id` of the caller's key, held here or (with a shared server) by another replica,
/// or 404.
async fn find(
    state: &AppState,
    id: Result<Path<String>, PathRejection>,
    caller: Option<axum::Extension<CallerKey>>,
) -> Result<JobView, ApiError> {
    let Path(id) = id.map_err(path_rejection)?;
    let owner = caller.and_then(|axum::Extension(key)| key.0);
    if let Some(job) = state.jobs.get(&id, owner)
        && !sharing::cancelled_elsewhere(state, &job).await
    {
        return Ok(job.view());
    }
    sharing::find(state, &id, owner)
        .await?
        .ok_or_else(|| unknown(state, id))
}

fn unknown(state: &AppState, id: String) -> ApiError {
    ApiError::UnknownJob {
        id,
        retention_seconds: state.jobs.settings().retention.as_secs_f64(),
    }
}

/// A job's state and progress.
///
/// A job is a request to one of the model operations sent with `Prefer: respond-async`: it is
/// answered `202 Accepted` at once with this status and its `Location`, then computed in the
/// background through the same worker pool and limits, within `--job-time-limit-seconds`
/// (default 600 s) instead of the request timeout. Look here until `state` is `succeeded` or
/// `failed`, then `GET` its `result`. Jobs are seen by the API key that submitted them only.
#[utoipa::path(get, path = "/jobs/{id}", tag = "jobs",
    params(("id" = String, Path, description = "The job's id, from `Location` or `id` of the 202 answer")),
    responses(
        (status = 200, description = "The job's state and progress", body = JobStatus, example = json!(crate::api::examples::job_status_running())),
        (status = 404, description = "No such job of this API key (never submitted, cancelled, or expired)", body = Problem, content_type = "application/problem+json"),
        (status = 503, description = "With replicas sharing a server (`--cache-url`): the server does not answer, or lost its records so lately that the job may still be published again; retry after `Retry-After` seconds", body = Problem, content_type = "application/problem+json"),
    ))]
pub(crate) async fn job_status(
    State(state): State<AppState>,
    caller: Option<axum::Extension<CallerKey>>,
    id: Result<Path<String>, PathRejection>,
) -> Result<Response, ApiError> {
    let job = find(&state, id, caller).await?;
    let mut response = Json(JobStatus::of(&job)).into_response();
    if job.answer.is_none() {
        response
            .headers_mut()
            .insert(header::RETRY_AFTER, HeaderValue::from(1));
    }
    Ok(response)
}

/// The answer of a finished job.
///
/// The status, media type and body its request would have had synchronously: the JSON (or CSV,
/// SVG or HTML report, as its `Accept` asked) of a success, or the problem it met (`state`
/// `failed`).
#[utoipa::path(get, path = "/jobs/{id}/result", tag = "jobs",
    params(("id" = String, Path, description = "The job's id")),
    responses(
        (status = 200, description = "The answer of the job's request, as it would have been answered synchronously (any of the operation's media types)",
            content(
                (JobAnswer = "application/json", example = json!(crate::api::examples::answers::tvi())),
                (String = "text/csv", example = json!(crate::api::examples::answers::TVI_CSV)),
                (String = "image/svg+xml", example = json!(crate::api::examples::answers::TVI_SVG)),
                (String = "text/html", example = json!(crate::api::examples::answers::TVI_REPORT)),
            )),
        (status = 404, description = "No such job of this API key", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has not finished; retry after `Retry-After` seconds", body = Problem, content_type = "application/problem+json",
            headers(("Retry-After" = u64, description = "Seconds to wait"))),
        (status = 422, description = "The job failed (`state` `failed`): the problem its request met, with the status it would have had synchronously (the job's `result_status`: 422 for a request the computation refused, 400 for a query, 503 for a computation past its time limit)", body = Problem, content_type = "application/problem+json"),
    ))]
pub(crate) async fn job_result(
    State(state): State<AppState>,
    caller: Option<axum::Extension<CallerKey>>,
    id: Result<Path<String>, PathRejection>,
) -> Result<Response, ApiError> {
    let job = find(&state, id, caller).await?;
    match &job.answer {
        Some(kept) => Ok(answer::response(&job.id, kept)),
        None => Err(ApiError::JobUnfinished { id: job.id.clone() }),
    }
}

/// Cancels a job and forgets it.
///
/// An unfinished job's computation stops before its next model frequency and its place in the
/// worker pool is freed; a finished job's answer is dropped. Either way the job is gone: `GET`
/// answers 404 afterwards.
#[utoipa::path(delete, path = "/jobs/{id}", tag = "jobs",
    params(("id" = String, Path, description = "The job's id")),
    responses(
        (status = 204, description = "Cancelled (if it was unfinished) and forgotten"),
        (status = 404, description = "No such job of this API key", body = Problem, content_type = "application/problem+json"),
        (status = 503, description = "The shared server cannot say (see `GET /jobs/{id}`)", body = Problem, content_type = "application/problem+json"),
    ))]
pub(crate) async fn cancel_job(
    State(state): State<AppState>,
    caller: Option<axum::Extension<CallerKey>>,
    id: Result<Path<String>, PathRejection>,
) -> Result<StatusCode, ApiError> {
    let Path(id) = id.map_err(path_rejection)?;
    let owner = caller.and_then(|axum::Extension(key)| key.0);
    if let Some(job) = state.jobs.remove(&id, owner) {
        sharing::cancel_published(&state, &job).await;
        return Ok(StatusCode::NO_CONTENT);
    }
    // Another replica's: it stops at its next heartbeat.
    if sharing::cancel(&state, &id, owner).await? {
        return Ok(StatusCode::NO_CONTENT);
    }
    Err(unknown(&state, id))
}
