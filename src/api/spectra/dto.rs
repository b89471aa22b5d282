//! `POST /spectra/third-octave`.

use serde::{Deserialize, Serialize};
use utoipa::{IntoParams, ToSchema};

use crate::api::input::csv_text::{Decimal, Delimiter};
use crate::api::input::spectrum::DroppedBand;
use crate::api::input::spectrum::Spectrum;
use crate::api::input::time_history::dto::SignalQuantity;
use crate::api::input::time_history::dto::SignalUnit;
use crate::api::input::time_history::dto::TimeWeightingInput;
use crate::api::input::time_history::dto::WindowName;

/// What the narrowband values are, in SI units.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum NarrowbandKind {
    /// Velocity power spectral density in (m/s)²/Hz: band power is its integral over the band.
    VelocityPsd,
    /// RMS velocity per line in m/s: band power is the sum of line powers in the band.
    VelocityRms,
    /// Transfer-function magnitude |H| in `unit`: band value is the band mean of |H|².
    TransferFunction,
}

/// Unit of a transfer-function magnitude.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
pub enum TransferFunctionUnit {
    /// Point transfer mobility.
    #[serde(rename = "(m/s)/N")]
    PointMobility,
    /// Line transfer mobility.
    #[serde(rename = "(m/s)/(N/m^0.5)")]
    LineMobility,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ThirdOctaveRequest {
    pub kind: NarrowbandKind,
    /// Line frequencies in Hz, strictly increasing, any spacing.
    pub frequencies_hz: Vec<f64>,
    /// One non-negative value per line, in the SI unit of `kind`.
    pub values: Vec<f64>,
    /// For `transfer_function`: the unit of |H| (required there, not allowed otherwise).
    #[serde(default)]
    pub unit: Option<TransferFunctionUnit>,
    /// Reference of the returned levels (any accepted for the quantity; default the paper's).
    #[serde(default)]
    pub reference: Option<String>,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct ThirdOctaveResponse {
    /// `velocity level`, `point transfer mobility` or `line transfer mobility`.
    pub quantity: String,
    pub spectrum: Spectrum,
    /// Bands of 1–315 Hz not returned, with why.
    pub dropped: Vec<DroppedBand>,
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
    /// CSV: `comma`, `semicolon` or `tab` between cells (default: the one the first line uses
    /// most of).
    #[param(inline)]
    pub delimiter: Option<Delimiter>,
    /// CSV: `point` or `comma` (default: a point, and also a comma when cells are not
    /// separated by commas).
    #[param(inline)]
    pub decimal: Option<Decimal>,
}

impl TimeHistoryQuery {
    /// The first parameter given, all of which only a CSV or WAV body may take.
    pub(crate) fn body_option(&self) -> Option<&'static str> {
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
            ("delimiter", self.delimiter.is_some()),
            ("decimal", self.decimal.is_some()),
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
    /// Bands whose level is uncertain, and why (`start_transient`, `short_window`); and levels
    /// of the whole record that rest on an assumption (`uncalibrated`: a WAV body without
    /// `?calibration=`, read as if full scale were 1 in `unit`).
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

/// A note on one band, or on every band (no `frequency_hz`).
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct BandNote {
    /// The band's nominal centre; absent for a note on the whole record.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frequency_hz: Option<f64>,
    pub kind: String,
    pub detail: String,
}
