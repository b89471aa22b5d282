//! The limits on the size of a request: of the `compute` and `levels` commands, and the server's.

use clap::Args;

use super::parsers::parse_level_count;
use crate::api::http::limits::{
    DEFAULT_MAX_LEVEL_DISTANCES, DEFAULT_MAX_LEVEL_SITUATIONS, DEFAULT_MAX_MEASUREMENTS,
    DEFAULT_MAX_VEHICLES, RequestLimits,
};

/// The limits that apply to the `compute` command's request.
#[derive(Clone, Copy, Debug, Args)]
pub struct ComputeLimits {
    /// Maximum number of vehicles in the request; more are refused as the server refuses them.
    #[arg(long, env = "TVI_MAX_VEHICLES", default_value_t = DEFAULT_MAX_VEHICLES)]
    pub max_vehicles: usize,
    /// Maximum number of measurements over all vehicles of the request; more are refused as
    /// the server refuses them.
    #[arg(long, env = "TVI_MAX_MEASUREMENTS", default_value_t = DEFAULT_MAX_MEASUREMENTS)]
    pub max_measurements: usize,
}

impl ComputeLimits {
    /// The limits of the request, without timeouts.
    pub fn without_timeouts(self) -> RequestLimits {
        RequestLimits {
            max_vehicles: self.max_vehicles,
            max_measurements: self.max_measurements,
            request_timeout: None,
            ..RequestLimits::default()
        }
    }
}

/// The limits that apply to the `levels` command's request.
#[derive(Clone, Copy, Debug, Args)]
pub struct LevelsLimits {
    /// Maximum number of situations in the request; more are refused as the server refuses them.
    #[arg(long, env = "TVI_MAX_LEVEL_SITUATIONS", default_value_t = DEFAULT_MAX_LEVEL_SITUATIONS,
          value_parser = parse_level_count)]
    pub max_level_situations: usize,
    /// Maximum number of receiver distances of one situation; more are refused as the server
    /// refuses them.
    #[arg(long, env = "TVI_MAX_LEVEL_DISTANCES", default_value_t = DEFAULT_MAX_LEVEL_DISTANCES,
          value_parser = parse_level_count)]
    pub max_level_distances: usize,
}

impl LevelsLimits {
    /// The limits of the request, without timeouts.
    pub fn without_timeouts(self) -> RequestLimits {
        RequestLimits {
            max_level_situations: self.max_level_situations,
            max_level_distances: self.max_level_distances,
            request_timeout: None,
            ..RequestLimits::default()
        }
    }
}

/// The server's limits on the size of a request, of each endpoint that has them.
#[derive(Clone, Copy, Debug, Args)]
pub struct BatchLimits {
    /// Maximum number of vehicles in one POST /tvi; more are refused with 422.
    #[arg(long, env = "TVI_MAX_VEHICLES", default_value_t = DEFAULT_MAX_VEHICLES)]
    pub max_vehicles: usize,
    /// Maximum number of measurements over all vehicles of one POST /tvi; more are refused with 422.
    #[arg(long, env = "TVI_MAX_MEASUREMENTS", default_value_t = DEFAULT_MAX_MEASUREMENTS)]
    pub max_measurements: usize,
    /// Maximum number of situations in one POST /levels; more are refused with 422.
    #[arg(long, env = "TVI_MAX_LEVEL_SITUATIONS", default_value_t = DEFAULT_MAX_LEVEL_SITUATIONS,
          value_parser = parse_level_count)]
    pub max_level_situations: usize,
    /// Maximum number of receiver distances of one situation of POST /levels; more are refused with 422.
    #[arg(long, env = "TVI_MAX_LEVEL_DISTANCES", default_value_t = DEFAULT_MAX_LEVEL_DISTANCES,
          value_parser = parse_level_count)]
    pub max_level_distances: usize,
}

impl Default for BatchLimits {
    fn default() -> Self {
        Self {
            max_vehicles: DEFAULT_MAX_VEHICLES,
            max_measurements: DEFAULT_MAX_MEASUREMENTS,
            max_level_situations: DEFAULT_MAX_LEVEL_SITUATIONS,
            max_level_distances: DEFAULT_MAX_LEVEL_DISTANCES,
        }
    }
}

impl BatchLimits {
    /// The limits of a request, before the server's timeouts are added.
    pub fn without_timeouts(self) -> RequestLimits {
        RequestLimits {
            max_vehicles: self.max_vehicles,
            max_measurements: self.max_measurements,
            max_level_situations: self.max_level_situations,
            max_level_distances: self.max_level_distances,
            request_timeout: None,
            ..RequestLimits::default()
        }
    }
}
