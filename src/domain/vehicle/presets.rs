//! Vehicle presets for the paper's cases (Table 3), each parameter with its public source.
//!
//! The paper's Table 1 (its "generic IC" and freight parameters) is not in its text, so the
//! values come from published parameter sets (`shared/research/vehicle-model.md` §1) and were
//! chosen before any comparison with the paper's Table 4, not fitted to it:
//!
//! - STEM (StemVibrations/STEM, BSD-3, `stem/load.py` @93fee8d3, which cites Ricardo 2025,
//!   S. Rietmeijer, "STEM parameter overzicht"): a half (one-rail) model, so masses, inertias,
//!   stiffnesses and dampings are doubled here to the whole vehicle.
//! - TTB-2D (DanielCanteroNTNU/TTB-2D, `TrainProp_*.m` @ebb0721d): the Eurostar EC2–EC8
//!   articulated trailer after Doménech et al. 2014, for the articulated geometry's axle load.
//!
//! Presets are versioned like profiles. Version 1 is those published values as chosen before any
//! comparison. Version 2 (the default) calibrates what the paper does not print
//! against its Tables 4 and 6 (`docs/calc/calibrate_presets.py`, output committed beside it),
//! each value within the range published vehicles of its kind have; every parameter says whether
//! it is taken from a source or calibrated.

use super::{Layout, STANDARD_GRAVITY_M_S2, VehicleModel, VehicleParameters};

/// G of δ = G·P^(2/3) per wheel, m/N^(2/3): STEM presets (`stem/load.py` @93fee8d3), the value
/// G = 4.57e-8·R^−0.149 gives for a wheel radius R = 0.46 m.
pub const HERTZ_CONSTANT_M_N_2_3: f64 = 5.13e-8;

/// The version `intercity`, `intercity-articulated` and `freight` alone select.
pub const LATEST_PRESET_VERSION: u32 = 2;

/// T1's wheelsets (and T2's, T5's), calibrated on T3's ΔTVI (paper Table 4: +3.9 dB for 1800 kg
/// in all three models); published passenger wheelsets span 1184–2200 kg.
pub const CALIBRATED_INTERCITY_WHEELSET_KG: f64 = 1_200.0;
/// T4's wheelsets, calibrated on T4's ΔTVI (the paper: the IC's vehicles).
pub const CALIBRATED_ARTICULATED_WHEELSET_KG: f64 = 1_200.0;
/// T6's secondary suspension per bogie, calibrated on T6's ΔTVI in Tables 4 and 6; published
/// freight wagons span 1.2e7 (STEM) to 2.37e8 N/m (ROSE Falns).
pub const CALIBRATED_FREIGHT_SECONDARY_N_M: f64 = 2.4e7;
/// T6's body mass, calibrated with its secondary; published wagons span 29.5 t (ROSE Sgns) to
/// 81 t (STEM freight loaded).
pub const CALIBRATED_FREIGHT_BODY_KG: f64 = 65_000.0;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Preset {
    /// Paper T1: a conventional intercity coach.
    Intercity,
    /// Paper T4: articulated intercity, 18.7 m vehicles, 3 m axle distance, 1 DOF per wheelset.
    IntercityArticulated,
    /// Paper T6: a loaded four-axle freight wagon with a very stiff secondary suspension.
    Freight,
}

impl Preset {
    pub const ALL: [Preset; 3] = [
        Preset::Intercity,
        Preset::IntercityArticulated,
        Preset::Freight,
    ];

    pub fn id(self) -> &'static str {
        match self {
            Preset::Intercity => "intercity",
            Preset::IntercityArticulated => "intercity-articulated",
            Preset::Freight => "freight",
        }
    }

    pub fn from_id(id: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.id() == id)
    }
}

/// Whether a value is taken from a public source (or computed from such values) or chosen by
/// calibration against the paper's published results.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ValueBasis {
    Sourced,
    Calibrated,
}

