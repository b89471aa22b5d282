//! The body and answer of `POST /transfer-mobility/predict`.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::api::input::site::dto::{BandAveragingInput, CouplingInput, GroundInput, TrackInput};
use crate::api::input::spectrum::Spectrum;

/// A site for the track–ground model and where to compute TM_L.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct PredictRequest {
    /// Default: the ballasted track of paper Table 2.
    #[serde(default)]
    pub track: Option<TrackInput>,
    /// Default: the paper's medium soil as a homogeneous half-space.
    #[serde(default)]
    pub ground: Option<GroundInput>,
    /// Receiver distances from the track centre line, m: 1 to 10 of them, each 1–100, distinct.
    #[schema(example = json!([8, 16, 32]), min_items = 1, max_items = 10)]
    pub distances_m: Vec<f64>,
    /// Bands by nominal centre, 1–315 Hz; default every band from 1 to 250 Hz.
    #[serde(default)]
    #[schema(example = json!([10, 12.5, 16, 20, 25, 31.5, 40, 50, 63, 80]), min_items = 1, max_items = 26)]
    pub bands_hz: Option<Vec<f64>>,
    #[serde(default)]
    pub band_averaging: Option<BandAveragingInput>,
    /// With `energy` averaging: frequencies per band, 1–16, default 5.
    #[serde(default)]
    #[schema(minimum = 1, maximum = 16)]
    pub frequencies_per_band: Option<usize>,
    #[serde(default)]
    pub coupling: Option<CouplingInput>,
}

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
pub struct PredictResponse {
    /// One per requested distance, in the request's order.
    pub transfer_mobilities: Vec<DistanceMobility>,
    /// Rail receptance at the load at every frequency computed, for a unit vertical force shared by
    /// both rails (a wheelset's total force, at the track centre): under symmetric loading the
    /// receptance per wheel (per rail) is twice this. Absent for track `none`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub track_receptance: Option<Vec<Receptance>>,
    pub parameters_used: ParametersUsed,
    /// Whether every along-track integral met its tolerance and, with `rigid_strip`, the strip's
    /// stress basis sufficed (κ·a ≤ 30, κ = 2πf over the slowest S wave speed, a the half-width).
    pub converged: bool,
    /// The frequencies whose along-track integral did not meet its tolerance or whose rigid strip
    /// needed more basis functions than it has (the values are still the best estimate within the
    /// interval budget, and within about 0.6 dB for the rigid strip); absent when all did.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub unconverged_frequencies_hz: Vec<f64>,
    /// Wall-clock time the model took for this site (also for a cached answer: the time it took
    /// when computed), ms.
    pub computation_time_ms: f64,
    /// Whether the answer came from the cache of identical requests.
    pub cached: bool,
    /// Version of the track–ground model.
    #[schema(example = 1)]
    pub model_version: u32,
}

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
pub struct DistanceMobility {
    #[schema(example = 16)]
    pub distance_m: f64,
    /// TM_L in dB re 1 (m/s)/(N/m^0.5).
    pub line_transfer_mobility: Spectrum,
}

/// Displacement of the rails at the load per unit total force on both rails, m/N.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
pub struct Receptance {
    pub frequency_hz: f64,
    pub real_m_per_n: f64,
    pub imaginary_m_per_n: f64,
    pub magnitude_m_per_n: f64,
    /// Phase in degrees (e^{+iωt}: negative for a lagging displacement).
    pub phase_deg: f64,
}

/// Every parameter the model used, defaults filled in.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
pub struct ParametersUsed {
    pub track: TrackInput,
    pub ground: GroundInput,
    pub distances_m: Vec<f64>,
    pub bands_hz: Vec<f64>,
    pub band_averaging: BandAveragingInput,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frequencies_per_band: Option<usize>,
    pub coupling: CouplingInput,
}
