//! The JSON shapes of `POST /force-density/predict`.

/// The body of `POST /force-density/predict`.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ForceDensityRequest {
    #[serde(default)]
    pub vehicle: VehicleInput,
    /// Train speed, km/h (5–400).
    #[schema(example = 100, minimum = 5.0, maximum = 400.0)]
    pub speed_km_h: f64,
    #[serde(default)]
    pub unevenness: ExcitationInput,
    /// The track and ground the train runs on (as in `POST /transfer-mobility/predict`), default
    /// the nominal site (ballasted track of paper Table 2 on the medium soil). With `distance_m`,
    /// the passage's free-field velocity level there is returned too (L_v = L_F + TM_L).
    /// `building` does not enter a force density and is refused.
    #[serde(default)]
    pub site: Option<SiteInput>,
}

use crate::api::input::site::dto::SiteInput;
use crate::api::input::spectrum::Spectrum;
use crate::api::input::vehicle_model::dto::ExcitationInput;
use crate::api::input::vehicle_model::dto::VehicleInput;
use crate::api::input::vehicle_model::dto::VehicleModelUsed;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// The band force of one axle.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
pub struct AxleForce {
    /// 1 is the vehicle's leading axle.
    pub axle: usize,
    /// From the vehicle's front, m.
    pub position_m: f64,
    /// Band force, dB re 1 N.
    pub force: Spectrum,
}

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
pub struct ForceDensityResponse {
    /// L_F = 10·lg(Σ_j F_j²/L) over one vehicle's axles, dB re 1 N/m^0.5, 1–250 Hz.
    pub force_density: Spectrum,
    /// Each axle's band force.
    pub axle_forces: Vec<AxleForce>,
    /// |A_V| at the leading axle (the vehicle's point receptance, energy mean over each band's
    /// frequencies), dB re 1 m/N.
    pub vehicle_receptance: Spectrum,
    /// |α_T(0)|, the track's point receptance for a wheelset's total force, dB re 1 m/N.
    pub track_receptance: Spectrum,
    /// 1/k_c of one axle, dB re 1 m/N.
    pub contact_receptance_db: f64,
    /// The combined unevenness seen at this speed per frequency band, dB re 1 µm.
    pub unevenness: Spectrum,
    /// With `site.distance_m`: the passage's free-field velocity level there, L_F + TM_L, dB re
    /// 5e-8 m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_level: Option<Spectrum>,
    pub parameters_used: ForceDensityUsed,
    /// Version of the vehicle–track interaction model.
    #[schema(example = 1)]
    pub model_version: u32,
    /// Time of this request's computation, ms (the track's receptance table excluded when it
    /// came from the cache).
    pub computation_time_ms: f64,
    /// Whether the track's receptance table for the site came from the cache.
    pub track_receptance_cached: bool,
}

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
pub struct ForceDensityUsed {
    #[serde(flatten)]
    pub model: VehicleModelUsed,
    /// The site, defaults filled in.
    pub site: SiteInput,
}
