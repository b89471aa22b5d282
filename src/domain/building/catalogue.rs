//! A catalogue of buildings: each one's ground-to-floor level difference C_b^vib as a sum of
//! named components per band, and its room radiation term C_b4, every value with its source.
//!
//! SILVARSTAR's own building terms (its C_b1…C_b4) are not public; these are the published tables
//! that are (research notes `building-and-signals.md` §A1 and `domain.md` §5). Where a table
//! ends, its last value is held and the band says so.

use std::sync::LazyLock;

use super::nominal::{
    CouplingSource, GROUND_FLOOR_COUPLING_DIN_45672_3_TABLE_A4, room_radiation_db,
};
use crate::domain::bands::Band;

/// E DIN 45672-3:2023-02 Table A.1, ground → floor level difference for concrete floors, in dB,
/// by the floor's natural frequency f_e ("valid for every storey"), bands 4–250 Hz. Transcribed
/// from jmrplens/phonometry `vibration/immission/railway_prediction.py` @249bd8e5 (the draft
/// standard itself was not seen); columns f_e = 16, 20, 25 and 31.5 Hz.
const EDIN_A1_BANDS_HZ: [f64; 19] = [
    4.0, 5.0, 6.3, 8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0, 100.0, 125.0,
    160.0, 200.0, 250.0,
];
const EDIN_A1_CONCRETE_FE_16: [f64; 19] = [
    -1.38, -1.48, -1.34, -0.51, 1.42, 6.88, 15.0, 5.87, 0.17, -1.26, -0.96, -2.58, -3.5, -3.47,
    -4.78, -5.0, -5.0, -5.0, -5.0,
];
const EDIN_A1_CONCRETE_FE_20: [f64; 19] = [
    -1.41, -1.21, -1.3, -1.17, -0.44, 1.24, 6.02, 13.12, 5.13, 0.15, -1.1, -0.84, -2.26, -3.06,
    -3.47, -4.78, -5.0, -5.0, -5.0,
];
const EDIN_A1_CONCRETE_FE_25: [f64; 19] = [
    -1.3, -1.21, -1.04, -1.11, -1.0, -0.38, 1.07, 5.17, 11.26, 4.4, 0.13, -0.95, -0.72, -1.94,
    -2.26, -3.06, -3.47, -4.78, -5.0,
];
const EDIN_A1_CONCRETE_FE_31_5: [f64; 19] = [
    -1.25, -1.09, -1.02, -0.87, -0.94, -0.85, -0.32, 0.9, 4.36, 9.5, 3.72, 0.11, -0.8, -0.72,
    -1.94, -2.26, -3.06, -3.47, -4.78,
];

/// Foundation coupling loss per band after Nelson (1987), the per-band form of the FTA/FRA
/// "building coupling loss" by foundation type, as losses in dB (positive = attenuation), bands
/// 5–315 Hz. Source: P. Nelson (ed.), Transportation Noise Reference Book, Butterworths 1987, as
/// tabulated in Moosevellous/Trace `Vibration.bas` @007dec26 (`PutCouplingLoss`), whose author
/// extrapolated the values below 16 Hz.
const NELSON_BANDS_HZ: [f64; 19] = [
    5.0, 6.3, 8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0, 100.0, 125.0, 160.0,
    200.0, 250.0, 315.0,
];
const NELSON_SINGLE_RESIDENTIAL: [f64; 19] = [
    3.0, 3.0, 4.0, 4.0, 5.0, 5.0, 6.0, 6.0, 6.0, 6.0, 6.0, 6.0, 6.0, 5.0, 5.0, 5.0, 4.0, 4.0, 4.0,
];
const NELSON_ONE_TWO_STOREY_COMMERCIAL: [f64; 19] = [
    4.0, 5.0, 5.0, 6.0, 7.0, 8.0, 8.0, 9.0, 9.0, 9.0, 9.0, 9.0, 9.0, 8.0, 8.0, 8.0, 7.0, 6.0, 5.0,
];
const NELSON_TWO_FOUR_STOREY_MASONRY: [f64; 19] = [
    5.0, 6.0, 6.0, 7.0, 9.0, 11.0, 11.0, 12.0, 13.0, 13.0, 13.0, 13.0, 13.0, 12.0, 12.0, 11.0,
    10.0, 9.0, 8.0,
];
const NELSON_LARGE_MASONRY_PILES: [f64; 19] = [
    6.0, 6.0, 6.0, 6.0, 7.0, 7.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0, 13.0, 13.0, 14.0, 14.0, 15.0,
    15.0, 15.0,
];
const NELSON_LARGE_MASONRY_SPREAD_FOOTINGS: [f64; 19] = [
    11.0, 11.0, 11.0, 11.0, 12.0, 13.0, 14.0, 14.0, 15.0, 15.0, 15.0, 15.0, 14.0, 14.0, 14.0, 14.0,
    13.0, 12.0, 11.0,
];