/// Where one parameter's value comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParameterSource {
    /// The parameter's name, as in [`VehicleParameters`] and the API.
    pub parameter: &'static str,
    pub unit: &'static str,
    pub source: &'static str,
    pub basis: ValueBasis,
}

/// A preset: its parameters, what it stands for, and the source of every value.
#[derive(Clone, Debug, PartialEq)]
pub struct PresetDefinition {
    pub which: Preset,
    pub id: &'static str,
    pub version: u32,
    pub description: &'static str,
    /// The case of the paper's Table 3 it stands for.
    pub paper_case: &'static str,
    pub parameters: VehicleParameters,
    pub sources: Vec<ParameterSource>,
}

impl PresetDefinition {
    /// `id@version`, the name that selects exactly this version.
    pub fn selector(&self) -> String {
        format!("{}@{}", self.id, self.version)
    }
}

/// STEM "passenger light" doubled to the whole vehicle, the lighter of STEM's two passenger
/// coaches (the paper's T3 raises T1's wheelset to 1800 kg, so T1's is lighter than that), with
/// `wheelset_mass_kg` (1700 kg in version 1, STEM's).
fn intercity(wheelset_mass_kg: f64) -> VehicleParameters {
    let body_mass_kg = 29_000.0;
    let bogie_mass_kg = 2_600.0;
    VehicleParameters {
        model: VehicleModel::Full10Dof,
        layout: Layout::Bogies,
        body_mass_kg,
        body_pitch_inertia_kg_m2: 1.8e6,
        bogie_mass_kg,
        bogie_pitch_inertia_kg_m2: 2.3e3,
        wheelset_mass_kg,
        primary_stiffness_n_m: 1.48e6,
        primary_damping_n_s_m: 1.28e4,
        secondary_stiffness_n_m: 8.0e5,
        secondary_damping_n_s_m: 4.4e4,
        bogie_centre_distance_m: 19.0,
        axle_spacing_m: 2.56,
        vehicle_length_m: 25.0,
        static_axle_load_n: (body_mass_kg + 2.0 * bogie_mass_kg + 4.0 * wheelset_mass_kg)
            * STANDARD_GRAVITY_M_S2
            / 4.0,
        hertz_constant_m_n_2_3: HERTZ_CONSTANT_M_N_2_3,
    }
}

/// STEM "freight loaded" doubled to the whole vehicle: its secondary stiffness (1.2e7 N/m per
/// bogie) is 15 times the passenger coaches', the "very stiff secondary suspension" of T6.
fn freight(secondary_stiffness_n_m: f64, body_mass_kg: f64) -> VehicleParameters {
    let bogie_mass_kg = 1_800.0;
    let wheelset_mass_kg = 1_400.0;
    VehicleParameters {
        model: VehicleModel::Full10Dof,
        layout: Layout::Bogies,
        body_mass_kg,
        body_pitch_inertia_kg_m2: 7.3e5,
        bogie_mass_kg,
        bogie_pitch_inertia_kg_m2: 1.7e3,
        wheelset_mass_kg,
        primary_stiffness_n_m: 5.2e6,
        primary_damping_n_s_m: 3.0e4,
        secondary_stiffness_n_m,
        secondary_damping_n_s_m: 1.3e5,
        bogie_centre_distance_m: 14.0,
        axle_spacing_m: 1.8,
        vehicle_length_m: 17.0,
        static_axle_load_n: (body_mass_kg + 2.0 * bogie_mass_kg + 4.0 * wheelset_mass_kg)
            * STANDARD_GRAVITY_M_S2
            / 4.0,
        hertz_constant_m_n_2_3: HERTZ_CONSTANT_M_N_2_3,
    }
}

