//! A warning passed on with an answer: its code, where in the request, and the bands it is about.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
pub struct Warning {
    /// `unpaired_bands`, `bands_not_in_every_measurement`, `force_density_outlier`,
    /// `distance_mismatch`, `below_noise_floor`, `partial_impact_bands`.
    pub code: String,
    /// JSON pointer into the request.
    pub pointer: String,
    pub detail: String,
    /// The bands concerned (nominal centres).
    pub bands_hz: Vec<f64>,
}
