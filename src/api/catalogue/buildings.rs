//! `GET /buildings` and `GET /buildings/{id}`: the building catalogue.

use axum::Json;
use axum::extract::Path;
use axum::extract::rejection::PathRejection;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use crate::api::http::problem::{ApiError, Problem, path_rejection};
use crate::api::input::building::FloorCouplingSource;
use crate::api::input::building::floor_coupling_source;
use crate::api::input::spectrum::Spectrum;
use crate::api::state::AppState;
use crate::domain::building::{CatalogueBuilding, building, buildings};
use crate::domain::profile::profile_bands;

pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new()
        .routes(routes!(list_buildings))
        .routes(routes!(get_building))
}

fn detail(b: &CatalogueBuilding) -> BuildingDetail {
    let bands = profile_bands();
    BuildingDetail {
        id: b.id.to_string(),
        name: b.name.to_string(),
        description: b.description.to_string(),
        floor_coupling_db: Spectrum {
            frequencies_hz: bands.iter().map(|band| band.nominal_hz()).collect(),
            levels_db: bands
                .iter()
                .map(|&band| b.floor_coupling_db(band).0)
                .collect(),
            reference: None,
        },
        components: b
            .components
            .iter()
            .map(|c| BuildingComponent {
                name: c.name.to_string(),
                source: c.source.to_string(),
                bands: bands
                    .iter()
                    .map(|&band| {
                        let (value, how) = c.level_difference_db(band);
                        ComponentBand {
                            frequency_hz: band.nominal_hz(),
                            level_difference_db: value,
                            how: floor_coupling_source(how),
                        }
                    })
                    .collect(),
            })
            .collect(),
        room_radiation_db: b.room_radiation_db,
        room_radiation_source: b.room_radiation_source.to_string(),
    }
}

/// The buildings `POST /levels` can name: the profiles' nominal building, small buildings with
/// concrete floors (E DIN 45672-3) and the FTA/FRA building types (Nelson 1987 coupling losses).
#[utoipa::path(get, path = "/buildings", tag = "buildings",
    responses((status = 200, description = "The catalogue", body = BuildingList, example = json!(crate::api::examples::answers::buildings()))))]
pub(crate) async fn list_buildings() -> Json<BuildingList> {
    Json(BuildingList {
        buildings: buildings()
            .iter()
            .map(|b| BuildingSummary {
                id: b.id.to_string(),
                name: b.name.to_string(),
                description: b.description.to_string(),
            })
            .collect(),
    })
}

/// One building: C_b^vib per band (1–250 Hz) as the sum of its components, each per band with
/// its source and whether the value is tabulated or held, and C_b4 with its source.
#[utoipa::path(get, path = "/buildings/{id}", tag = "buildings",
    params(("id" = String, Path, description = "A catalogue id", example = "concrete-floors-fe-20")),
    responses(
        (status = 200, description = "The building", body = BuildingDetail, example = json!(crate::api::examples::answers::building_nominal())),
        (status = 404, description = "No such building", body = Problem, content_type = "application/problem+json"),
    ))]
pub(crate) async fn get_building(
    id: Result<Path<String>, PathRejection>,
) -> Result<Json<BuildingDetail>, ApiError> {
    let Path(id) = id.map_err(path_rejection)?;
    let found = building(&id).ok_or_else(|| ApiError::UnknownId {
        path: format!("/buildings/{id}"),
        what: "building",
        known: buildings().iter().map(|b| b.id.to_string()).collect(),
    })?;
    Ok(Json(detail(found)))
}

#[derive(Clone, Debug, Serialize, Deserialize, ToSchema)]
pub(crate) struct BuildingList {
    pub buildings: Vec<BuildingSummary>,
}

#[derive(Clone, Debug, Serialize, Deserialize, ToSchema)]
pub(crate) struct BuildingSummary {
    #[schema(example = "nominal")]
    pub id: String,
    pub name: String,
    pub description: String,
}

/// A building's terms: C_b^vib per band as the sum of its components, and C_b4.
#[derive(Clone, Debug, Serialize, Deserialize, ToSchema)]
pub(crate) struct BuildingDetail {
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
pub(crate) struct BuildingComponent {
    pub name: String,
    pub source: String,
    pub bands: Vec<ComponentBand>,
}

#[derive(Clone, Debug, Serialize, Deserialize, ToSchema)]
pub(crate) struct ComponentBand {
    /// Nominal band centre, Hz.
    pub frequency_hz: f64,
    /// Level difference in dB (negative: attenuation).
    pub level_difference_db: f64,
    /// Tabulated in the source, or held from its first or last band.
    pub how: FloorCouplingSource,
}