/// The paper's T4: the intercity's parameters ("unless otherwise stated, the same properties"),
/// 18.7 m vehicles with one two-axle bogie each at 3 m axle distance, modelled by the wheelsets;
/// the axle load of the Eurostar EC2–EC8 articulated trailer, whose geometry this is.
fn intercity_articulated(wheelset_mass_kg: f64) -> VehicleParameters {
    VehicleParameters {
        model: VehicleModel::Wheelset,
        layout: Layout::Articulated,
        axle_spacing_m: 3.0,
        vehicle_length_m: 18.7,
        // TTB-2D EC2–EC8: body 22 525 kg, bogie 2 900 kg, two wheelsets of 1 900 kg on two axles.
        static_axle_load_n: (22_525.0 + 2_900.0 + 2.0 * 1_900.0) * STANDARD_GRAVITY_M_S2 / 2.0,
        ..intercity(wheelset_mass_kg)
    }
}

/// The masses, suspensions and geometry of a bogie vehicle, all from one source.
fn bogie_vehicle_sources(source: &'static str) -> Vec<ParameterSource> {
    let mut sources = Vec::new();
    let rows: [(&'static str, &'static str); 11] = [
        ("body_mass_kg", "kg"),
        ("body_pitch_inertia_kg_m2", "kg m^2"),
        ("bogie_mass_kg", "kg"),
        ("bogie_pitch_inertia_kg_m2", "kg m^2"),
        ("wheelset_mass_kg", "kg"),
        ("primary_stiffness_n_m", "N/m per axle"),
        ("primary_damping_n_s_m", "N s/m per axle"),
        ("secondary_stiffness_n_m", "N/m per bogie"),
        ("secondary_damping_n_s_m", "N s/m per bogie"),
        ("bogie_centre_distance_m", "m"),
        ("axle_spacing_m", "m"),
    ];
    for (parameter, unit) in rows {
        sources.push(ParameterSource {
            parameter,
            unit,
            source,
            basis: ValueBasis::Sourced,
        });
    }
    sources
}

/// Replaces the source of `parameter` by its calibration.
fn calibrated(sources: &mut [ParameterSource], parameter: &str, source: &'static str) {
    let row = sources
        .iter_mut()
        .find(|s| s.parameter == parameter)
        .expect("every parameter has a source");
    row.source = source;
    row.basis = ValueBasis::Calibrated;
}

fn common_sources(length_source: &'static str, load_source: &'static str) -> [ParameterSource; 4] {
    [
        ParameterSource {
            parameter: "vehicle_length_m",
            unit: "m",
            source: length_source,
            basis: ValueBasis::Sourced,
        },
        ParameterSource {
            parameter: "static_axle_load_n",
            unit: "N",
            source: load_source,
            basis: ValueBasis::Sourced,
        },
        ParameterSource {
            parameter: "hertz_constant_m_n_2_3",
            unit: "m/N^(2/3)",
            source: "STEM (StemVibrations/STEM, BSD-3) stem/load.py @93fee8d3: G = 5.13e-8 m/N^(2/3), \
                exponent 1.5; equal to G = 4.57e-8·R^-0.149 at a wheel radius of 0.46 m. Linearised \
                about the static wheel load: k_H = 1.5·P^(1/3)/G per wheel, two wheels per axle.",
            basis: ValueBasis::Sourced,
        },
        ParameterSource {
            parameter: "model",
            unit: "",
            source: "Paper §4: TRAFFIC and MOTIV model the vehicles with 10 DOF, except the \
                articulated T4 (1 DOF per wheelset); the SILVARSTAR tool uses 3 DOF per axle.",
            basis: ValueBasis::Sourced,
        },
    ]
}

/// The latest version of the preset, with every parameter's source.
pub fn preset(which: Preset) -> PresetDefinition {
    preset_version(which, LATEST_PRESET_VERSION).expect("the latest version exists")
}

/// Version `version` of the preset (1 or 2), with every parameter's source.
pub fn preset_version(which: Preset, version: u32) -> Option<PresetDefinition> {
    match (which, version) {
        (Preset::Intercity, 1 | 2) => Some(intercity_definition(version)),
        (Preset::IntercityArticulated, 1 | 2) => Some(articulated_definition(version)),
        (Preset::Freight, 1 | 2) => Some(freight_definition(version)),
        _ => None,
    }
}

