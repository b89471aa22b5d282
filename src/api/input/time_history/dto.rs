//! `POST /spectra/time-history`, and a measurement's `velocity_time_history` in `POST /tvi`.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// A recorded time signal of a passage and how to analyse it.
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"sampling_rate_hz": 256, "quantity": "velocity", "unit": "mm/s",
    "samples": [0.0, 0.12, 0.2, 0.17, 0.05, -0.09, -0.19, -0.18, -0.07, 0.07, 0.18, 0.19]}))]
pub struct TimeHistoryRequest {
    /// Samples per second, above 0 and at most 1 MHz; the bands reach up to 45 % of it.
    #[schema(example = 4096)]
    pub sampling_rate_hz: f64,
    /// At least 2 finite samples in `unit`, at the constant rate.
    pub samples: Vec<f64>,
    #[serde(default)]
    pub quantity: SignalQuantity,
    /// The samples' unit; default the SI unit of `quantity` (`m/s`, `m/s^2`).
    #[serde(default)]
    pub unit: Option<SignalUnit>,
    /// What the levels are the L_eq of: `whole` (default), `passage`, or `{"start_s", "end_s"}`
    /// from the first sample.
    #[serde(default)]
    pub window: WindowInput,
    /// `leq` (default): only the L_eq over the window; `fast`, `slow` or `1s`: also the maximum
    /// running r.m.s. level per band with that weighting.
    #[serde(default)]
    pub time_weighting: TimeWeightingInput,
    /// For `window` `passage`: dB below the maximum running level where the passage starts and
    /// ends (default 10).
    #[serde(default)]
    pub passage_threshold_db: Option<f64>,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum SignalQuantity {
    #[default]
    Velocity,
    /// Integrated to velocity band by band.
    Acceleration,
}

/// Unit of the samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
pub enum SignalUnit {
    #[serde(rename = "m/s")]
    MetresPerSecond,
    #[serde(rename = "mm/s")]
    MillimetresPerSecond,
    #[serde(rename = "um/s")]
    MicrometresPerSecond,
    #[serde(rename = "in/s")]
    InchesPerSecond,
    #[serde(rename = "m/s^2")]
    MetresPerSecondSquared,
    #[serde(rename = "mm/s^2")]
    MillimetresPerSecondSquared,
    /// Standard gravity, 9.80665 m/s² (ISO 80000-3).
    #[serde(rename = "g")]
    StandardGravity,
}

/// `whole`, `passage`, or an interval in seconds from the first sample.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(untagged)]
pub enum WindowInput {
    Named(WindowName),
    Interval(IntervalInput),
}

impl Default for WindowInput {
    fn default() -> Self {
        WindowInput::Named(WindowName::Whole)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum WindowName {
    Whole,
    /// From the first to the last moment the Fast-weighted velocity level summed over the bands
    /// is within `passage_threshold_db` of its maximum.
    Passage,
}

#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct IntervalInput {
    #[schema(example = 2.0)]
    pub start_s: f64,
    #[schema(example = 12.0)]
    pub end_s: f64,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
pub enum TimeWeightingInput {
    #[default]
    #[serde(rename = "leq")]
    Leq,
    /// Exponential, τ = 0.125 s (IEC 61672-1).
    #[serde(rename = "fast")]
    Fast,
    /// Exponential, τ = 1 s (IEC 61672-1).
    #[serde(rename = "slow")]
    Slow,
    /// Linear over the last second (ISO 2631-1 running r.m.s.).
    #[serde(rename = "1s")]
    OneSecond,
}
