//! The body and answer of `POST /levels` (paper §7, Table 6): vibration and ground-borne noise in
//! buildings at sites of the caller's, and the differences between vehicles there.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::api::input::assessment::BandPolicy;
use crate::api::input::assessment::Mean;
use crate::api::input::building::BuildingChoice;
use crate::api::input::site::dto::{
    BandAveragingInput, CouplingInput, GroundInput, SiteInput, TrackInput,
};
use crate::api::input::spectrum::Spectrum;
use crate::api::input::vehicle_model::dto::VehicleModelUsed;
use crate::api::input::vehicles::Vehicle;
use crate::api::input::warning::Warning;

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct LevelsRequest {
    /// One to fifty vehicles, as in `POST /tvi` (`measurements`, `force_density` or `model`).
    pub vehicles: Vec<Vehicle>,
    /// Id of the vehicle the others are compared with; default the first.
    #[serde(default)]
    pub reference_vehicle: Option<String>,
    /// One or more situations (at most 10 by default, `--max-level-situations`).
    pub situations: Vec<Situation>,
    /// Where a `model` vehicle's force density is predicted. `nominal_site` (default): once, on
    /// the nominal track and soil, and combined with every situation's TM_L (paper §7: "the same
    /// force densities" everywhere). `situation`: on each situation's own track and ground.
    #[serde(default)]
    pub model_force_density: ModelForceDensitySite,
    #[serde(default)]
    pub band_policy: BandPolicy,
    #[serde(default)]
    pub mean: Mean,
    /// Criteria to assess every level against.
    #[serde(default)]
    pub criteria: Option<CriteriaInput>,
    /// How W_m enters `vibration_db` and `weighted_floor_velocity`: `wm_curve` (default, as paper
    /// Eq. 3 and profile `nominal` v4) or `wm_velocity` (as `nominal` v1–v3; the W_m-weighted
    /// acceleration level of ISO 2631-2 re-expressed for velocity). The FTA and DIN 4150-2
    /// criteria keep their own weightings.
    #[serde(default)]
    pub vibration_weighting: Option<crate::api::input::site::dto::WmConventionInput>,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum ModelForceDensitySite {
    #[default]
    NominalSite,
    Situation,
}

/// A site, receiver distances from the track centre line, and a building.
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"id": "W4", "site": {"ground": {"s_wave_m_s": 100, "p_wave_m_s": 200}}, "distances_m": [8, 16, 32], "building": "nominal"}))]
pub struct Situation {
    #[schema(example = "W1")]
    pub id: String,
    /// Track and ground as in `POST /transfer-mobility/predict`; fields left out are the nominal
    /// site's (ballasted track of paper Table 2 on the medium soil).
    #[serde(default)]
    pub site: Option<SituationSite>,
    /// One to ten distinct distances, 1–100 m (`--max-level-distances`).
    pub distances_m: Vec<f64>,
    /// A catalogue id (`GET /buildings`, default `nominal`) or the terms given.
    #[serde(default)]
    pub building: Option<BuildingChoice>,
}

#[derive(Clone, Debug, Default, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SituationSite {
    #[serde(default)]
    pub track: Option<TrackInput>,
    #[serde(default)]
    pub ground: Option<GroundInput>,
    #[serde(default)]
    pub coupling: Option<CouplingInput>,
    #[serde(default)]
    pub band_averaging: Option<BandAveragingInput>,
    #[serde(default)]
    #[schema(minimum = 1, maximum = 16)]
    pub frequencies_per_band: Option<usize>,
}

impl SituationSite {
    pub(crate) fn site_input(&self) -> SiteInput {
        SiteInput {
            track: self.track.clone(),
            ground: self.ground.clone(),
            distance_m: None,
            coupling: self.coupling,
            band_averaging: self.band_averaging,
            frequencies_per_band: self.frequencies_per_band,
            building: None,
            vibration_weighting: None,
        }
    }
}

/// Criteria to assess the levels against; each optional.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct CriteriaInput {
    #[serde(default)]
    pub fta: Option<FtaInput>,
    #[serde(default)]
    pub din_4150_2: Option<DinInput>,
}

/// FTA ground-borne vibration (VdB) and noise (dB(A)) impact criteria.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct FtaInput {
    pub land_use: FtaLandUse,
    pub events: FtaEvents,
}

/// Category 1 (vibration-sensitive), 2 (residential, where people sleep), 3 (institutional).
#[derive(Clone, Copy, Debug, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum FtaLandUse {
    VibrationSensitive,
    Residential,
    Institutional,
}

