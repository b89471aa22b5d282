//! Weighting profiles: the nominal track, soil, distance and building that turn a force density
//! into the two indicators (method §6).

mod builder;
mod catalogue;
pub mod levels;
mod nominal;
mod nominal_tables;
mod site;
mod site_model;

pub use builder::{
    DEFAULT_WM_CONVENTION, MissingBuildingBand, ProfileIdentity, SITE_MODEL_VERSION, assemble,
};
pub use catalogue::ProfileCatalogue;
pub use levels::{BuildingLevels, building_levels};
pub use nominal::{
    NOMINAL_DISTANCE_M, nominal_site, nominal_v1, nominal_v2, nominal_v2_site, nominal_v3,
    nominal_v3_site, nominal_v4,
};
pub use nominal_tables::tabulated_nominal_profiles;
pub use site::{SiteProfileError, site_profile};
pub use site_model::{SiteModel, profile_bands};

use std::time::Duration;

use super::bands::Band;
use super::building::CouplingSource;
use super::ground::LineLength;
use super::reference::{NoiseWeighting, VibrationWeighting};
use super::spectrum::BandSpectrum;
use super::weighting::WmConvention;

/// The two weighting functions an assessment sums with (paper Eqs. 3 and 4). Each spectrum's
/// bands are that indicator's range.
#[derive(Clone, Debug, PartialEq)]
pub struct WeightingSet {
    /// W_F,1 in dB re 5e-8 (m/s)/(N/√m).
    pub vibration: BandSpectrum<VibrationWeighting>,
    /// W_F,2 in dB re 2e-5 Pa/(N/√m).
    pub noise: BandSpectrum<NoiseWeighting>,
}

/// The components of a profile for one band, in dB.
#[derive(Clone, Debug, PartialEq)]
pub struct ProfileBand {
    pub band: Band,
    /// TM_L,nominal re 1 (m/s)/(N/√m).
    pub line_transfer_mobility_db: f64,
    /// C_b^vib: ground to floor vibration.
    pub floor_coupling_db: f64,
    /// Whether C_b^vib is tabulated for this band or held from a neighbour.
    pub floor_coupling_source: CouplingSource,
    /// C_b4: floor velocity re 5e-8 m/s to room sound pressure re 2e-5 Pa.
    pub room_radiation_db: f64,
    /// W_m as the profile's `wm_convention` adds it to velocity levels.
    pub wm_db: f64,
    /// A-weighting.
    pub a_weighting_db: f64,
    /// W_F,1, where the band is in the vibration range.
    pub vibration_weighting_db: Option<f64>,
    /// W_F,2, where the band is in the noise range.
    pub noise_weighting_db: Option<f64>,
}

/// Where a component of a profile comes from.
#[derive(Clone, Debug, PartialEq)]
pub struct Provenance {
    /// Which component: "TM_L", "C_b^vib", …
    pub component: &'static str,
    pub unit: &'static str,
    pub source: String,
}

/// A named, versioned set of weighting functions with its components and their provenance.
#[derive(Clone, Debug)]
pub struct WeightingProfile {
    pub id: &'static str,
    pub version: u32,
    pub description: &'static str,
    /// What the profile approximates and leaves out.
    pub limitations: &'static str,
    /// Receiver distance of the nominal situation in metres.
    pub distance_m: f64,
    /// Length of the line of sources TM_L represents.
    pub line_length: LineLength,
    pub bands: Vec<ProfileBand>,
    pub provenance: Vec<Provenance>,
    pub weighting: WeightingSet,
    /// The track–ground site TM_L was computed for; none for the soil-only version 1.
    pub site: Option<SiteModel>,
    /// How W_m enters W_F,1 (paper Eq. 3).
    pub wm_convention: WmConvention,
    /// How TM_L differs from the previous version of the same name, per band.
    pub change_from_previous: Option<ProfileChange>,
    /// Wall-clock time this process took to compute (or, when tabulated, to assemble) the
    /// profile.
    pub computation_time: Duration,
    /// Where TM_L was read from when this build carries it as a table instead of computing it.
    pub tabulated: Option<Tabulation>,
}

/// A built-in profile's TM_L read from a table this build carries (a start in milliseconds), with
/// what keeps the table honest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tabulation {
    /// The source file holding the table.
    pub file: &'static str,
    /// The test that recomputes it from first principles and requires every band to match.
    pub verified_by: &'static str,
    /// The largest difference that test allows, in dB.
    pub tolerance_db: f64,
}

/// TM_L and W_m of a profile version minus those of the previous version, per band, in dB.
#[derive(Clone, Debug, PartialEq)]
pub struct ProfileChange {
    pub from_version: u32,
    pub line_transfer_mobility_db: Vec<(Band, f64)>,
    pub wm_db: Vec<(Band, f64)>,
}
