//! Jobs shared by replicas through the server of `--cache-url` ([`crate::machinery::jobs::valkey_records`]): a
//! job's record published, its answer recorded, read and cancelled by any replica. Every call to
//! the server runs on the blocking pool, and a server that does not answer leaves each job on
//! its replica: it is then answered there only, and published once the server is back
//! ([`super::takeover`]).

use std::sync::Arc;

use crate::api::http::problem::ApiError;
use crate::api::state::AppState;
use crate::machinery::jobs::valkey_records::{Lookup, SharedJobs};
use crate::machinery::jobs::{Job, JobView};
use crate::machinery::valkey_connection::ValkeyError;

/// Runs a call to the server on the blocking pool; `None` when it failed (already logged and
/// counted by the connection).
pub async fn blocking<T: Send + 'static>(
    shared: &Arc<SharedJobs>,
    call: impl FnOnce(&SharedJobs) -> Result<T, crate::machinery::valkey_connection::ValkeyError>
    + Send
    + 'static,
) -> Option<T> {
    let shared = shared.clone();
    tokio::task::spawn_blocking(move || call(&shared).ok())
        .await
        .ok()
        .flatten()
}

/// Publishes a job this replica has just taken, with its request.
pub(crate) async fn publish(state: &AppState, job: &Arc<Job>) {
    let Some(shared) = state.jobs.shared() else {
        return;
    };
    let record = job.record(state.api_keys.owner_tag(job.owner()));
    if blocking(shared, move |shared| shared.create(&record))
        .await
        .is_some()
    {
        job.mark_published();
    }
}

/// Failed attempts at recording one job's answer before it is given up (the job's own replica
/// still answers it in full; the others answer what the server last held).
const MAX_RECORD_FAILURES: u32 = 10;

/// Records a finished job's answer for the other replicas (its record first, if the server
/// restarted empty since it was published); on the blocking pool's thread. An answer the
/// server cannot hold is refused once: a small problem saying so is recorded in its place
/// (the replica that ran the job answers it in full); other failures are retried at the
/// heartbeats, [`MAX_RECORD_FAILURES`] times at most.
pub(crate) fn record_answer(
    shared: &SharedJobs,
    job: &Job,
    owner_tag: String,
) -> Result<(), ValkeyError> {
    let Some(answer) = job.answer() else {
        return Ok(());
    };
    let recorded = finish(shared, job, owner_tag.clone(), &answer);
    let outcome = match recorded {
        Err(error @ ValkeyError::TooLarge { .. }) => {
            substitute(shared, job, owner_tag, &answer, &error)
        }
        Err(error) if shared.valkey().note_refused_for_memory(&error) => {
            substitute(shared, job, owner_tag, &answer, &error)
        }
        other => other,
    };
    match outcome {
        Ok(()) => {
            job.mark_answer_recorded();
            Ok(())
        }
        Err(error) => {
            if job.record_failed() >= MAX_RECORD_FAILURES {
                tracing::warn!(job = %job.id, %error,
                    "gave up recording the job's answer in the shared server: only this replica answers it");
                job.mark_answer_recorded();
            }
            Err(error)
        }
    }
}

fn finish(
    shared: &SharedJobs,
    job: &Job,
    owner_tag: String,
    answer: &crate::machinery::jobs::JobAnswer,
) -> Result<(), ValkeyError> {
    let finish = |shared: &SharedJobs| {
        shared.finish(
            &job.id,
            (
                answer.status,
                &answer.headers,
                &answer.body,
                answer.finished_at,
            ),
            job.progress(),
            job.retention(),
        )
    };
    if !finish(shared)? {
        shared.create(&job.record(owner_tag))?;
        finish(shared)?;
    }
    Ok(())
}

