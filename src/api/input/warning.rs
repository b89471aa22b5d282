//! A warning passed on with an answer: its code, where in the request, and the bands it is about.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
pub struct Warning {
    /// `unpaired_bands`, `bands_not_in_every_measurement`, `force_density_outlier`,
    /// `distance_mismatch`, `below_noise_floor`, `partial_impact_bands`, `implausible_input`
    /// (a spectrum outside its plausible range, computed as `plausibility: "warn"` asked).
    pub code: String,
    /// JSON pointer into the request.
    pub pointer: String,
    pub detail: String,
    /// The bands concerned (nominal centres).
    pub bands_hz: Vec<f64>,
}

impl Warning {
    /// One line for a report: "code at pointer: detail (bands … Hz)".
    pub(crate) fn in_words(&self) -> String {
        let bands: Vec<String> = self.bands_hz.iter().map(|b| b.to_string()).collect();
        let bands = match bands.is_empty() {
            true => String::new(),
            false => format!(" (bands {} Hz)", bands.join(", ")),
        };
        format!("{} at {}: {}{bands}", self.code, self.pointer, self.detail)
    }
}