/// Amplification by the resonances of floors, walls and ceilings in the FTA general assessment:
/// +6 dB in every band. FTA Transit Noise and Vibration Impact Assessment Manual (2006, Table 10-1;
/// kept in the 2018 edition). The value is as recalled in the research notes; the manual could
/// not be read past its contents, so it is marked unverified.
pub const FTA_FLOOR_RESONANCE_DB: f64 = 6.0;

/// The values of a component over frequency.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ComponentValues {
    /// One value per band centre (nominal labels, ascending), times `factor` (−1 turns a
    /// published loss into a level difference). Outside the table its first or last value holds.
    Table {
        bands_hz: &'static [f64],
        values_db: &'static [f64],
        factor: f64,
    },
    /// The same value in every band.
    Flat(f64),
}

/// One term of a building's ground-to-floor level difference.
#[derive(Clone, Debug, PartialEq)]
pub struct BuildingComponent {
    pub name: &'static str,
    pub values: ComponentValues,
    pub source: &'static str,
}

impl BuildingComponent {
    /// The level difference in dB at a band, with how it was obtained.
    pub fn level_difference_db(&self, band: Band) -> (f64, CouplingSource) {
        match self.values {
            ComponentValues::Flat(value) => (value, CouplingSource::Tabulated),
            ComponentValues::Table {
                bands_hz,
                values_db,
                factor,
            } => {
                let band_of = |hz: f64| Band::from_frequency(hz).expect("a table's band");
                let (first, last) = (band_of(bands_hz[0]), band_of(bands_hz[bands_hz.len() - 1]));
                if band < first {
                    return (factor * values_db[0], CouplingSource::HeldFromLowestBand);
                }
                if band > last {
                    return (
                        factor * values_db[values_db.len() - 1],
                        CouplingSource::HeldFromHighestBand,
                    );
                }
                let index = bands_hz
                    .iter()
                    .position(|&hz| band_of(hz) == band)
                    .expect("a table covers every band between its first and last");
                (factor * values_db[index], CouplingSource::Tabulated)
            }
        }
    }
}

/// A building of the catalogue.
#[derive(Clone, Debug, PartialEq)]
pub struct CatalogueBuilding {
    pub id: &'static str,
    pub name: &'static str,
    pub description: &'static str,
    /// Summed per band to C_b^vib.
    pub components: Vec<BuildingComponent>,
    /// C_b4: floor velocity level re 5e-8 m/s to room sound pressure level re 2e-5 Pa.
    pub room_radiation_db: f64,
    pub room_radiation_source: &'static str,
}

impl CatalogueBuilding {
    /// C_b^vib at a band: the sum of the components, held where any component is held.
    pub fn floor_coupling_db(&self, band: Band) -> (f64, CouplingSource) {
        let mut source = CouplingSource::Tabulated;
        let mut total = 0.0;
        for component in &self.components {
            let (value, how) = component.level_difference_db(band);
            total += value;
            if source == CouplingSource::Tabulated {
                source = how;
            }
        }
        (total, source)
    }
}

/// The id of the nominal building of the profiles.
pub const NOMINAL_BUILDING_ID: &str = "nominal";

const RADIATION_SOURCE: &str = "FTA Transit Noise and Vibration Impact Assessment Manual (2018) \
    §6.5, radiation adjustment K_rad = −5 dB for floor velocity in VdB; in the references of this \
    service 20·lg(5e-8/2.54e-8) − 5 = +0.883 dB, flat (as in the profiles).";

fn edin_a1(values: &'static [f64; 19]) -> BuildingComponent {
    BuildingComponent {
        name: "ground to floor, concrete floors (E DIN 45672-3 Table A.1)",
        values: ComponentValues::Table {
            bands_hz: &EDIN_A1_BANDS_HZ,
            values_db: values,
            factor: 1.0,
        },
        source: "E DIN 45672-3:2023-02 Table A.1 (ground to floor, concrete floors, valid for \
            every storey), transcribed in jmrplens/phonometry railway_prediction.py @249bd8e5; \
            4–250 Hz, the 4 Hz value held below.",
    }
}

fn nelson(values: &'static [f64; 19]) -> BuildingComponent {
    BuildingComponent {
        name: "foundation coupling loss (Nelson 1987)",
        values: ComponentValues::Table {
            bands_hz: &NELSON_BANDS_HZ,
            values_db: values,
            factor: -1.0,
        },
        source: "Nelson (ed.), Transportation Noise Reference Book (1987), coupling loss by \
            foundation type, as tabulated in Moosevellous/Trace Vibration.bas @007dec26; 5–315 Hz, \
            below 16 Hz extrapolated by that tool's author, the 5 Hz value held below 5 Hz.",
    }
}

