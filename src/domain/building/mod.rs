//! Building terms: those of the nominal profile (method §6.4) and a catalogue of others.

pub mod catalogue;
mod nominal;

pub use catalogue::{CatalogueBuilding, NOMINAL_BUILDING_ID, building, buildings};
pub use nominal::{
    CouplingSource, FTA_RADIATION_ADJUSTMENT_VDB, GROUND_FLOOR_COUPLING_DIN_45672_3_TABLE_A4,
    ground_floor_coupling_db, room_radiation_db,
};

use super::bands::Band;

/// The building terms of a profile: C_b^vib per band and the flat C_b4.
#[derive(Clone, Debug, PartialEq)]
pub enum BuildingTerms {
    /// The nominal building of method §6.4: ground floor of a large building (E DIN 45672-3
    /// Table A.4) and the FTA radiation adjustment.
    NominalGroundFloor,
    /// A building of the catalogue other than the nominal one.
    Catalogued(&'static CatalogueBuilding),
    /// Given by the caller: C_b^vib for every band of the profile, and C_b4 in dB.
    Given {
        floor_coupling_db: Vec<(Band, f64)>,
        room_radiation_db: f64,
    },
}

impl BuildingTerms {
    /// C_b^vib for a band with its source; `None` if a given table lacks the band.
    pub fn floor_coupling_db(&self, band: Band) -> Option<(f64, CouplingSource)> {
        match self {
            BuildingTerms::NominalGroundFloor => Some(ground_floor_coupling_db(band)),
            BuildingTerms::Catalogued(building) => Some(building.floor_coupling_db(band)),
            BuildingTerms::Given {
                floor_coupling_db, ..
            } => floor_coupling_db
                .iter()
                .find(|(b, _)| *b == band)
                .map(|&(_, v)| (v, CouplingSource::Given)),
        }
    }

    pub fn room_radiation_db(&self) -> f64 {
        match self {
            BuildingTerms::NominalGroundFloor => room_radiation_db(),
            BuildingTerms::Catalogued(building) => building.room_radiation_db,
            BuildingTerms::Given {
                room_radiation_db, ..
            } => *room_radiation_db,
        }
    }
}
