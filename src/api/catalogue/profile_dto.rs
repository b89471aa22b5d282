//! Weighting profiles as `GET /profiles` shows them.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::api::input::building::FloorCouplingSource;
use crate::api::input::site::dto::SiteInput;
use crate::api::input::site::dto::WmConventionUsed;

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub(crate) struct ProfileList {
    pub profiles: Vec<ProfileSummary>,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub(crate) struct ProfileSummary {
    /// Name to use in `POST /tvi` (`profile`), with its version: e.g. `nominal@1`.
    #[schema(example = "nominal@1")]
    pub id: String,
    #[schema(example = "nominal")]
    pub name: String,
    pub version: u32,
    /// Whether `name` alone selects this version.
    pub latest: bool,
    pub description: String,
}

/// A profile with its per-band components, units, references and provenance.
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub(crate) struct ProfileDetail {
    #[schema(example = "nominal@1")]
    pub id: String,
    pub name: String,
    pub version: u32,
    pub latest: bool,
    pub description: String,
    /// What the profile approximates and leaves out.
    pub limitations: String,
    /// Receiver distance of the nominal situation in metres.
    pub distance_m: f64,
    /// Whether TM_L is that of an infinite line of sources (else `line_length_m` gives its length).
    pub infinite_line: bool,
    /// Length of the line of sources TM_L represents, in metres; absent for an infinite line.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub line_length_m: Option<f64>,
    /// Wall-clock time this service took at start-up to compute the profile, or to assemble it
    /// around a tabulated TM_L (`tabulated`), in milliseconds.
    pub computation_time_ms: f64,
    /// Where TM_L was read from when the service carries it as a table instead of computing it
    /// at every start; absent when it was computed by this process.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tabulated: Option<TabulatedComponent>,
    /// How W_m enters W_F,1: its values per band are `bands[].wm_db`.
    pub vibration_weighting: WmConventionUsed,
    /// The components, their units and references, and where each comes from.
    pub components: Vec<Component>,
    /// Band range of each indicator, nominal centres in Hz.
    pub vibration_range_hz: [f64; 2],
    pub noise_range_hz: [f64; 2],
    /// The track–ground site TM_L was computed for (version 2 on); absent for the soil-only
    /// version 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub site: Option<SiteInput>,
    /// How TM_L and W_m changed from the previous version, per band.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub change_from_previous: Option<ProfileChange>,
    pub bands: Vec<ProfileBand>,
}

/// A component this build carries as a table, and what keeps the table honest.
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub(crate) struct TabulatedComponent {
    /// The symbol of the tabulated component.
    #[schema(example = "TM_L")]
    pub component: String,
    /// The source file of the service that holds the table.
    #[schema(example = "src/domain/profile/nominal_tables/tm_l.rs")]
    pub file: String,
    /// The test that recomputes the table from first principles (as the provenance of the
    /// component describes the computation) and requires every band to match.
    pub verified_by: String,
    /// The largest difference that test allows, in dB.
    #[schema(example = 1e-6)]
    pub tolerance_db: f64,
}

/// TM_L and W_m of this version minus those of `from_version`, per band.
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub(crate) struct ProfileChange {
    #[schema(example = 1)]
    pub from_version: u32,
    /// Level differences in dB (no reference).
    pub line_transfer_mobility_db: BandValues,
    /// W_m of this version minus that of `from_version` (a change of convention), dB.
    pub wm_db: BandValues,
}

/// Values in dB per band.
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub(crate) struct BandValues {
    pub frequencies_hz: Vec<f64>,
    pub values_db: Vec<f64>,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub(crate) struct Component {
    /// Field name in `bands`.
    #[schema(example = "line_transfer_mobility_db")]
    pub field: String,
    /// Symbol of the method.
    #[schema(example = "TM_L")]
    pub symbol: String,
    #[schema(example = "dB re 1 (m/s)/(N/m^0.5)")]
    pub unit: String,
    pub provenance: String,
}

/// The components for one band, in dB (units in `components`).
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub(crate) struct ProfileBand {
    /// Nominal centre.
    pub frequency_hz: f64,
    /// Exact centre 10^(n/10) Hz at which every component is evaluated.
    pub exact_frequency_hz: f64,
    pub line_transfer_mobility_db: f64,
    pub floor_coupling_db: f64,
    /// `tabulated`, `held_from_lowest_band` (below 4 Hz) or `held_from_highest_band` (above 80 Hz).
    pub floor_coupling_source: FloorCouplingSource,
    pub room_radiation_db: f64,
    /// W_m as the profile's `vibration_weighting` convention adds it to velocity levels.
    pub wm_db: f64,
    pub a_weighting_db: f64,
    /// W_F,1; absent outside the vibration range.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vibration_weighting_db: Option<f64>,
    /// W_F,2; absent outside the noise range.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_weighting_db: Option<f64>,
}
