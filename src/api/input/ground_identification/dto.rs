//! The body and answer of `POST /ground/identify`.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::api::input::site::dto::{CouplingInput, GroundInput, TrackInput};
use crate::api::input::spectrum::Spectrum;
use crate::api::input::warning::Warning;

/// A site's track and its measured line transfer mobilities, and the ground model to fit.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct IdentifyRequest {
    /// The site's track, as `POST /transfer-mobility/predict` takes it (default the ballasted
    /// track of paper Table 2): the measured TM_L is that of track and ground together.
    #[serde(default)]
    pub track: Option<TrackInput>,
    #[serde(default)]
    pub coupling: Option<CouplingInput>,
    /// TM_L measured at 1 to 10 distances (the hammer tests of method Eq. 1), each on any bands
    /// within 1–250 Hz.
    #[schema(min_items = 1, max_items = 10)]
    pub measurements: Vec<MeasuredMobility>,
    /// The site's Rayleigh-wave dispersion curve, fitted with the TM_L: it pins the layers that
    /// TM_L at few distances leave free (a layered ground may then be fitted from one distance).
    #[serde(default)]
    pub rayleigh_dispersion: Option<DispersionCurve>,
    /// Default `{"kind": "homogeneous"}`.
    #[serde(default)]
    pub model: Option<GroundModelInput>,
    #[serde(default)]
    pub fixed: Option<FixedInput>,
    #[serde(default)]
    pub bounds: Option<BoundsInput>,
    /// Distances where TM_L of the fitted ground is wanted, m (0 to 10, each 1–100).
    #[serde(default)]
    #[schema(max_items = 10, example = json!([24]))]
    pub predict_distances_m: Option<Vec<f64>>,
}

/// TM_L measured at one distance.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct MeasuredMobility {
    /// From the track centre line, m (1–100).
    #[schema(example = 16)]
    pub distance_m: f64,
    /// Default reference 1 (m/s)/(N/m^0.5).
    pub line_transfer_mobility: Spectrum,
    /// Standard deviation of each band's level, dB (one per band, each 0.05–20); default 1 dB.
    #[serde(default)]
    pub std_db: Option<Vec<f64>>,
}

/// The phase velocity of the fundamental Rayleigh mode per frequency, as a SASW or MASW survey
/// gives it (ISO/TS 14837-32:2015 §6.3).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"frequencies_hz": [5, 10, 20, 40], "phase_velocity_m_s": [259.3, 234.5, 133.7, 112.1]}))]
pub struct DispersionCurve {
    /// Ascending, each 1–250 Hz; 1 to 60 values.
    #[schema(min_items = 1, max_items = 60)]
    pub frequencies_hz: Vec<f64>,
    /// One per frequency, m/s (20–3000).
    pub phase_velocity_m_s: Vec<f64>,
    /// Standard deviation of each phase velocity, m/s (one per frequency, each above 0 and
    /// below the velocity); default 5 % of each velocity.
    #[serde(default)]
    pub std_m_s: Option<Vec<f64>>,
}

/// The fitted ground's phase velocity beside a measured one.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
pub struct PhaseVelocityFitted {
    pub frequency_hz: f64,
    pub measured_m_s: f64,
    /// Absent where the fitted ground traps no fundamental mode (the fit then counts the
    /// half-space's S-wave speed, the speed at which the mode leaks).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fitted_m_s: Option<f64>,
}

/// `homogeneous`: S-wave speed, Poisson's ratio, damping ratio. `layered`: `layers` (1–3) over a
/// half-space, a thickness and S-wave speed per layer and the half-space's S-wave speed, with
/// Poisson's ratio and damping shared by all materials (or fitted per material with
/// `per_layer`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum GroundModelInput {
    #[schema(title = "HomogeneousGroundModel")]
    Homogeneous,
    #[schema(title = "LayeredGroundModel")]
    Layered {
        #[schema(minimum = 1, maximum = 3)]
        layers: usize,
        #[serde(default)]
        per_layer: bool,
    },
}

/// Values held fixed instead of fitted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct FixedInput {
    /// Density of every material, kg/m³ (1000–3000; default 1800): TM_L cannot tell it from
    /// the S-wave speed, so it is never fitted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density_kg_m3: Option<f64>,
    /// Poisson's ratio of every material (0.05–0.49).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub poisson_ratio: Option<f64>,
    /// Damping ratio of every material (0.01–0.3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_ratio: Option<f64>,
}