fn fta_floor_resonance() -> BuildingComponent {
    BuildingComponent {
        name: "floor, wall and ceiling resonances (FTA general assessment)",
        values: ComponentValues::Flat(FTA_FLOOR_RESONANCE_DB),
        source: "FTA Transit Noise and Vibration Impact Assessment Manual (2006 Table 10-1, kept \
            in 2018): +6 dB. Unverified: as recalled in the research notes, the manual's table \
            could not be read.",
    }
}

static CATALOGUE: LazyLock<Vec<CatalogueBuilding>> = LazyLock::new(|| {
    let concrete = |id, fe: &'static str, values| CatalogueBuilding {
        id,
        name: "Small building with concrete floors",
        description: fe,
        components: vec![edin_a1(values)],
        room_radiation_db: room_radiation_db(),
        room_radiation_source: RADIATION_SOURCE,
    };
    let fta = |id, name, description, values| CatalogueBuilding {
        id,
        name,
        description,
        components: vec![nelson(values), fta_floor_resonance()],
        room_radiation_db: room_radiation_db(),
        room_radiation_source: RADIATION_SOURCE,
    };
    vec![
        CatalogueBuilding {
            id: NOMINAL_BUILDING_ID,
            name: "Ground floor of a large building (the profiles' nominal building)",
            description: "The building of the TVI's nominal situation (method §6.4): ground floor \
                without basement of a large building with concrete floors, no floor resonance; \
                C_b^vib and C_b4 exactly as in profiles nominal@1 and nominal@2.",
            components: vec![BuildingComponent {
                name: "ground to foundation, ground floor without basement (E DIN 45672-3 Table A.4)",
                values: ComponentValues::Table {
                    bands_hz: &A4_BANDS_HZ,
                    values_db: &A4_VALUES_DB,
                    factor: 1.0,
                },
                source: "E DIN 45672-3:2023-02 Table A.4, ground floor without basement, mean \
                    over the measured buildings, 4–80 Hz; 4 Hz value held below, 80 Hz value held \
                    above (assumption of the profiles).",
            }],
            room_radiation_db: room_radiation_db(),
            room_radiation_source: RADIATION_SOURCE,
        },
        concrete(
            "concrete-floors-fe-16",
            "Ground to floor for concrete floors whose natural frequency f_e is 16 Hz (E DIN \
             45672-3 Table A.1: floor resonance +15.0 dB in the 16 Hz band). E DIN 45672-3 \
             clause 5.4.4: predict once per plausible f_e, never with the envelope.",
            &EDIN_A1_CONCRETE_FE_16,
        ),
        concrete(
            "concrete-floors-fe-20",
            "As concrete-floors-fe-16 with f_e = 20 Hz (+13.1 dB at 20 Hz); the catalogue's \
             choice for the paper's site W6 (small building with concrete floors), whose \
             SILVARSTAR terms are not public.",
            &EDIN_A1_CONCRETE_FE_20,
        ),
        concrete(
            "concrete-floors-fe-25",
            "As concrete-floors-fe-16 with f_e = 25 Hz (+11.3 dB at 25 Hz).",
            &EDIN_A1_CONCRETE_FE_25,
        ),
        concrete(
            "concrete-floors-fe-31.5",
            "As concrete-floors-fe-16 with f_e = 31.5 Hz (+9.5 dB at 31.5 Hz).",
            &EDIN_A1_CONCRETE_FE_31_5,
        ),
        fta(
            "fta-single-residential",
            "Single residential building (FTA/FRA type, wood frame)",
            "Foundation coupling loss of a single residential building, 3–6 dB, and the FTA's \
             +6 dB for floor resonances.",
            &NELSON_SINGLE_RESIDENTIAL,
        ),
        fta(
            "fta-1-2-storey-commercial",
            "One- or two-storey commercial building (FTA/FRA type)",
            "Foundation coupling loss of a one- or two-storey commercial building, 4–9 dB, and \
             the FTA's +6 dB for floor resonances.",
            &NELSON_ONE_TWO_STOREY_COMMERCIAL,
        ),
        fta(
            "fta-2-4-storey-masonry",
            "Two- to four-storey masonry building on spread footings (FTA/FRA type)",
            "Foundation coupling loss of a two- to four-storey masonry building on spread \
             footings, 5–13 dB, and the FTA's +6 dB for floor resonances.",
            &NELSON_TWO_FOUR_STOREY_MASONRY,
        ),
        fta(
            "fta-large-masonry-piles",
            "Large masonry building on piles (FTA/FRA type)",
            "Foundation coupling loss of a large masonry building on piles, 6–15 dB, and the \
             FTA's +6 dB for floor resonances.",
            &NELSON_LARGE_MASONRY_PILES,
        ),
        fta(
            "fta-large-masonry-spread-footings",
            "Large masonry building on spread footings (FTA/FRA type)",
            "Foundation coupling loss of a large masonry building on spread footings, 11–15 dB, \
             and the FTA's +6 dB for floor resonances.",
            &NELSON_LARGE_MASONRY_SPREAD_FOOTINGS,
        ),
    ]
});