/// Resolves `id` (the latest version) or `id@version`.
pub fn resolve_preset(selector: &str) -> Option<PresetDefinition> {
    match selector.split_once('@') {
        Some((id, version)) => preset_version(Preset::from_id(id)?, version.parse().ok()?),
        None => Some(preset(Preset::from_id(selector)?)),
    }
}

fn intercity_definition(version: u32) -> PresetDefinition {
    let mut sources = bogie_vehicle_sources(
        "STEM (StemVibrations/STEM, BSD-3) stem/load.py @93fee8d3, preset \"passenger \
         light\" (citing Ricardo 2025, S. Rietmeijer, STEM parameter overzicht): a \
         one-rail half model, masses, inertias, stiffnesses and dampings doubled here.",
    );
    sources.extend(common_sources(
        "STEM \"passenger light\" (stem/load.py @93fee8d3): 25 m.",
        "Computed: (body + 2 bogies + 4 wheelsets)·g/4, g = 9.80665 m/s².",
    ));
    let (wheelset_mass_kg, description) = if version == 1 {
        (
            1_700.0,
            "Conventional intercity coach: four axles in two bogies, 10-DOF vehicle (body and \
             bogies bounce and pitch, four wheelsets), 1700 kg wheelsets (STEM's; version 1).",
        )
    } else {
        calibrated(
            &mut sources,
            "wheelset_mass_kg",
            "Calibrated against the paper (docs/calc/calibrate_presets.py, output in \
             docs/calc/calibrate_presets.out.md): T3 differs from T1 only in its \
             1800 kg wheelsets and raises TVI_1 by 3.9 dB in all three of the paper's models \
             (Table 4); 1200 kg gives +4.0 dB here, the least costly value searched (the grid's \
             lowest: the cost still falls there). Published passenger wheelsets span 1184 kg \
             (railFE EC EW4 Panorama coach) to 2200 kg (TTB-2D Pioneer M); STEM's 1700 kg \
             (version 1) gives +0.6 dB.",
        );
        (
            CALIBRATED_INTERCITY_WHEELSET_KG,
            "Conventional intercity coach: four axles in two bogies, 10-DOF vehicle (body and \
             bogies bounce and pitch, four wheelsets), 1200 kg wheelsets calibrated on the \
             paper's T3.",
        )
    };
    PresetDefinition {
        which: Preset::Intercity,
        id: Preset::Intercity.id(),
        version,
        description,
        paper_case: "T1 (reference IC train at 100 km/h); T2 = with `wheel_roughness` `high`; \
            T3 = with `wheelset_mass_kg` 1800; T5 = at 120 km/h",
        parameters: intercity(wheelset_mass_kg),
        sources,
    }
}

