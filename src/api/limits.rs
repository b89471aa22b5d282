//! Per-request limits beyond the body size.

use std::time::Duration;

/// Default maximum number of vehicles in one `POST /tvi`.
pub const DEFAULT_MAX_VEHICLES: usize = 10_000;
/// Default maximum number of measurements over all vehicles of one `POST /tvi`.
pub const DEFAULT_MAX_MEASUREMENTS: usize = 100_000;
/// Default for [`RequestLimits::body_read_timeout`].
pub const DEFAULT_BODY_READ_TIMEOUT_SECONDS: f64 = 10.0;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RequestLimits {
    pub max_vehicles: usize,
    pub max_measurements: usize,
    /// Longest time to receive a request body once the request holds a place in the worker
    /// queue: a slow upload must not keep others out.
    pub body_read_timeout: Duration,
}

impl Default for RequestLimits {
    fn default() -> Self {
        Self {
            max_vehicles: DEFAULT_MAX_VEHICLES,
            max_measurements: DEFAULT_MAX_MEASUREMENTS,
            body_read_timeout: Duration::from_secs_f64(DEFAULT_BODY_READ_TIMEOUT_SECONDS),
        }
    }
}