/// Records, in place of an answer the server cannot hold, the problem that says so.
fn substitute(
    shared: &SharedJobs,
    job: &Job,
    owner_tag: String,
    answer: &crate::machinery::jobs::JobAnswer,
    why: &ValkeyError,
) -> Result<(), ValkeyError> {
    tracing::warn!(job = %job.id, bytes = answer.body.len(), %why,
        "the job's answer is too large for the shared server: recorded as a problem there");
    let problem = ApiError::JobAnswerNotShared {
        bytes: answer.body.len(),
    };
    let mut headers = axum::http::HeaderMap::new();
    headers.insert(
        axum::http::header::CONTENT_TYPE,
        axum::http::HeaderValue::from_static(crate::api::http::problem::PROBLEM_JSON),
    );
    let body = serde_json::to_vec(&problem.problem()).expect("a problem serialises");
    let small = crate::machinery::jobs::JobAnswer::ended_at(
        problem.status(),
        headers,
        body.into(),
        answer.finished_at,
    );
    finish(shared, job, owner_tag, &small)
}

/// [`record_answer`] from a task; a server that does not answer now gets it at a later
/// heartbeat ([`super::takeover`]).
pub(crate) async fn publish_answer(state: &AppState, job: &Arc<Job>) {
    let Some(shared) = state.jobs.shared() else {
        return;
    };
    let (job, owner_tag) = (job.clone(), state.api_keys.owner_tag(job.owner()));
    blocking(shared, move |shared| record_answer(shared, &job, owner_tag)).await;
}

/// Job `id` of the key `owner` as the shared server holds it (another replica's job):
/// `Ok(None)` when there is none (or no shared server), an error (503) when the server cannot
/// say: it does not answer, or it lost its records so lately that the job may be republished.
pub async fn find(
    state: &AppState,
    id: &str,
    owner: Option<usize>,
) -> Result<Option<JobView>, ApiError> {
    let Some(shared) = state.jobs.shared() else {
        return Ok(None);
    };
    let owner_tag = state.api_keys.owner_tag(owner);
    let id = id.to_string();
    let looked_up = blocking(shared, move |shared| {
        Ok(match shared.lookup(&id)? {
            Lookup::Found(record) => (Some(*record), false),
            Lookup::Ended => (None, false),
            Lookup::Absent => (None, shared.recently_emptied()?),
        })
    })
    .await;
    match looked_up {
        None => Err(ApiError::JobStoreUnavailable {
            retry_after_seconds: 2,
        }),
        Some((_, true)) => Err(ApiError::JobStoreUnavailable {
            retry_after_seconds: crate::machinery::jobs::valkey_records::REPUBLISH_WINDOW.as_secs(),
        }),
        Some((record, false)) => Ok(record
            .filter(|record| record.owner_tag == owner_tag)
            .map(JobView::of_record)),
    }
}

/// Whether a job held here was cancelled through another replica (then it is forgotten here
/// too); `false` when the server does not answer.
pub(crate) async fn cancelled_elsewhere(state: &AppState, job: &Arc<Job>) -> bool {
    let Some(shared) = state.jobs.shared().filter(|_| job.is_published()) else {
        return false;
    };
    let id = job.id.clone();
    let cancelled = blocking(shared, move |shared| shared.is_cancelled(&id))
        .await
        .unwrap_or(false);
    if cancelled {
        state.jobs.forget(&job.id);
    }
    cancelled
}

/// Passes on the cancellation of a published job held here; kept for a later heartbeat when the
/// server does not answer (so that no other replica runs or answers it after its 204).
pub(crate) async fn cancel_published(state: &AppState, job: &Job) {
    let Some(shared) = state.jobs.shared().filter(|_| job.is_published()) else {
        return;
    };
    let (id, retention) = (job.id.clone(), state.jobs.settings().retention);
    let answered = {
        let id = id.clone();
        blocking(shared, move |shared| shared.cancel(&id, retention)).await
    };
    if answered.is_none() {
        state.jobs.cancel_later(id);
    }
}

/// Cancels job `id` of the key `owner` through the shared server; whether there was one (an
/// error when the server cannot say).
pub async fn cancel(state: &AppState, id: &str, owner: Option<usize>) -> Result<bool, ApiError> {
    if find(state, id, owner).await?.is_none() {
        return Ok(false);
    }
    let Some(shared) = state.jobs.shared() else {
        return Ok(false);
    };
    let (id, retention) = (id.to_string(), state.jobs.settings().retention);
    blocking(shared, move |shared| shared.cancel(&id, retention))
        .await
        .ok_or(ApiError::JobStoreUnavailable {
            retry_after_seconds: 2,
        })
}
