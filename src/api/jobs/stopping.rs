//! What becomes of the jobs when the service stops (SIGTERM): no new one is taken (503
//! `stopping`), the queued ones are given up at once (they would not start in time), the running
//! ones are finished within the shutdown grace, and whatever is unfinished at its end is given
//! up too. A job given up answers the `stopping` problem to whoever polls it until the process
//! exits; with a shared server (`--cache-url`) it is left to another replica instead, which takes
//! it over once its lease has ended.

use std::time::{Duration, Instant};

use crate::api::http::problem::ApiError;
use crate::api::jobs::answer;
use crate::api::state::AppState;
use crate::machinery::jobs::{Job, STOPPING_RETRY_AFTER_SECONDS};

/// How often the drain looks at its jobs.
const LOOK_EVERY: Duration = Duration::from_millis(50);

/// After the last job has finished, how long its answer stays reachable before the connections
/// close: a client polling at the `Retry-After: 1` of its 202 gets it.
const LAST_ANSWER_LINGER: Duration = Duration::from_secs(2);

/// A job the drain gave up.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AbandonedJob {
    pub id: String,
    pub operation: String,
    /// `queued` (given up at the signal) or `running` (unfinished at the end of the grace).
    pub state: &'static str,
    /// Model frequencies done of those planned, when it gave up.
    pub done_frequencies: u64,
    pub planned_frequencies: u64,
}

/// What the drain did with the jobs.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct JobsDrain {
    /// Jobs that were running at the signal and finished within the grace.
    pub finished: Vec<String>,
    pub abandoned: Vec<AbandonedJob>,
    /// Abandoned jobs are left to other replicas (a shared server holds them).
    pub left_to_replicas: bool,
}

/// Stops taking jobs and finishes the running ones until `deadline`.
pub async fn drain(state: &AppState, deadline: Instant) -> JobsDrain {
    state.jobs.begin_stopping();
    let mut drain = JobsDrain {
        left_to_replicas: state.jobs.shared().is_some(),
        ..JobsDrain::default()
    };
    let (queued, running) = state.jobs.unfinished();
    for job in &queued {
        give_up(state, job, "queued", &mut drain).await;
    }
    let mut waiting: Vec<_> = running;
    loop {
        let (done, unfinished): (Vec<_>, Vec<_>) =
            waiting.into_iter().partition(|job| job.answer().is_some());
        drain.finished.extend(done.iter().map(|job| job.id.clone()));
        waiting = unfinished;
        if waiting.is_empty() || Instant::now() >= deadline {
            break;
        }
        tokio::time::sleep(LOOK_EVERY.min(deadline.saturating_duration_since(Instant::now())))
            .await;
    }
    for job in &waiting {
        give_up(state, job, "running", &mut drain).await;
    }
    if !drain.finished.is_empty() {
        let linger = LAST_ANSWER_LINGER.min(deadline.saturating_duration_since(Instant::now()));
        tokio::time::sleep(linger).await;
    }
    drain
}

async fn give_up(state: &AppState, job: &Job, what: &'static str, drain: &mut JobsDrain) {
    let progress = job.progress();
    let problem = answer::problem(ApiError::Stopping {
        retry_after_seconds: STOPPING_RETRY_AFTER_SECONDS,
    })
    .await;
    state.jobs.abandon(job, problem);
    drain.abandoned.push(AbandonedJob {
        id: job.id.clone(),
        operation: job.operation.clone(),
        state: what,
        done_frequencies: progress.done_frequencies,
        planned_frequencies: progress.planned_frequencies,
    });
}
