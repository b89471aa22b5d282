//! Per-request limits beyond the body size.

use std::time::{Duration, Instant};

/// Default maximum number of vehicles in one `POST /tvi`.
pub const DEFAULT_MAX_VEHICLES: usize = 10_000;
/// Default maximum number of measurements over all vehicles of one `POST /tvi`.
pub const DEFAULT_MAX_MEASUREMENTS: usize = 100_000;
/// Default maximum number of situations in one `POST /levels`.
pub const DEFAULT_MAX_LEVEL_SITUATIONS: usize = 10;
/// Default maximum number of distances of one situation of `POST /levels`.
pub const DEFAULT_MAX_LEVEL_DISTANCES: usize = 10;
/// Default for [`RequestLimits::body_read_timeout`].
pub const DEFAULT_BODY_READ_TIMEOUT_SECONDS: f64 = 10.0;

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

/// What the track–ground computation of one request may use.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelBudget {
    pub threads: usize,
    /// Wall-clock time from the start of the computation (the request timeout).
    pub time_limit: Option<Duration>,
}

impl ModelBudget {
    /// All the machine's cores, no time limit (the `compute` command, benches).
    pub fn unlimited() -> Self {
        Self {
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
            time_limit: None,
        }
    }

    pub fn deadline(&self, started: Instant) -> Option<Instant> {
        self.time_limit.map(|limit| started + limit)
    }

    /// What is left of this budget for a later stage of a request that started at `started`:
    /// one request timeout bounds all its computations together.
    pub fn remaining(&self, started: Instant) -> Self {
        Self {
            threads: self.threads,
            time_limit: self
                .time_limit
                .map(|limit| limit.saturating_sub(started.elapsed())),
        }
    }

    /// Why a time-history analysis estimated at `single_thread_seconds` does not fit, if it does
    /// not: an analysis runs on one thread, whatever the budget's threads.
    pub fn analysis_refusal(&self, single_thread_seconds: f64) -> Option<String> {
        let limit = self.time_limit?.as_secs_f64();
        (single_thread_seconds > limit).then(|| {
            format!(
                "analysing this record would take about {single_thread_seconds:.1} s on one worker \
                 thread, more than the {limit:.1} s left of the request timeout; send a shorter \
                 record, one at a lower sampling rate, or a window other than passage (which \
                 filters the record twice)"
            )
        })
    }

    /// Why a computation estimated at `single_thread_seconds` does not fit, if it does not.
    pub fn refusal(&self, single_thread_seconds: f64) -> Option<String> {
        let limit = self.time_limit?.as_secs_f64();
        let expected = single_thread_seconds / self.threads.max(1) as f64;
        (expected > limit).then(|| {
            format!(
                "this site would take about {expected:.0} s on {} worker thread(s), more than the \
                 {limit:.0} s left of the request timeout; ask for fewer bands, frequencies per band or \
                 distances, nearer receivers, a stiffer or more damped ground, or a smaller wave-speed \
                 contrast",
                self.threads
            )
        })
    }
}