/// `frequent` more than 70 events a day, `occasional` 30–70 (values unverified), `infrequent`
/// fewer.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum FtaEvents {
    Frequent,
    Occasional,
    Infrequent,
}

/// DIN 4150-2 Table 1: KB_Fmax against A_u and A_o, and with `passages` KB_FTr against A_r.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct DinInput {
    pub area: DinArea,
    pub period: DinPeriod,
    /// Passages in the period (day 6–22 h, night 22–6 h), for KB_FTr: at most one per 30 s
    /// clock interval, 1920 by day, 960 at night.
    #[serde(default)]
    #[schema(maximum = 1920)]
    pub passages: Option<u32>,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum DinArea {
    Industrial,
    Commercial,
    Mixed,
    Residential,
    Sensitive,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum DinPeriod {
    Day,
    Night,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct LevelsResponse {
    pub reference_vehicle: String,
    pub situations: Vec<SituationLevels>,
    /// By vehicle id: every parameter a `model` vehicle's force density was predicted with.
    pub model_parameters: BTreeMap<String, VehicleModelUsed>,
    /// Where the `model` vehicles' force densities were predicted.
    pub model_force_density: ModelForceDensitySite,
    /// How W_m entered the vibration levels.
    pub vibration_weighting: crate::api::input::site::dto::WmConventionInput,
    /// Warnings found in the vehicles' measurements.
    pub warnings: Vec<Warning>,
    /// The source of every criterion assessed.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub criteria_sources: Vec<CriterionSource>,
    pub computation_time_ms: f64,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct CriterionSource {
    pub criterion: String,
    pub source: String,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct SituationLevels {
    pub id: String,
    /// The site with every default filled in (no distance: see `distances`).
    pub site: SiteInput,
    pub building: BuildingUsed,
    /// Whether the site's TM_L came from the cache.
    pub line_transfer_mobility_cached: bool,
    pub distances: Vec<DistanceLevels>,
}

/// The building terms used.
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct BuildingUsed {
    /// The catalogue id, or `given`.
    pub id: String,
    /// C_b^vib per band, dB (no reference).
    pub floor_coupling_db: Spectrum,
    /// C_b4, dB.
    pub room_radiation_db: f64,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct DistanceLevels {
    pub distance_m: f64,
    /// The site's TM_L at this distance.
    pub line_transfer_mobility: Spectrum,
    /// In the request's order.
    pub vehicles: Vec<VehicleLevels>,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct VehicleLevels {
    pub id: String,
    /// Overall floor vibration, dB(W_m) re 5e-8 m/s, 1–80 Hz.
    pub vibration_db: f64,
    /// Overall ground-borne noise in the room, dB(A) re 2e-5 Pa, 1–250 Hz.
    pub noise_dba: f64,
    /// `vibration_db` minus the reference vehicle's here.
    pub delta_vibration_db: f64,
    pub delta_noise_db: f64,
    /// Floor velocity per band, unweighted, dB re 5e-8 m/s.
    pub floor_velocity: Spectrum,
    /// Room sound pressure per band, unweighted, dB re 2e-5 Pa.
    pub room_noise: Spectrum,
    /// Floor velocity plus W_m (in `vibration_weighting`'s convention) per band, 1–80 Hz,
    /// dB(W_m) re 5e-8 m/s: its energetic sum is `vibration_db`.
    pub weighted_floor_velocity: Spectrum,
    /// Room sound pressure plus A per band, 1–250 Hz, dB(A) re 2e-5 Pa: its energetic sum is
    /// `noise_dba`.
    pub weighted_room_noise: Spectrum,
    /// Every check against the request's criteria.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub criteria: Vec<CriterionResult>,
    /// DIN 4150-2's conclusion, with `criteria.din_4150_2`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub din_4150_2: Option<DinVerdict>,
    /// The criteria exceeded (names as in `criteria`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub exceeds: Vec<String>,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct CriterionResult {
    pub criterion: String,
    /// e.g. `L_v, unweighted, 1–80 Hz`, `L_pA`, `KB_Fmax`, `KB_FTr`.
    pub quantity: String,
    pub unit: String,
    pub level: f64,
    pub limit: f64,
    pub exceeded: bool,
}

/// `met`: KB_Fmax ≤ A_u, or between A_u and A_o with KB_FTr ≤ A_r; `not_met`: KB_Fmax > A_o
/// or KB_FTr > A_r; `needs_passages`: between A_u and A_o and no `passages` given.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum DinVerdict {
    Met,
    NotMet,
    NeedsPassages,
}
