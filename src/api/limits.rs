//! Per-request size limits beyond the body size.

/// Default maximum number of vehicles in one `POST /tvi`.
pub const DEFAULT_MAX_VEHICLES: usize = 10_000;
/// Default maximum number of measurements over all vehicles of one `POST /tvi`.
pub const DEFAULT_MAX_MEASUREMENTS: usize = 100_000;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RequestLimits {
    pub max_vehicles: usize,
    pub max_measurements: usize,
}

impl Default for RequestLimits {
    fn default() -> Self {
        Self {
            max_vehicles: DEFAULT_MAX_VEHICLES,
            max_measurements: DEFAULT_MAX_MEASUREMENTS,
        }
    }
}