/// `[low, high]` of each fitted quantity; defaults: S waves 60–800 m/s (of the surface
/// material), Poisson's ratio 0.2–0.48, damping 0.01–0.1, layers 0.5–30 m, and each deeper
/// material's S-wave speed 1–6 times that of the one above it (give a lower bound below 1 for a
/// site whose ground softens with depth).
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct BoundsInput {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub s_wave_m_s: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub poisson_ratio: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_ratio: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thickness_m: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub s_wave_ratio: Option<[f64; 2]>,
}

/// The identified ground and how well the data pin it.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
pub struct IdentifyResponse {
    /// The fitted ground in the shape `POST /transfer-mobility/predict` takes: paste it back.
    pub ground: GroundInput,
    /// Every fitted parameter with its 95 % interval.
    pub parameters: Vec<FittedParameter>,
    /// √(mean squared residual) over every measured band and distance, dB.
    pub rms_misfit_db: f64,
    /// At each measured distance (the request's order): the fitted TM_L and the residual
    /// (fitted − measured) per band.
    pub fit: Vec<DistanceFit>,
    /// The dispersion curve's fit, at each of its frequencies (present when one was given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dispersion_fit: Option<Vec<PhaseVelocityFitted>>,
    /// TM_L of the fitted ground at `predict_distances_m`, on every measured band.
    pub predicted: Vec<DistanceLevels>,
    /// Forward model evaluations of the search (each a TM_L spectrum at every distance).
    pub evaluations: usize,
    /// s of the intervals, in units of the bands' standard deviations (at least 1).
    pub residual_scale: f64,
    /// A parameter the data do not identify, a fit ending at a bound, bands the model cannot
    /// reach.
    pub warnings: Vec<Warning>,
    /// Every input with its defaults filled in.
    pub parameters_used: IdentifyParametersUsed,
    /// Wall-clock time of the identification (also for a cached answer: when it was computed), ms.
    pub computation_time_ms: f64,
    pub cached: bool,
}

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
pub struct FittedParameter {
    /// `s_wave_m_s`, `poisson_ratio`, `damping_ratio`, `thickness_m` or `s_wave_ratio` (a
    /// material's S-wave speed over that of the one above it).
    #[schema(example = "s_wave_m_s")]
    pub name: String,
    /// `layer 0` (from the surface), `halfspace`, or `all` (shared by every material).
    #[schema(example = "halfspace")]
    pub of: String,
    pub value: f64,
    /// The linearised 95 % interval of the least-squares fit, within the bounds.
    pub interval: [f64; 2],
    pub bounds: [f64; 2],
    /// Whether the interval is narrower than half the searched range (on a logarithmic scale
    /// for speeds, damping and thicknesses).
    pub identified: bool,
}

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
pub struct DistanceFit {
    pub distance_m: f64,
    /// dB re 1 (m/s)/(N/m^0.5).
    pub line_transfer_mobility: Spectrum,
    /// Fitted − measured per band, dB.
    pub residual_db: Spectrum,
    /// √(mean squared residual) at this distance, dB.
    pub rms_misfit_db: f64,
}

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
pub struct DistanceLevels {
    pub distance_m: f64,
    pub line_transfer_mobility: Spectrum,
}

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
pub struct IdentifyParametersUsed {
    pub track: TrackInput,
    pub coupling: CouplingInput,
    pub model: GroundModelInput,
    pub fixed: FixedInput,
    pub bounds: BoundsInput,
    pub predict_distances_m: Vec<f64>,
    /// Frequencies per band of the reported fit (band averages; the search uses the centre).
    pub frequencies_per_band: usize,
}

/// A site's ground identified from its TM_L, as a request with sites reports it.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
pub struct SiteIdentification {
    pub parameters: Vec<FittedParameter>,
    /// √(mean squared residual) of the fit to the site's TM_L, dB.
    pub rms_misfit_db: f64,
    /// The fit to the site's dispersion curve, when one was given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dispersion_fit: Option<Vec<PhaseVelocityFitted>>,
    pub evaluations: usize,
    pub warnings: Vec<Warning>,
    pub cached: bool,
}
