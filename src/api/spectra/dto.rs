//! `POST /spectra/third-octave`.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::api::input::spectrum::Spectrum;
use crate::api::transfer_mobility::dto::DroppedBand;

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
