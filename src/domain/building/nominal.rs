//! The building terms of the nominal profile (method §6.4): the ground floor of E DIN 45672-3
//! Table A.4 and the FTA radiation adjustment; and how a building term was obtained for a band,
//! which every building's terms report.

use crate::domain::bands::Band;
use crate::domain::reference::{Quantity, Velocity};
use crate::domain::units::{METRES_PER_SECOND_PER_MICROINCH_PER_SECOND, amplitude_ratio_db};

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
