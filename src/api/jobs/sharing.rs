//! Jobs shared by replicas through the server of `--cache-url` ([`crate::jobs::shared`]): a
//! job's record published, its answer recorded, read and cancelled by any replica. Every call to
//! the server runs on the blocking pool, and a server that does not answer leaves each job on
//! its replica: it is then answered there only, and published once the server is back
//! ([`super::takeover`]).

use std::sync::Arc;

use crate::jobs::shared::SharedJobs;
use crate::jobs::{Job, JobView};
use crate::state::AppState;
use crate::valkey::ValkeyError;

/// Runs a call to the server on the blocking pool; `None` when it failed (already logged and
/// counted by the connection).
pub async fn blocking<T: Send + 'static>(
    shared: &Arc<SharedJobs>,
    call: impl FnOnce(&SharedJobs) -> Result<T, crate::valkey::ValkeyError> + Send + 'static,
) -> Option<T> {
    let shared = shared.clone();
    tokio::task::spawn_blocking(move || call(&shared).ok())
        .await
        .ok()
        .flatten()
}

/// Publishes a job this replica has just taken, with its request.
pub async fn publish(state: &AppState, job: &Arc<Job>) {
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

/// Records a finished job's answer for the other replicas (its record first, if the server
/// restarted empty since it was published); on the blocking pool's thread.
pub fn record_answer(shared: &SharedJobs, job: &Job, owner_tag: String) -> Result<(), ValkeyError> {
    let Some(answer) = job.answer() else {
        return Ok(());
    };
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
    job.mark_answer_recorded();
    Ok(())
}

/// [`record_answer`] from a task; a server that does not answer now gets it at a later
/// heartbeat ([`super::takeover`]).
pub async fn publish_answer(state: &AppState, job: &Arc<Job>) {
    let Some(shared) = state.jobs.shared() else {
        return;
    };
    let (job, owner_tag) = (job.clone(), state.api_keys.owner_tag(job.owner()));
    blocking(shared, move |shared| record_answer(shared, &job, owner_tag)).await;
}

/// Job `id` of the key `owner` as the shared server holds it (another replica's job).
pub async fn find(state: &AppState, id: &str, owner: Option<usize>) -> Option<JobView> {
    let shared = state.jobs.shared()?;
    let owner_tag = state.api_keys.owner_tag(owner);
    let id = id.to_string();
    let record = blocking(shared, move |shared| shared.get(&id)).await??;
    (record.owner_tag == owner_tag).then(|| JobView::of_record(record))
}

/// Whether a job held here was cancelled through another replica (then it is forgotten here
/// too); `false` when the server does not answer.
pub async fn cancelled_elsewhere(state: &AppState, job: &Arc<Job>) -> bool {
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
pub async fn cancel_published(state: &AppState, job: &Job) {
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

/// Cancels job `id` of the key `owner` through the shared server; whether there was one.
pub async fn cancel(state: &AppState, id: &str, owner: Option<usize>) -> bool {
    if find(state, id, owner).await.is_none() {
        return false;
    }
    let Some(shared) = state.jobs.shared() else {
        return false;
    };
    let (id, retention) = (id.to_string(), state.jobs.settings().retention);
    blocking(shared, move |shared| shared.cancel(&id, retention))
        .await
        .unwrap_or(false)
}
