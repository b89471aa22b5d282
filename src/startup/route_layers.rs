//! What every matched route runs before its handler, as one layer: access control, then the
//! request timeout around the route rules, jobs and the handler. As four `from_fn` layers they
//! cloned four states and boxed four futures and services per request; as one, the state is one
//! reference count and the steps are plain calls, in the same order.

use std::future::Future;
use std::sync::Arc;
use std::time::Duration;

use axum::extract::{Request, State};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

use crate::api::http::auth;
use crate::api::http::problem::{ApiError, TimedOutWork};
use crate::api::http::route_rules::RouteRules;
use crate::api::jobs::submit;
use crate::api::state::AppState;
use crate::domain::progress::WorkProgress;
use crate::machinery::jobs::JobContext;
use crate::machinery::metrics::Metrics;
use crate::machinery::work_ledger::Lane;
use crate::machinery::worker_pool::WorkerPool;

/// The state of [`every_route`], shared by all requests.
#[derive(Clone)]
pub(crate) struct RouteLayers(Arc<Steps>);

struct Steps {
    state: AppState,
    rules: RouteRules,
    timeout: TimeoutPolicy,
}

impl RouteLayers {
    pub fn new(state: AppState, rules: RouteRules, request_timeout: Duration) -> Self {
        let timeout = TimeoutPolicy {
            limit: request_timeout,
            metrics: state.metrics.clone(),
            pool: state.pool.clone(),
        };
        Self(Arc::new(Steps {
            state,
            rules,
            timeout,
        }))
    }
}

/// The layer: a request without the key it needs is refused before anything else; the rest runs
/// within the request timeout.
pub(crate) async fn every_route(
    State(layers): State<RouteLayers>,
    request: Request,
    next: Next,
) -> Response {
    let steps = &layers.0;
    let request = match auth::admit(&steps.state.api_keys, request) {
        Ok(request) => request,
        Err(refused) => return refused,
    };
    steps
        .timeout
        .run(request, |request| async move {
            if let Err(refused) = steps.rules.check(&request) {
                return refused;
            }
            submit::respond_async(&steps.state, request, next).await
        })
        .await
}

/// The request timeout, where to count its expiries, and the pool whose model work a timed-out
/// request may have been waiting for.
#[derive(Clone)]
pub(crate) struct TimeoutPolicy {
    pub limit: Duration,
    pub metrics: Arc<Metrics>,
    pub pool: WorkerPool,
}

impl TimeoutPolicy {
    /// Answers 503 problem+json when `inner` takes longer than the limit, saying what becomes of
    /// the request's work: the request's computations count into a progress of its own (a
    /// request extension), which tells whether it waited for a computation that goes on.
    pub async fn run<F, Fut>(&self, mut request: Request, inner: F) -> Response
    where
        F: FnOnce(Request) -> Fut,
        Fut: Future<Output = Response>,
    {
        // A job taken over from another replica runs through the whole router: its time limit
        // and its progress are the job's (set before it came in), not a request's.
        // A job submission is not timed either: its 202 comes within its `wait` (at most
        // `MAX_WAIT`), its body within the body-read timeout, and its work runs under the job's
        // own time limit; timing it out would orphan a job nobody could poll or cancel.
        if request.extensions().get::<JobContext>().is_some()
            || submit::job_submission(&request).is_some()
        {
            return inner(request).await;
        }
        let progress = Arc::new(WorkProgress::default());
        request.extensions_mut().insert(progress.clone());
        match tokio::time::timeout(self.limit, inner(request)).await {
            Ok(response) => response,
            Err(_) => self.timed_out(&progress),
        }
    }

    fn timed_out(&self, progress: &WorkProgress) -> Response {
        self.metrics.record_timeout();
        // The computation waited for ends with the work admitted before: about then.
        let shared_ends_s = self
            .pool
            .ledger()
            .forecast(0.0, self.pool.workers(), Lane::Synchronous)
            .ahead_s;
        let retry_after = (shared_ends_s.ceil() as u64).clamp(1, 3600);
        ApiError::Timeout {
            limit_seconds: self.limit.as_secs_f64(),
            work: TimedOutWork::from_progress(Some(progress.snapshot()), Some(retry_after)),
            job: false,
        }
        .into_response()
    }
}

#[cfg(test)]
mod tests {
    use axum::body::Body;
    use axum::http::StatusCode;

    use super::*;

    // A request is cut off at the request timeout (503); the run of a job taken over from another
    // replica carries the job's time limit instead, and the request timeout leaves it alone. The
    // limit is zero: it has passed at the timer's first tick, long before the handler's 50 ms.
    #[tokio::test]
    async fn a_resumed_jobs_run_is_not_cut_off_at_the_request_timeout() {
        let policy = TimeoutPolicy {
            limit: Duration::ZERO,
            metrics: Arc::new(Metrics::new()),
            pool: WorkerPool::new(1, 1),
        };
        let never_answers = |_: Request| std::future::pending::<Response>();
        let plain = policy.run(Request::new(Body::empty()), never_answers).await;
        assert_eq!(plain.status(), StatusCode::SERVICE_UNAVAILABLE);
        let mut resumed = Request::new(Body::empty());
        resumed.extensions_mut().insert(JobContext {
            time_limit: Duration::from_secs(60),
            owner: None,
        });
        let answers_later = |_: Request| async {
            tokio::time::sleep(Duration::from_millis(50)).await;
            StatusCode::OK.into_response()
        };
        assert_eq!(
            policy.run(resumed, answers_later).await.status(),
            StatusCode::OK
        );
    }
}
