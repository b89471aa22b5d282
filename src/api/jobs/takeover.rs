//! The heartbeat of the jobs this replica runs, and the takeover of the jobs of replicas that
//! died (`--cache-url`, [`crate::machinery::jobs::valkey_records`]).

use std::time::{Duration, Instant, SystemTime};

use axum::Router;
use axum::body::Body;
use axum::http::Request;
use tower::ServiceExt;
use tracing::Instrument;

use crate::api::http::problem::ApiError;
use crate::api::jobs::answer;
use crate::api::jobs::sharing::{blocking, publish_answer, record_answer};
use crate::api::jobs::submit::keep_answer;
use crate::api::state::AppState;
use crate::machinery::jobs::ResumedJob;
use crate::machinery::jobs::valkey_records::{JobRecord, LEASE, Lease, MAX_ATTEMPTS};

/// How often this replica renews its jobs' leases and looks for jobs of replicas that died.
const HEARTBEAT_INTERVAL: Duration = Duration::from_secs(1);

/// Every second: renews the leases of this replica's unfinished jobs (publishing those the
/// server does not hold), forgets those cancelled through another replica or taken over by
/// one, and takes over, as far as it has room, jobs whose replica stopped renewing them.
pub(crate) async fn share_jobs(state: AppState, router: Router) {
    let Some(shared) = state.jobs.shared().cloned() else {
        return;
    };
    let mut tick = tokio::time::interval(HEARTBEAT_INTERVAL);
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
    // Since when the server has answered every heartbeat: a replica takes jobs over only after
    // a whole lease of it, so that after an outage (or its own start) the replicas still
    // running their jobs renew them before anyone takes them for orphans.
    let mut answering_since: Option<Instant> = None;
    loop {
        tick.tick().await;
        let jobs = state.jobs.unsettled();
        let cancellations = state.jobs.take_pending_cancellations();
        let (keys, retention) = (state.api_keys.clone(), state.jobs.settings().retention);
        let heartbeats = blocking(&shared, move |shared| {
            let mut ended = Vec::new();
            for id in &cancellations {
                shared.cancel(id, retention)?;
            }
            for job in &jobs {
                let owner_tag = keys.owner_tag(job.owner());
                if job.answer().is_some() {
                    // One answer the server refuses must not stop the other leases' renewal.
                    match record_answer(shared, job, owner_tag) {
                        Err(error) if error.is_unreachable() => return Err(error),
                        Err(error) => {
                            tracing::debug!(job = %job.id, %error, "recording the answer failed")
                        }
                        Ok(()) => {}
                    }
                    continue;
                }
                let lease = if job.is_published() {
                    shared.heartbeat(&job.id, job.progress())?
                } else {
                    Lease::Unknown
                };
                match lease {
                    Lease::Renewed => {}
                    Lease::Ended => ended.push(job.id.clone()),
                    Lease::Unknown => {
                        shared.create(&job.record(owner_tag))?;
                        job.mark_published();
                    }
                }
            }
            // Also the liveness of the connection when there are no jobs: the mark says how
            // long the server has held its records (set again at once after a flush).
            shared.recently_emptied()?;
            Ok(ended)
        })
        .await;
        let Some(ended) = heartbeats else {
            // What was not passed on is tried again at the next tick.
            answering_since = None;
            continue;
        };
        let since = *answering_since.get_or_insert_with(Instant::now);
        for id in ended {
            tracing::info!(job = %id, "job cancelled or run by another replica: stopped here");
            state.jobs.forget(&id);
        }
        // A stopping replica takes over nothing: it is finishing its own jobs.
        if since.elapsed() < LEASE + HEARTBEAT_INTERVAL || state.jobs.is_stopping() {
            continue;
        }
        let free = state.jobs.free_places();
        let Some(orphans) = blocking(&shared, move |shared| shared.claim_orphans(free)).await
        else {
            answering_since = None;
            continue;
        };
        for record in orphans {
            take_over(&state, &router, record).await;
        }
    }
}

/// Runs again here a job whose replica stopped, or records it failed with the reason it cannot
/// be.
async fn take_over(state: &AppState, router: &Router, record: JobRecord) {
    // Ours already (its heartbeat was late): it renews its lease at the next tick.
    if state.jobs.holds(&record.id) {
        return;
    }
    let Some(shared) = state.jobs.shared() else {
        return;
    };
    let owner = state.api_keys.index_of_tag(&record.owner_tag);
    let Ok(job) = state.jobs.adopt(&record, owner.flatten()) else {
        // No room after all: its lease ends again and another replica (or this one) tries.
        return;
    };
    let id = job.id.clone();
    let Some(runs) = blocking(shared, move |shared| shared.begin_run(&id)).await else {
        // The server went away between the claim and the run: its lease ends again.
        state.jobs.forget(&job.id);
        return;
    };
    job.mark_published();
    let age = SystemTime::now()
        .duration_since(record.submitted_at)
        .unwrap_or_default();
    let remaining = record.time_limit.saturating_sub(age);
    let lost = if runs > MAX_ATTEMPTS {
        Some(format!(
            "it was run {MAX_ATTEMPTS} times, and each replica stopped"
        ))
    } else if record.request.is_none() {
        Some("its request was too large to keep for another replica".to_string())
    } else if owner.is_none() {
        Some("its API key is not accepted by the replica that took it over".to_string())
    } else {
        None
    };
    tracing::warn!(job = %job.id, operation = %job.operation, run = runs,
        lost = lost.is_some(), "taking over a job whose replica stopped");
    let stored = match (lost, record.request) {
        (None, Some(stored)) if !remaining.is_zero() => Ok(stored),
        (None, Some(_)) => Err("its time limit has passed".to_string()),
        (Some(reason), _) => Err(reason),
        (None, None) => Err("its request was not kept".to_string()),
    };
    let built = stored.and_then(|stored| {
        let mut builder = Request::builder()
            .method(stored.method.as_str())
            .uri(stored.uri.as_str());
        for (name, value) in &stored.headers {
            builder = builder.header(name.as_str(), value.as_str());
        }
        builder
            .body(Body::from(stored.body.clone()))
            .map(|request| (request, stored))
            .map_err(|error| format!("its request cannot be rebuilt ({error})"))
    });
    let (mut request, stored) = match built {
        Ok(parts) => parts,
        Err(reason) => {
            job.finish(answer::problem(ApiError::JobLost { reason }).await);
            publish_answer(state, &job).await;
            return;
        }
    };
    job.keep_request(stored);
    request.extensions_mut().insert(ResumedJob {
        owner: owner.flatten(),
    });
    request.extensions_mut().insert(job.context());
    request.extensions_mut().insert(job.progress.clone());
    let router = router.clone();
    // As a submitted job's: its work logs under the job's span, here on the replica that took
    // it over.
    let span =
        tracing::info_span!("job", id = %job.id, operation = %job.operation, taken_over = true);
    let computing = tokio::spawn(
        async move {
            match router.oneshot(request).await {
                Ok(response) => response,
                Err(never) => match never {},
            }
        }
        .instrument(span.clone()),
    );
    job.attach(computing.abort_handle());
    tokio::spawn(keep_answer(state.clone(), job, computing).instrument(span));
}
