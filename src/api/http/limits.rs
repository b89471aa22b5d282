//! Per-request limits beyond the body size.

use std::time::Duration;

use crate::api::http::problem::{ApiError, FieldError, TimedOutWork};
use crate::domain::progress;
use crate::machinery::model_budget::{BudgetRefusal, ModelBudget};

/// Default maximum number of vehicles in one `POST /tvi`.
pub(crate) const DEFAULT_MAX_VEHICLES: usize = 10_000;
/// Default maximum number of measurements over all vehicles of one `POST /tvi`.
pub(crate) const DEFAULT_MAX_MEASUREMENTS: usize = 100_000;
/// Default maximum number of situations in one `POST /levels`.
pub(crate) const DEFAULT_MAX_LEVEL_SITUATIONS: usize = 10;
/// Default maximum number of distances of one situation of `POST /levels`.
pub(crate) const DEFAULT_MAX_LEVEL_DISTANCES: usize = 10;
/// Default for [`RequestLimits::body_read_timeout`].
pub(crate) const DEFAULT_BODY_READ_TIMEOUT_SECONDS: f64 = 10.0;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RequestLimits {
    pub max_vehicles: usize,
    pub max_measurements: usize,
    /// Situations in one `POST /levels`.
    pub max_level_situations: usize,
    /// Distances of one situation of `POST /levels`.
    pub max_level_distances: usize,
    /// Longest time to receive a request body once the request holds a place in the worker
    /// queue: a slow upload must not keep others out.
    pub body_read_timeout: Duration,
    /// The request timeout, which also bounds track–ground computations; none for the
    /// `compute` command.
    pub request_timeout: Option<Duration>,
}

impl Default for RequestLimits {
    fn default() -> Self {
        Self {
            max_vehicles: DEFAULT_MAX_VEHICLES,
            max_measurements: DEFAULT_MAX_MEASUREMENTS,
            max_level_situations: DEFAULT_MAX_LEVEL_SITUATIONS,
            max_level_distances: DEFAULT_MAX_LEVEL_DISTANCES,
            body_read_timeout: Duration::from_secs_f64(DEFAULT_BODY_READ_TIMEOUT_SECONDS),
            request_timeout: Some(Duration::from_secs(30)),
        }
    }
}

/// The answers of model work that is refused or runs out of time.
pub(crate) trait ModelWorkAnswer {
    /// The answer when the request's deadline passes during a computation (on the thread that
    /// runs the request's work, whose progress says how far it got).
    fn timeout(&self) -> ApiError;
}

impl ModelWorkAnswer for ModelBudget {
    fn timeout(&self) -> ApiError {
        ApiError::Timeout {
            limit_seconds: self.time_limit.map_or(0.0, |t| t.as_secs_f64()),
            work: TimedOutWork::from_progress(progress::current().map(|p| p.snapshot()), None),
            job: self.job,
        }
    }
}

/// The answer to a refused admission.
pub(crate) trait RefusalAnswer {
    /// A 422 at `pointer` with `context` around the reason, or a 503.
    fn at(self, pointer: &str, context: impl FnOnce(String) -> String) -> ApiError;
}

impl RefusalAnswer for BudgetRefusal {
    fn at(self, pointer: &str, context: impl FnOnce(String) -> String) -> ApiError {
        match self {
            BudgetRefusal::TooLong(reason) => {
                ApiError::invalid(vec![FieldError::new(pointer, context(reason))])
            }
            BudgetRefusal::Busy {
                detail,
                retry_after_seconds,
            } => ApiError::Busy {
                detail,
                retry_after_seconds,
            },
        }
    }
}
