//! The building catalogue (`GET /buildings`) and a building as a request names it.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::api::catalogue::profile_dto::FloorCouplingSource;
use crate::api::input::site::dto::BuildingInput;
use crate::api::input::spectrum::Spectrum;

/// A building: the id of one in the catalogue (`GET /buildings`), or its terms given.
#[derive(Clone, Debug, PartialEq, Serialize, ToSchema)]
#[serde(untagged)]
pub enum BuildingChoice {
    #[schema(example = "nominal")]
    Catalogue(String),
    Given(BuildingInput),
}

impl<'de> Deserialize<'de> for BuildingChoice {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        use crate::api::http::strict_json::NameOr;
        Ok(
            match NameOr::deserialize(deserializer, "a building id or an object of building terms")?
            {
                NameOr::Name(id) => BuildingChoice::Catalogue(id),
                NameOr::Object(terms) => BuildingChoice::Given(terms),
            },
        )
    }
}

impl Default for BuildingChoice {
    fn default() -> Self {
        BuildingChoice::Catalogue("nominal".into())
    }
}

#[derive(Clone, Debug, Serialize, Deserialize, ToSchema)]
pub struct BuildingList {
    pub buildings: Vec<BuildingSummary>,
}

#[derive(Clone, Debug, Serialize, Deserialize, ToSchema)]
pub struct BuildingSummary {
    #[schema(example = "nominal")]
    pub id: String,
    pub name: String,
    pub description: String,
}

/// A building's terms: C_b^vib per band as the sum of its components, and C_b4.
#[derive(Clone, Debug, Serialize, Deserialize, ToSchema)]
pub struct BuildingDetail {
    pub id: String,
    pub name: String,
    pub description: String,
    /// C_b^vib in dB per band, 1–250 Hz (a level difference, no reference): ground (free field)
    /// to floor velocity.
    pub floor_coupling_db: Spectrum,
    /// The terms C_b^vib sums, each per band with its source.
    pub components: Vec<BuildingComponent>,
    /// C_b4 in dB: floor velocity re 5e-8 m/s to room sound pressure re 2e-5 Pa.
    pub room_radiation_db: f64,
    pub room_radiation_source: String,
}

#[derive(Clone, Debug, Serialize, Deserialize, ToSchema)]
pub struct BuildingComponent {
    pub name: String,
    pub source: String,
    pub bands: Vec<ComponentBand>,
}

#[derive(Clone, Debug, Serialize, Deserialize, ToSchema)]
pub struct ComponentBand {
    /// Nominal band centre, Hz.
    pub frequency_hz: f64,
    /// Level difference in dB (negative: attenuation).
    pub level_difference_db: f64,
    /// Tabulated in the source, or held from its first or last band.
    pub how: FloorCouplingSource,
}