fn articulated_definition(version: u32) -> PresetDefinition {
    let mut sources = bogie_vehicle_sources(
        "As preset `intercity` (STEM \"passenger light\", doubled): paper §4, \"unless \
         otherwise stated, the same properties are used in the other cases\". Only the \
         wheelset mass enters a wheelset model's dynamics.",
    );
    sources.retain(|s| s.parameter != "axle_spacing_m");
    sources.push(ParameterSource {
        parameter: "axle_spacing_m",
        unit: "m",
        source: "Paper Table 3, T4: axle distance 3 m (also the wheelbase of the Eurostar \
            EC2–EC8 articulated trailer in TTB-2D TrainProp_*.m @ebb0721d).",
        basis: ValueBasis::Sourced,
    });
    sources.extend(common_sources(
        "Paper Table 3, T4: vehicle length 18.7 m (the bogie pitch 8.926 + 9.774 m of the \
         Eurostar EC2–EC8 trailer in TTB-2D @ebb0721d, after Doménech et al. 2014).",
        "Computed from the Eurostar EC2–EC8 articulated trailer of TTB-2D \
         (TrainProp_*.m @ebb0721d, after Doménech et al. 2014): (22 525 kg body + 2 900 kg \
         bogie + 2 × 1 900 kg wheelsets)·g/2.",
    ));
    let wheelset_mass_kg = if version == 1 {
        1_700.0
    } else {
        calibrated(
            &mut sources,
            "wheelset_mass_kg",
            "Calibrated against the paper (docs/calc/calibrate_presets.py): T4's \
             ΔTVI of Table 4 (−3.2/−1.5 dB TRAFFIC, −2.4/−2.2 dB SILVARSTAR); the paper's T4 \
             has the IC's properties, and the calibrated IC wheelset (1200 kg) is also the \
             least costly value searched here (the grid's lowest; the cost still falls there). \
             Within the published passenger range (1184–2200 kg); the Eurostar trailer whose \
             geometry this is has 1900 kg. The static axle load follows it (less 500 kg·g).",
        );
        CALIBRATED_ARTICULATED_WHEELSET_KG
    };
    let mut parameters = intercity_articulated(wheelset_mass_kg);
    // The load follows the wheelset as an override of version 1 would (its carried mass kept).
    parameters.static_axle_load_n += (wheelset_mass_kg - 1_700.0) * STANDARD_GRAVITY_M_S2;
    PresetDefinition {
        which: Preset::IntercityArticulated,
        id: Preset::IntercityArticulated.id(),
        version,
        description: "Articulated intercity: 18.7 m car bodies sharing one two-axle bogie each \
            (3 m wheelbase), two axles per vehicle, modelled by the wheelsets alone (1 DOF per \
            axle) as the paper does.",
        paper_case: "T4",
        parameters,
        sources,
    }
}

fn freight_definition(version: u32) -> PresetDefinition {
    let mut sources = bogie_vehicle_sources(
        "STEM (StemVibrations/STEM, BSD-3) stem/load.py @93fee8d3, preset \"freight \
         loaded\": a one-rail half model, masses, inertias, stiffnesses and dampings \
         doubled here. Its secondary stiffness is 15 times the passenger coaches'.",
    );
    sources.extend(common_sources(
        "STEM \"freight loaded\" (stem/load.py @93fee8d3): 17 m (its docs/loads.rst \
         prints 13 m; 17 m is also the SNCF four-axle wagon length of the CNOSSOS-EU \
         vehicle table in NoiseModelling @35d2da1b).",
        "Computed: (body + 2 bogies + 4 wheelsets)·g/4, g = 9.80665 m/s² (22.5 t per axle in \
         version 1, 18.6 t in version 2).",
    ));
    let (secondary_stiffness_n_m, body_mass_kg, description) = if version == 1 {
        (
            1.2e7,
            81_000.0,
            "Loaded four-axle freight wagon with a very stiff secondary suspension (STEM's, \
             1.2e7 N/m per bogie), 10-DOF vehicle, 81 t body, 1400 kg wheelsets, 17 m long.",
        )
    } else {
        calibrated(
            &mut sources,
            "secondary_stiffness_n_m",
            "Calibrated against the paper (docs/calc/calibrate_presets.py, output in \
             docs/calc/calibrate_presets.out.md): T6's ΔTVI in Table 4 and its \
             differences in every situation of Table 6. Published wagon secondaries span \
             1.2e7 N/m per bogie (STEM freight loaded) to 2.37e8 N/m (ROSE Falns, as coded); \
             2.4e7 is ROSE's Tapps.",
        );
        calibrated(
            &mut sources,
            "body_mass_kg",
            "Calibrated with the secondary suspension (docs/calc/calibrate_presets.py) \
             on T6's ΔTVI in Tables 4 and 6. Published loaded wagon bodies span \
             29.5 t (ROSE Sgns) to 81 t (STEM freight loaded, 22.5 t per axle); 65 t is ROSE's \
             Tapps (as coded, doubled).",
        );
        (
            CALIBRATED_FREIGHT_SECONDARY_N_M,
            CALIBRATED_FREIGHT_BODY_KG,
            "Loaded four-axle freight wagon with a very stiff secondary suspension (2.4e7 N/m \
             per bogie, calibrated on the paper's T6), 10-DOF vehicle, 65 t body, 1400 kg \
             wheelsets, 17 m long.",
        )
    };
    PresetDefinition {
        which: Preset::Freight,
        id: Preset::Freight.id(),
        version,
        description,
        paper_case: "T6",
        parameters: freight(secondary_stiffness_n_m, body_mass_kg),
        sources,
    }
}

