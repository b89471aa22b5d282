//! Building terms: those of the nominal profile (method §6.4) and a catalogue of others.

pub mod catalogue;

pub use catalogue::{CatalogueBuilding, NOMINAL_BUILDING_ID, building, buildings};

use super::bands::Band;
use super::reference::{Quantity, Velocity};
use super::units::{METRES_PER_SECOND_PER_MICROINCH_PER_SECOND, amplitude_ratio_db};

/// C_b^vib: ground-to-foundation level difference for the ground floor of a building without
/// basement, mean over the measured buildings, in dB, for the bands 4–80 Hz.
/// Source: draft standard E DIN 45672-3:2023-02, Table A.4.
pub const GROUND_FLOOR_COUPLING_DIN_45672_3_TABLE_A4: [(f64, f64); 14] = [
    (4.0, -3.2),
    (5.0, -3.0),
    (6.3, -3.9),
    (8.0, -3.0),
    (10.0, -2.2),
    (12.5, -1.9),
    (16.0, -3.1),
    (20.0, -4.2),
    (25.0, -5.8),
    (31.5, -6.4),
    (40.0, -5.7),
    (50.0, -4.9),
    (63.0, -5.3),
    (80.0, -4.7),
];

/// How a building term was obtained for a band.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CouplingSource {
    /// Tabulated in the term's source (for the nominal building E DIN 45672-3:2023-02 Table A.4).
    Tabulated,
    /// Below the table's first band its value is held (nominal building: the 4 Hz value below
    /// 4 Hz, an assumption of profile `nominal` v1).
    HeldFromLowestBand,
    /// Above the table's last band its value is held (nominal building: the 80 Hz value above
    /// 80 Hz).
    HeldFromHighestBand,
    /// Given by the caller of a site profile.
    Given,
}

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

/// C_b^vib for a band, with how it was obtained.
pub fn ground_floor_coupling_db(band: Band) -> (f64, CouplingSource) {
    let table = &GROUND_FLOOR_COUPLING_DIN_45672_3_TABLE_A4;
    let (first, last) = (table[0], table[table.len() - 1]);
    let first_band = Band::from_frequency(first.0).expect("table band");
    let last_band = Band::from_frequency(last.0).expect("table band");
    if band < first_band {
        return (first.1, CouplingSource::HeldFromLowestBand);
    }
    if band > last_band {
        return (last.1, CouplingSource::HeldFromHighestBand);
    }
    let value = table
        .iter()
        .find(|(label, _)| Band::from_frequency(*label) == Ok(band))
        .map(|&(_, value)| value)
        .expect("every band from 4 to 80 Hz is tabulated");
    (value, CouplingSource::Tabulated)
}

/// Radiation adjustment K_rad of the FTA detailed method (FTA Transit Noise and Vibration Impact
/// Assessment Manual, 2018, §6.5): room sound level in dB re 20 µPa = floor velocity in VdB − 5 dB.
pub const FTA_RADIATION_ADJUSTMENT_VDB: f64 = -5.0;

/// C_b4: floor velocity level re 5e-8 m/s to room sound pressure level re 2e-5 Pa, flat:
/// the reference change from VdB to re 5e-8 m/s plus K_rad, +0.883 dB.
pub fn room_radiation_db() -> f64 {
    amplitude_ratio_db(
        Velocity::canonical_reference().amplitude_si / METRES_PER_SECOND_PER_MICROINCH_PER_SECOND,
    ) + FTA_RADIATION_ADJUSTMENT_VDB
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radiation_term_is_0_883_db() {
        assert!((room_radiation_db() - 0.883).abs() < 5e-4);
    }

    #[test]
    fn coupling_is_tabulated_from_4_to_80_hz_and_held_outside() {
        let at = |f: f64| ground_floor_coupling_db(Band::from_frequency(f).unwrap());
        assert_eq!(at(1.0), (-3.2, CouplingSource::HeldFromLowestBand));
        assert_eq!(at(4.0), (-3.2, CouplingSource::Tabulated));
        assert_eq!(at(31.5), (-6.4, CouplingSource::Tabulated));
        assert_eq!(at(80.0), (-4.7, CouplingSource::Tabulated));
        assert_eq!(at(250.0), (-4.7, CouplingSource::HeldFromHighestBand));
    }
}
