//! `POST /spectra/time-history`, and a measurement's `velocity_time_history` in `POST /tvi`.

use serde::{Deserialize, Serialize};
use utoipa::{IntoParams, ToSchema};

use crate::api::input::spectrum::Spectrum;
use crate::api::transfer_mobility::dto::DroppedBand;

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

/// The query of `POST /spectra/time-history`: the options of a `text/csv` or `audio/wav` body
/// (a JSON body gives them in itself and takes none).
#[derive(Clone, Debug, Default, Deserialize, IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct TimeHistoryQuery {
    /// CSV of one column: samples per second (a `time_s,value` table and WAV carry their own).
    pub sampling_rate_hz: Option<f64>,
    /// `velocity` (default) or `acceleration`.
    #[param(inline)]
    pub quantity: Option<SignalQuantity>,
    /// Unit of the values (CSV) or of `calibration` (WAV): `m/s`, `mm/s`, `um/s`, `in/s`,
    /// `m/s^2`, `mm/s^2`, `g`; default the SI unit of the quantity.
    #[param(inline)]
    pub unit: Option<SignalUnit>,
    /// WAV: the value in `unit` of a full-scale sample (±1 after scaling integers by their
    /// range); default 1.
    pub calibration: Option<f64>,
    /// WAV: the channel to analyse, from 0 (default 0).
    pub channel: Option<u16>,
    /// `whole` (default) or `passage`; or give `window_start_s` and `window_end_s`.
    #[param(inline)]
    pub window: Option<WindowName>,
    pub window_start_s: Option<f64>,
    pub window_end_s: Option<f64>,
    /// `leq` (default), `fast`, `slow` or `1s`.
    #[param(inline)]
    pub time_weighting: Option<TimeWeightingInput>,
    pub passage_threshold_db: Option<f64>,
}

impl TimeHistoryQuery {
    /// The first parameter given, all of which only a CSV or WAV body may take.
    pub fn body_option(&self) -> Option<&'static str> {
        [
            ("sampling_rate_hz", self.sampling_rate_hz.is_some()),
            ("quantity", self.quantity.is_some()),
            ("unit", self.unit.is_some()),
            ("calibration", self.calibration.is_some()),
            ("channel", self.channel.is_some()),
            ("window", self.window.is_some()),
            ("window_start_s", self.window_start_s.is_some()),
            ("window_end_s", self.window_end_s.is_some()),
            ("time_weighting", self.time_weighting.is_some()),
            ("passage_threshold_db", self.passage_threshold_db.is_some()),
        ]
        .into_iter()
        .find_map(|(name, given)| given.then_some(name))
    }
}

/// One-third-octave velocity levels of a record.
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct TimeHistoryResponse {
    /// `velocity level`.
    pub quantity: String,
    /// L_eq over the window per band, dB re 5e-8 m/s: a `velocity_level` that `POST /tvi`
    /// accepts as it is.
    pub spectrum: Spectrum,
    /// With a time weighting: the maximum running r.m.s. level per band.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_spectrum: Option<MaxSpectrum>,
    pub window: WindowUsed,
    pub record: RecordUsed,
    /// Per band: the rate it was filtered at, its settling time and its bandwidth-time product.
    pub bands: Vec<BandAnalysis>,
    /// Bands of 1–315 Hz without a level, and why (`beyond_sampling_rate`, `not_settled`,
    /// `window_too_short`, `no_signal`).
    pub dropped: Vec<DroppedBand>,
    /// Bands whose level is uncertain, and why (`start_transient`, `short_window`).
    pub warnings: Vec<BandNote>,
    /// The filter bank.
    pub filter: String,
    /// For an acceleration record: how it was integrated to velocity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub integration: Option<String>,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct MaxSpectrum {
    /// `fast`, `slow` or `1s`.
    pub time_weighting: TimeWeightingInput,
    /// Per band, dB re 5e-8 m/s.
    pub spectrum: Spectrum,
    /// When each band's maximum occurred, s from the first sample (same order as the spectrum).
    pub times_s: Vec<f64>,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct WindowUsed {
    /// `whole`, `interval` or `passage`.
    pub kind: String,
    pub start_s: f64,
    pub end_s: f64,
    pub duration_s: f64,
    /// How a passage window was found.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rule: Option<String>,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct RecordUsed {
    pub sampling_rate_hz: f64,
    pub samples: usize,
    pub duration_s: f64,
    pub quantity: SignalQuantity,
    /// The unit the samples were read in.
    pub unit: SignalUnit,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct BandAnalysis {
    pub frequency_hz: f64,
    /// The rate of the decimation level the band was filtered at.
    pub sample_rate_hz: f64,
    /// 99 % of the band filter's impulse-response energy has arrived after this time.
    pub settling_time_s: f64,
    /// B·T: a noise-like signal's level scatters by about 4.34/√(B·T) dB.
    pub bandwidth_time_product: f64,
}

/// A note on one band.
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct BandNote {
    pub frequency_hz: f64,
    pub kind: String,
    pub detail: String,
}
