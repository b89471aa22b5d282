//! The body and answer of `POST /studies/robustness` (paper §6, Table 5): how much the ΔTVI of
//! vehicles depend on the site where their force densities were obtained.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::api::input::assessment::Classes;
use crate::api::input::assessment::Thresholds;
use crate::api::input::ground_identification::dto::{
    DispersionCurve, MeasuredMobility, SiteIdentification,
};
use crate::api::input::site::dto::{BandAveragingInput, CouplingInput, SiteInput, TrackInput};
use crate::api::input::spectrum::Spectrum;
use crate::api::input::transposition::dto::{MeasurementSite, SiteGround};
use crate::api::input::vehicle_model::dto::{VehicleModelInput, VehicleModelUsed};

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct RobustnessRequest {
    /// Two to fifty vehicles, ids unique.
    pub vehicles: Vec<StudyVehicle>,
    /// Default the first vehicle.
    #[serde(default)]
    pub reference_vehicle: Option<String>,
    /// One to ten sites where the force densities are obtained; each field left out is the
    /// nominal site's (ballasted track of paper Table 2 on the medium soil at 16 m).
    pub sites: Vec<StudySite>,
    /// The weighting profile of the TVIs, default `nominal` (its latest version); it must have a
    /// track (`nominal`, `nominal@2`; `nominal@1` is refused).
    #[serde(default)]
    #[schema(example = "nominal")]
    pub profile: Option<String>,
    #[serde(default)]
    pub thresholds_db: Option<Thresholds>,
    /// Transpose every force density to one of the sites (paper §6's closing suggestion): at site
    /// S each band is corrected by L_F,model(reference site) − L_F,model(S) of a model vehicle, and
    /// the study is repeated on the corrected force densities.
    #[serde(default)]
    pub transposition: Option<TranspositionInput>,
}

/// A vehicle: a `model` whose force density is predicted at every site, or the force densities
/// obtained (measured) at every site, by site id.
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct StudyVehicle {
    #[schema(example = "T1")]
    pub id: String,
    #[serde(default)]
    pub label: Option<String>,
    #[serde(default)]
    pub model: Option<VehicleModelInput>,
    /// Site id → force density obtained there (default reference 1 N/m^0.5); every site of the
    /// study, covering every band of the profile.
    #[serde(default)]
    pub force_densities: Option<BTreeMap<String, Spectrum>>,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct TranspositionInput {
    /// The id of the site every force density is corrected to.
    #[schema(example = "S1")]
    pub reference_site: String,
    /// The model vehicle whose predicted force densities make the correction; default the
    /// reference vehicle's `model`, else the `intercity` preset at 100 km/h.
    #[serde(default)]
    pub model: Option<VehicleModelInput>,
}

/// A site where force densities are obtained: as a `site` of `POST /tvi`, without building
/// terms (they do not enter a force density).
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"id": "S2", "track": {"type": "ballasted", "railpad_stiffness_n_m": 40e6}}))]
pub struct StudySite {
    #[schema(example = "S2")]
    pub id: String,
    #[serde(default)]
    pub track: Option<TrackInput>,
    /// A ground as `POST /transfer-mobility/predict` takes it, or `"identify"` (the default when
    /// `line_transfer_mobilities` are given) or `{"identify": {...}}`: identified from the site's
    /// TM_L as `POST /ground/identify` does.
    #[serde(default)]
    pub ground: Option<SiteGround>,
    /// TM_L measured at the site at 1 to 10 distances, for `"identify"`.
    #[serde(default)]
    pub line_transfer_mobilities: Option<Vec<MeasuredMobility>>,
    /// The site's Rayleigh-wave dispersion curve, fitted with its TM_L.
    #[serde(default)]
    pub rayleigh_dispersion: Option<DispersionCurve>,
    /// Receiver distance, m (default 16). The predicted force density of this service does not
    /// depend on it (L_F comes from the axle forces, and L_v = L_F + TM_L at every distance).
    #[serde(default)]
    #[schema(minimum = 1.0, maximum = 100.0)]
    pub distance_m: Option<f64>,
    #[serde(default)]
    pub coupling: Option<CouplingInput>,
    #[serde(default)]
    pub band_averaging: Option<BandAveragingInput>,
    #[serde(default)]
    #[schema(minimum = 1, maximum = 16)]
    pub frequencies_per_band: Option<usize>,
}

impl StudySite {
    /// The site as a `site` of `POST /tvi`: a ground to identify is the medium soil here, and
    /// is replaced by the identified one before any model runs on it.
    /// The site as a measurement site, for the identification of its ground.
    pub(crate) fn measurement_site(&self) -> MeasurementSite {
        MeasurementSite {
            track: self.track.clone(),
            coupling: self.coupling,
            ground: self.ground.clone(),
            line_transfer_mobilities: self.line_transfer_mobilities.clone(),
            rayleigh_dispersion: self.rayleigh_dispersion.clone(),
        }
    }

    pub(crate) fn site_input(&self) -> SiteInput {
        let ground = match &self.ground {
            Some(SiteGround::Given(ground)) => Some(ground.clone()),
            _ => None,
        };
        SiteInput {
            track: self.track.clone(),
            ground,
            distance_m: self.distance_m,
            coupling: self.coupling,
            band_averaging: self.band_averaging,
            frequencies_per_band: self.frequencies_per_band,
            building: None,
            vibration_weighting: None,
        }
    }
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct RobustnessResponse {
    /// The profile the TVIs are weighted with, `id@version`.
    pub profile: String,
    pub reference_vehicle: String,
    pub sites: Vec<SiteResult>,
    /// Per vehicle: the spread of its ΔTVI over the sites and whether its class changes.
    pub vehicles: Vec<VehicleSpread>,
    /// With `transposition`: the same after correcting every force density to the reference site.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transposed: Option<TransposedStudy>,
    /// By vehicle id: every parameter a `model` vehicle's force density was predicted with.
    pub model_parameters: BTreeMap<String, VehicleModelUsed>,
    /// Wall-clock time of the whole study, ms (receptance tables from the cache included at 0).
    pub computation_time_ms: f64,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct TransposedStudy {
    pub reference_site: String,
    /// Every parameter of the model vehicle whose predictions made the correction.
    pub model_parameters: VehicleModelUsed,
    pub sites: Vec<SiteResult>,
    pub vehicles: Vec<VehicleSpread>,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct SiteResult {
    pub id: String,
    /// The site, defaults filled in.
    pub site: SiteInput,
    /// Whether the site's rail receptance came from the cache.
    pub track_receptance_cached: bool,
    /// Present when the site's ground was identified from its TM_L.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub identification: Option<SiteIdentification>,
    /// In the request's order.
    pub vehicles: Vec<SiteVehicle>,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct SiteVehicle {
    pub id: String,
    /// TVI_1 in dB(W_m) re 5e-8 m/s.
    pub vibration_db: f64,
    /// TVI_2 in dB(A) re 2e-5 Pa.
    pub noise_dba: f64,
    pub delta_vibration_db: f64,
    pub delta_noise_db: f64,
    pub class: Classes,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct VehicleSpread {
    pub id: String,
    /// max − min of ΔTVI_1 over the sites, dB.
    pub delta_vibration_spread_db: f64,
    /// max − min of ΔTVI_2 over the sites, dB.
    pub delta_noise_spread_db: f64,
    /// Whether the vibration class differs between any two sites.
    pub vibration_class_changes: bool,
    pub noise_class_changes: bool,
}