const A4_BANDS_HZ: [f64; 14] = {
    let mut bands = [0.0; 14];
    let mut i = 0;
    while i < 14 {
        bands[i] = GROUND_FLOOR_COUPLING_DIN_45672_3_TABLE_A4[i].0;
        i += 1;
    }
    bands
};
const A4_VALUES_DB: [f64; 14] = {
    let mut values = [0.0; 14];
    let mut i = 0;
    while i < 14 {
        values[i] = GROUND_FLOOR_COUPLING_DIN_45672_3_TABLE_A4[i].1;
        i += 1;
    }
    values
};

/// Every building of the catalogue, the nominal one first.
pub fn buildings() -> &'static [CatalogueBuilding] {
    &CATALOGUE
}

/// The building with this id.
pub fn building(id: &str) -> Option<&'static CatalogueBuilding> {
    CATALOGUE.iter().find(|b| b.id == id)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::building::nominal::ground_floor_coupling_db;

    fn at(hz: f64) -> Band {
        Band::from_frequency(hz).unwrap()
    }

    #[test]
    fn the_nominal_entry_is_the_profiles_building_in_every_band() {
        let nominal = building(NOMINAL_BUILDING_ID).unwrap();
        for band in Band::all() {
            assert_eq!(
                nominal.floor_coupling_db(band),
                ground_floor_coupling_db(band)
            );
        }
        assert_eq!(nominal.room_radiation_db, room_radiation_db());
    }

    #[test]
    fn concrete_floors_peak_at_their_natural_frequency_as_table_a1_prints() {
        // E DIN 45672-3 Table A.1: +15.0 dB at f = f_e = 16 Hz, +13.12 at 20, +11.26 at 25, +9.5 at 31.5.
        for (id, fe, peak) in [
            ("concrete-floors-fe-16", 16.0, 15.0),
            ("concrete-floors-fe-20", 20.0, 13.12),
            ("concrete-floors-fe-25", 25.0, 11.26),
            ("concrete-floors-fe-31.5", 31.5, 9.5),
        ] {
            let b = building(id).unwrap();
            assert_eq!(
                b.floor_coupling_db(at(fe)),
                (peak, CouplingSource::Tabulated)
            );
            let max = Band::all()
                .map(|band| b.floor_coupling_db(band).0)
                .fold(f64::NEG_INFINITY, f64::max);
            assert_eq!(max, peak, "{id}");
        }
        // Below 4 Hz the 4 Hz value holds; 250 Hz is the table's last band.
        let b = building("concrete-floors-fe-20").unwrap();
        assert_eq!(
            b.floor_coupling_db(at(2.0)),
            (-1.41, CouplingSource::HeldFromLowestBand)
        );
        assert_eq!(
            b.floor_coupling_db(at(250.0)),
            (-5.0, CouplingSource::Tabulated)
        );
    }

    #[test]
    fn fta_types_are_the_nelson_loss_negated_plus_six_db() {
        // Nelson 1987: large masonry on spread footings loses 15 dB at 31.5 Hz, a single
        // residential building 6 dB; below 5 Hz the 5 Hz value holds.
        let spread = building("fta-large-masonry-spread-footings").unwrap();
        assert_eq!(spread.floor_coupling_db(at(31.5)).0, -15.0 + 6.0);
        let house = building("fta-single-residential").unwrap();
        assert_eq!(house.floor_coupling_db(at(31.5)).0, -6.0 + 6.0);
        assert_eq!(
            house.floor_coupling_db(at(1.0)),
            (-3.0 + 6.0, CouplingSource::HeldFromLowestBand)
        );
    }

    #[test]
    fn ids_are_unique_and_every_building_covers_every_band() {
        let mut ids: Vec<&str> = buildings().iter().map(|b| b.id).collect();
        ids.sort();
        ids.dedup();
        assert_eq!(ids.len(), buildings().len());
        for b in buildings() {
            for band in Band::all() {
                assert!(b.floor_coupling_db(band).0.is_finite());
            }
        }
    }
}
