//! `POST /transfer-mobility/line`.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::api::input::measurements::Impact;
use crate::api::input::spectrum::DroppedBand;
use crate::api::input::spectrum::Spectrum;
use crate::api::input::warning::Warning;

/// `impacts` (default): impacts along the line, summed with trapezoidal weights.
/// `regression`: impacts at several distances, TM_P fitted against lg(distance) and integrated
/// over a line of `line_length_m`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum LineMethod {
    #[default]
    Impacts,
    Regression,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct LineMobilityRequest {
    #[serde(default)]
    pub method: LineMethod,
    /// Perpendicular distance of the receiver to the track in metres.
    #[schema(example = 16)]
    pub receiver_distance_m: f64,
    /// `impacts` method: two or more impacts along the track (any spacing and order).
    #[serde(default)]
    pub impacts: Option<Vec<Impact>>,
    /// `regression` method: polynomial degree in lg(distance), 1 or 2.
    #[serde(default)]
    #[schema(example = 2)]
    pub degree: Option<usize>,
    /// `regression` method: length of the line integrated over, centred on the receiver.
    #[serde(default)]
    #[schema(example = 100)]
    pub line_length_m: Option<f64>,
    /// `regression` method: TM_P measured at several distances from the impact point.
    #[serde(default)]
    pub points: Option<Vec<RegressionPoint>>,
    /// Reference of the returned TM_L: `1 (m/s)/(N/m^0.5)` (default) or `1 (uin/s)/(lbf/in^0.5)`.
    #[serde(default)]
    pub reference: Option<String>,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct RegressionPoint {
    /// Distance from the impact to the receiver in metres.
    #[schema(example = 8)]
    pub distance_m: f64,
    /// TM_P at that distance (default re 1 (m/s)/N).
    pub point_transfer_mobility: Spectrum,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct LineMobilityResponse {
    pub method: LineMethod,
    pub receiver_distance_m: f64,
    pub line_transfer_mobility: Spectrum,
    /// Length of line TM_L represents: first to last impact, or the regression's `line_length_m`.
    pub line_length_m: f64,
    /// `impacts`: the trapezoidal weight of each impact in metres, in request order.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub impact_weights_m: Option<Vec<f64>>,
    /// `regression`: the fit of each band.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fit: Option<Vec<BandFit>>,
    /// `regression`: distances the fit was made on, and distances the line integral reaches.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measured_distance_range_m: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub integrated_distance_range_m: Option<[f64; 2]>,
    /// Bands that could not be computed, with why.
    pub dropped: Vec<DroppedBand>,
    pub warnings: Vec<Warning>,
}

/// TM_P(r) = Σ_j c_j (lg r)^j in dB re 1 (m/s)/N.
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct BandFit {
    pub frequency_hz: f64,
    /// c_0, c_1 (and c_2 for degree 2).
    pub coefficients_db: Vec<f64>,
    /// √(Σ residual² / (n − p)).
    pub residual_std_db: f64,
    pub points: usize,
}