/// Every version of every preset, in the order of the paper's cases, oldest first.
pub fn all_presets() -> Vec<PresetDefinition> {
    Preset::ALL
        .into_iter()
        .flat_map(|p| (1..=LATEST_PRESET_VERSION).filter_map(move |v| preset_version(p, v)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_parameter_of_every_preset_has_a_source() {
        for definition in all_presets() {
            for parameter in [
                "body_mass_kg",
                "body_pitch_inertia_kg_m2",
                "bogie_mass_kg",
                "bogie_pitch_inertia_kg_m2",
                "wheelset_mass_kg",
                "primary_stiffness_n_m",
                "primary_damping_n_s_m",
                "secondary_stiffness_n_m",
                "secondary_damping_n_s_m",
                "bogie_centre_distance_m",
                "axle_spacing_m",
                "vehicle_length_m",
                "static_axle_load_n",
                "hertz_constant_m_n_2_3",
                "model",
            ] {
                let count = definition
                    .sources
                    .iter()
                    .filter(|s| s.parameter == parameter)
                    .count();
                assert_eq!(count, 1, "{} {parameter}", definition.id);
            }
        }
    }

    #[test]
    fn the_freight_wagon_carries_22_5_tonnes_per_axle() {
        let load = freight(1.2e7, 81_000.0).static_axle_load_n / STANDARD_GRAVITY_M_S2;
        assert!((load - 22_550.0).abs() < 1.0, "{load} kg");
    }

    #[test]
    fn version_1_is_kept_and_version_2_differs_only_where_calibrated() {
        for which in Preset::ALL {
            let v1 = preset_version(which, 1).unwrap();
            let v2 = preset_version(which, 2).unwrap();
            assert_eq!(resolve_preset(which.id()), Some(v2.clone()));
            assert_eq!(resolve_preset(&v1.selector()), Some(v1.clone()));
            let echo = |p: &VehicleParameters| format!("{p:?}");
            assert_ne!(echo(&v1.parameters), echo(&v2.parameters));
            for (a, b) in v1.sources.iter().zip(&v2.sources) {
                assert_eq!(a.parameter, b.parameter);
                assert_eq!(a.basis, ValueBasis::Sourced);
                // A value that changed is marked calibrated (the static load follows the masses).
                if b.basis == ValueBasis::Sourced {
                    assert_eq!(a.source, b.source);
                }
            }
        }
        // Version 1's values, as shipped before the calibration.
        assert_eq!(
            preset_version(Preset::Intercity, 1)
                .unwrap()
                .parameters
                .wheelset_mass_kg,
            1_700.0
        );
        assert_eq!(
            preset_version(Preset::Freight, 1)
                .unwrap()
                .parameters
                .secondary_stiffness_n_m,
            1.2e7
        );
        assert_eq!(resolve_preset("intercity@3"), None);
        assert_eq!(resolve_preset("intercity@x"), None);
    }

    #[test]
    fn a_preset_is_found_by_its_id() {
        for p in Preset::ALL {
            assert_eq!(Preset::from_id(p.id()), Some(p));
        }
        assert_eq!(Preset::from_id("tgv"), None);
    }
}
