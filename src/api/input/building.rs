//! The building catalogue (`GET /buildings`) and a building as a request names it.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::api::input::parser::Parser;
use crate::api::input::site::dto::BuildingInput;
use crate::domain::bands::Band;
use crate::domain::building::BuildingTerms;
use crate::domain::building::CouplingSource;
use crate::domain::profile::profile_bands;
use crate::domain::reference::LineTransferMobility;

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

/// How C_b^vib was obtained for a band.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum FloorCouplingSource {
    Tabulated,
    HeldFromLowestBand,
    HeldFromHighestBand,
    /// Given in the request (site profiles).
    Given,
}

pub fn floor_coupling_source(source: CouplingSource) -> FloorCouplingSource {
    match source {
        CouplingSource::Tabulated => FloorCouplingSource::Tabulated,
        CouplingSource::HeldFromLowestBand => FloorCouplingSource::HeldFromLowestBand,
        CouplingSource::HeldFromHighestBand => FloorCouplingSource::HeldFromHighestBand,
        CouplingSource::Given => FloorCouplingSource::Given,
    }
}

pub(crate) fn building_terms(
    parser: &mut Parser,
    given: &BuildingInput,
    pointer: &str,
) -> Option<BuildingTerms> {
    let radiation_pointer = format!("{pointer}/room_radiation_db");
    if !(given.room_radiation_db.is_finite() && given.room_radiation_db.abs() <= 100.0) {
        parser.error(
            radiation_pointer,
            "must be a finite number of dB within ±100",
        );
        return None;
    }
    if given.floor_coupling_db.reference.is_some() {
        parser.error(
            format!("{pointer}/floor_coupling_db/reference"),
            "C_b^vib is a level difference in dB: give no reference",
        );
        return None;
    }
    // Plain dB: parsed as a spectrum of any quantity for the band checks.
    let spectrum = parser.spectrum::<LineTransferMobility>(
        &given.floor_coupling_db,
        &format!("{pointer}/floor_coupling_db"),
    )?;
    let bands: Vec<(Band, f64)> = spectrum.iter().collect();
    let missing: Vec<String> = profile_bands()
        .into_iter()
        .filter(|b| !spectrum.contains(*b))
        .map(|b| b.to_string())
        .collect();
    if !missing.is_empty() {
        parser.error(
            format!("{pointer}/floor_coupling_db/frequencies_hz"),
            format!(
                "must cover every band from 1 to 250 Hz; missing {}",
                missing.join(", ")
            ),
        );
        return None;
    }
    Some(BuildingTerms::Given {
        floor_coupling_db: bands,
        room_radiation_db: given.room_radiation_db,
    })
}
