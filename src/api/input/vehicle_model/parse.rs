//! Parsing a vehicle, its speed and its excitation into domain types (shared by
//! `POST /force-density/predict` and the `model` vehicles of `POST /tvi`), and the site's rail
//! receptance table through the cache.

use crate::domain::readable::Readable;

use crate::domain::interaction::{InteractionError, SPEED_RANGE_M_S, check_excitation};
use crate::domain::profile::profile_bands;
use crate::domain::unevenness::{
    TRACK_PRESETS, Unevenness, UnevennessError, WHEEL_PRESETS, track_preset, wheel_preset,
    wheel_preset_selector,
};
use crate::domain::vehicle::presets::{Preset, all_presets, resolve_preset};
use crate::domain::vehicle::{
    Layout, STANDARD_GRAVITY_M_S2, VehicleError, VehicleModel, VehicleParameters,
};

use crate::api::input::parser::Parser;
use crate::api::input::vehicle_model::dto::{
    ExcitationInput, ExcitationUsed, UnevennessInput, VehicleInput, VehicleModelUsed,
    VehicleParametersOut,
};

/// A train over unevenness in domain terms, with its echo.
#[derive(Clone, Debug)]
pub struct ParsedVehicleModel {
    pub vehicle: VehicleParameters,
    pub speed_m_s: f64,
    pub unevenness: Unevenness,
    /// Where the request gave the unevenness, for errors found later.
    pub unevenness_pointer: String,
    pub used: VehicleModelUsed,
}

/// The fields of `VehicleInput` that do not enter a model or layout, by name.
fn not_entering(model: VehicleModel, layout: Layout) -> Vec<&'static str> {
    // A wheelset model has only its unsprung mass (and the static load, given separately).
    const ONLY_SPRUNG: [&str; 8] = [
        "body_mass_kg",
        "body_pitch_inertia_kg_m2",
        "bogie_mass_kg",
        "bogie_pitch_inertia_kg_m2",
        "primary_stiffness_n_m",
        "primary_damping_n_s_m",
        "secondary_stiffness_n_m",
        "secondary_damping_n_s_m",
    ];
    let mut refused: Vec<&'static str> = match model {
        VehicleModel::Wheelset => ONLY_SPRUNG.to_vec(),
        VehicleModel::PerAxle3Dof => vec!["body_pitch_inertia_kg_m2", "bogie_pitch_inertia_kg_m2"],
        VehicleModel::Full10Dof => Vec::new(),
    };
    if layout == Layout::Articulated {
        refused.push("bogie_centre_distance_m");
    }
    refused
}

/// The preset and model named at `pointer`, defaults filled in.
fn preset_and_model(
    parser: &mut Parser,
    given: &VehicleInput,
    pointer: &str,
) -> Option<(String, VehicleParameters)> {
    let preset_id = given.preset.as_deref().unwrap_or(Preset::Intercity.id());
    let Some(definition) = resolve_preset(preset_id) else {
        let known: Vec<String> = Preset::ALL
            .iter()
            .map(|p| p.id().to_string())
            .chain(all_presets().iter().map(|d| d.selector()))
            .collect();
        parser.error(
            format!("{pointer}/preset"),
            format!(
                "unknown vehicle preset \"{preset_id}\"; known: {}",
                known.join(", ")
            ),
        );
        return None;
    };
    // The echo names the version used, so that a later default cannot change what it means.
    let which = definition.selector();
    let mut p = definition.parameters;
    if let Some(name) = &given.model {
        match VehicleModel::from_name(name) {
            Some(model) => p.model = model,
            None => {
                let known: Vec<&str> = VehicleModel::ALL.iter().map(|m| m.name()).collect();
                parser.error(
                    format!("{pointer}/model"),
                    format!(
                        "unknown vehicle model \"{name}\"; known: {}",
                        known.join(", ")
                    ),
                );
                return None;
            }
        }
    }
    Some((which, p))
}

/// Each parameter a request may override: its name, the value given, and where it goes.
fn overrides<'p>(
    given: &VehicleInput,
    p: &'p mut VehicleParameters,
) -> [(&'static str, Option<f64>, &'p mut f64); 14] {
    [
        ("body_mass_kg", given.body_mass_kg, &mut p.body_mass_kg),
        (
            "body_pitch_inertia_kg_m2",
            given.body_pitch_inertia_kg_m2,
            &mut p.body_pitch_inertia_kg_m2,
        ),
        ("bogie_mass_kg", given.bogie_mass_kg, &mut p.bogie_mass_kg),
        (
            "bogie_pitch_inertia_kg_m2",
            given.bogie_pitch_inertia_kg_m2,
            &mut p.bogie_pitch_inertia_kg_m2,
        ),
        (
            "wheelset_mass_kg",
            given.wheelset_mass_kg,
            &mut p.wheelset_mass_kg,
        ),
        (
            "primary_stiffness_n_m",
            given.primary_stiffness_n_m,
            &mut p.primary_stiffness_n_m,
        ),
        (
            "primary_damping_n_s_m",
            given.primary_damping_n_s_m,
            &mut p.primary_damping_n_s_m,
        ),
        (
            "secondary_stiffness_n_m",
            given.secondary_stiffness_n_m,
            &mut p.secondary_stiffness_n_m,
        ),
        (
            "secondary_damping_n_s_m",
            given.secondary_damping_n_s_m,
            &mut p.secondary_damping_n_s_m,
        ),
        (
            "bogie_centre_distance_m",
            given.bogie_centre_distance_m,
            &mut p.bogie_centre_distance_m,
        ),
        (
            "axle_spacing_m",
            given.axle_spacing_m,
            &mut p.axle_spacing_m,
        ),
        (
            "vehicle_length_m",
            given.vehicle_length_m,
            &mut p.vehicle_length_m,
        ),
        (
            "static_axle_load_n",
            given.static_axle_load_n,
            &mut p.static_axle_load_n,
        ),
        (
            "hertz_constant_m_n_2_3",
            given.hertz_constant_m_n_2_3,
            &mut p.hertz_constant_m_n_2_3,
        ),
    ]
}

/// The vehicle at `pointer`: the preset, the model, every override. Unless given, the static
/// axle load follows the masses: the preset's load plus g times the change of the mass each axle
/// carries.
fn vehicle(
    parser: &mut Parser,
    given: &VehicleInput,
    pointer: &str,
) -> Option<(String, VehicleParameters)> {
    let (which, mut p) = preset_and_model(parser, given, pointer)?;
    let preset_carried_kg = p.carried_mass_per_axle_kg();
    let refused = not_entering(p.model, p.layout);
    let (model, layout) = (p.model, p.layout);
    let before = parser.error_count();
    for (name, value, slot) in overrides(given, &mut p) {
        let Some(value) = value else { continue };
        if refused.contains(&name) {
            parser.error(
                format!("{pointer}/{name}"),
                format!(
                    "does not enter a {} model of a vehicle with layout {}",
                    model.name(),
                    layout.name()
                ),
            );
        } else {
            *slot = value;
        }
    }
    if parser.error_count() > before {
        return None;
    }
    if given.static_axle_load_n.is_none() {
        p.static_axle_load_n +=
            STANDARD_GRAVITY_M_S2 * (p.carried_mass_per_axle_kg() - preset_carried_kg);
    }
    match p.validate() {
        Ok(()) => Some((which, p)),
        Err(error) => {
            let parameter = match &error {
                VehicleError::OutOfRange { parameter, .. } => *parameter,
                VehicleError::Geometry { parameter, .. } => *parameter,
            };
            parser.error(format!("{pointer}/{parameter}"), error.to_string());
            None
        }
    }
}

/// How a spectrum is made from (wavelength, value) pairs.
type SpectrumBuilder = fn(&[(f64, f64)]) -> Result<Unevenness, UnevennessError>;

/// A caller's unevenness spectrum, with its errors pointing at the entry.
fn spectrum(
    parser: &mut Parser,
    given: &crate::api::input::vehicle_model::dto::WavelengthSpectrum,
    pointer: &str,
) -> Option<Unevenness> {
    let wavelengths = &given.wavelengths_m;
    let (values, field, built): (&Vec<f64>, &str, SpectrumBuilder) =
        match (&given.levels_db, &given.psd_m3) {
            (Some(levels), None) => (levels, "levels_db", Unevenness::from_wavelength_band_levels),
            (None, Some(psd)) => (psd, "psd_m3", Unevenness::from_psd_table),
            _ => {
                parser.error(pointer, "give exactly one of levels_db and psd_m3");
                return None;
            }
        };
    if values.len() != wavelengths.len() {
        parser.error(
            format!("{pointer}/{field}"),
            format!(
                "{} values for {} wavelengths",
                values.len(),
                wavelengths.len()
            ),
        );
        return None;
    }
    let points: Vec<(f64, f64)> = wavelengths
        .iter()
        .copied()
        .zip(values.iter().copied())
        .collect();
    match built(&points) {
        Ok(spectrum) => Some(spectrum),
        Err(error) => {
            let at = match &error {
                UnevennessError::TooFewPoints { .. } => format!("{pointer}/wavelengths_m"),
                UnevennessError::Level { index, .. } | UnevennessError::Psd { index, .. } => {
                    format!("{pointer}/{field}/{index}")
                }
                UnevennessError::Wavelength { index, .. }
                | UnevennessError::Duplicate { index, .. }
                | UnevennessError::Spacing { index, .. } => {
                    format!("{pointer}/wavelengths_m/{index}")
                }
            };
            parser.error(at, error.to_string());
            None
        }
    }
}

/// Track unevenness and wheel roughness at `pointer`, combined; with their names for the echo.
fn excitation(parser: &mut Parser, given: &ExcitationInput, pointer: &str) -> Option<Excitation> {
    let track_pointer = format!("{pointer}/track");
    let track = match &given.track {
        None => Some((
            "ballasted-normal".to_string(),
            track_preset("ballasted-normal").expect("preset"),
        )),
        Some(UnevennessInput::Preset(id)) => match track_preset(id) {
            Some(u) => Some((id.clone(), u)),
            None => {
                parser.error(
                    &track_pointer,
                    format!(
                        "unknown track unevenness \"{id}\"; known: {}",
                        TRACK_PRESETS.join(", ")
                    ),
                );
                None
            }
        },
        Some(UnevennessInput::Spectrum(s)) => {
            spectrum(parser, s, &track_pointer).map(|u| ("custom".to_string(), u))
        }
    };
    let wheel_pointer = format!("{pointer}/wheel_roughness");
    let wheel = match &given.wheel_roughness {
        None => Some(("none".to_string(), None)),
        Some(UnevennessInput::Preset(id)) if id == "none" => Some(("none".to_string(), None)),
        Some(UnevennessInput::Preset(id)) => match wheel_preset(id) {
            // The echo names the version, as a vehicle preset's does.
            Some(u) => Some((wheel_preset_selector(id).to_string(), Some(u))),
            None => {
                parser.error(
                    &wheel_pointer,
                    format!(
                        "unknown wheel roughness \"{id}\"; known: none, {}, high@2",
                        WHEEL_PRESETS.join(", ")
                    ),
                );
                None
            }
        },
        Some(UnevennessInput::Spectrum(s)) => {
            spectrum(parser, s, &wheel_pointer).map(|u| ("custom".to_string(), Some(u)))
        }
    };
    let ((track_name, track), (wheel_name, wheel)) = (track?, wheel?);
    let wheel_range = wheel.as_ref().map(Unevenness::wavelength_range_m);
    let combined = match wheel {
        None => track,
        Some(wheel) => track.with_added_where_defined(&wheel),
    };
    Some(Excitation {
        combined,
        track_name,
        wheel_name,
        wheel_range,
    })
}

/// The combined spectrum, what it was made of, and the wheel roughness's own range.
struct Excitation {
    combined: Unevenness,
    track_name: String,
    wheel_name: String,
    wheel_range: Option<(f64, f64)>,
}

/// The full parameter echo of a vehicle.
/// `preset` is the selector the parameters started from, with its version (`intercity@2`).
pub(crate) fn vehicle_echo(preset: &str, p: &VehicleParameters) -> VehicleParametersOut {
    VehicleParametersOut {
        preset: preset.to_string(),
        model: p.model.name().to_string(),
        layout: p.layout.name().to_string(),
        body_mass_kg: p.body_mass_kg,
        body_pitch_inertia_kg_m2: p.body_pitch_inertia_kg_m2,
        bogie_mass_kg: p.bogie_mass_kg,
        bogie_pitch_inertia_kg_m2: p.bogie_pitch_inertia_kg_m2,
        wheelset_mass_kg: p.wheelset_mass_kg,
        primary_stiffness_n_m: p.primary_stiffness_n_m,
        primary_damping_n_s_m: p.primary_damping_n_s_m,
        secondary_stiffness_n_m: p.secondary_stiffness_n_m,
        secondary_damping_n_s_m: p.secondary_damping_n_s_m,
        bogie_centre_distance_m: (p.layout == Layout::Bogies).then_some(p.bogie_centre_distance_m),
        axle_spacing_m: p.axle_spacing_m,
        vehicle_length_m: p.vehicle_length_m,
        static_axle_load_n: p.static_axle_load_n,
        hertz_constant_m_n_2_3: p.hertz_constant_m_n_2_3,
        axle_positions_m: p.axle_positions_m(),
        axles_per_metre: p.axles_per_metre(),
        contact_stiffness_n_m: p.contact_stiffness_n_m(),
    }
}

/// A vehicle, its speed and its excitation; `base` is the pointer of the object holding them.
pub fn vehicle_model(
    parser: &mut Parser,
    given_vehicle: &VehicleInput,
    speed_km_h: f64,
    given_excitation: &ExcitationInput,
    base: &str,
) -> Option<ParsedVehicleModel> {
    let parsed_vehicle = vehicle(parser, given_vehicle, &format!("{base}/vehicle"));
    let speed_m_s = speed_km_h / 3.6;
    let speed_ok =
        speed_m_s.is_finite() && (SPEED_RANGE_M_S.0..=SPEED_RANGE_M_S.1).contains(&speed_m_s);
    if !speed_ok {
        parser.error(
            format!("{base}/speed_km_h"),
            format!(
                "must lie between 5 and 400 km/h, got {}",
                Readable(speed_km_h)
            ),
        );
    }
    let unevenness_pointer = format!("{base}/unevenness");
    let excitation = excitation(parser, given_excitation, &unevenness_pointer);
    let ((which, vehicle), excitation) = (parsed_vehicle?, excitation?);
    if !speed_ok {
        return None;
    }
    let Excitation {
        combined: unevenness,
        track_name,
        wheel_name,
        wheel_range,
    } = excitation;
    // A wheel roughness that reaches none of the wavelengths the bands read would be ignored
    // silently (given in the wrong unit, say): refuse it.
    let bands = profile_bands();
    let (first, last) = (bands[0], bands[bands.len() - 1]);
    let (read_shortest, read_longest) = (
        speed_m_s / last.upper_edge_hz(),
        speed_m_s / first.lower_edge_hz(),
    );
    if let Some((shortest, longest)) = wheel_range
        && (longest <= read_shortest || shortest >= read_longest)
    {
        parser.error(
            format!("{unevenness_pointer}/wheel_roughness"),
            format!(
                "covers {shortest:.4}–{longest:.4} m, none of the wavelengths \
                 {read_shortest:.3}–{read_longest:.1} m the bands 1–250 Hz read at {speed_km_h} km/h"
            ),
        );
        return None;
    }
    // Every band of the profiles must be excited: list the ones the track's spectrum (whose range
    // the combined one keeps) cannot reach.
    if let Err(InteractionError::UnevennessMissing { missing, covered_m }) =
        check_excitation(&bands, speed_m_s, &unevenness)
    {
        for (band, shortest, longest) in missing {
            parser.error(
                format!("{unevenness_pointer}/track"),
                format!(
                    "the {band} band needs unevenness wavelengths of {shortest:.3}–{longest:.3} m at \
                     {speed_km_h} km/h; the combined spectrum covers {:.4}–{:.2} m",
                    covered_m.0, covered_m.1
                ),
            );
        }
        return None;
    }
    let (shortest, longest) = unevenness.wavelength_range_m();
    Some(ParsedVehicleModel {
        used: VehicleModelUsed {
            vehicle: vehicle_echo(&which, &vehicle),
            speed_km_h,
            unevenness: ExcitationUsed {
                track: track_name,
                wheel_roughness: wheel_name,
                description: unevenness.description().to_string(),
                wavelength_range_m: [shortest, longest],
            },
        },
        vehicle,
        speed_m_s,
        unevenness,
        unevenness_pointer,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::api::input::vehicle_model::dto::WavelengthSpectrum;
    use crate::domain::vehicle::presets::preset;

    /// The model parsed at `/m`, or the pointer of each error found.
    fn parsed(
        vehicle: &VehicleInput,
        speed_km_h: f64,
        excitation: &ExcitationInput,
    ) -> Result<ParsedVehicleModel, Vec<String>> {
        let mut parser = Parser::default();
        let result = vehicle_model(&mut parser, vehicle, speed_km_h, excitation, "/m");
        match parser.finish(result) {
            Ok(model) => Ok(model),
            Err(error) => Err(error.field_pointers()),
        }
    }

    /// The vehicle an echo describes, every parameter given.
    fn input_of(echo: &VehicleParametersOut) -> VehicleInput {
        VehicleInput {
            preset: Some(echo.preset.clone()),
            model: Some(echo.model.clone()),
            body_mass_kg: Some(echo.body_mass_kg),
            body_pitch_inertia_kg_m2: Some(echo.body_pitch_inertia_kg_m2),
            bogie_mass_kg: Some(echo.bogie_mass_kg),
            bogie_pitch_inertia_kg_m2: Some(echo.bogie_pitch_inertia_kg_m2),
            wheelset_mass_kg: Some(echo.wheelset_mass_kg),
            primary_stiffness_n_m: Some(echo.primary_stiffness_n_m),
            primary_damping_n_s_m: Some(echo.primary_damping_n_s_m),
            secondary_stiffness_n_m: Some(echo.secondary_stiffness_n_m),
            secondary_damping_n_s_m: Some(echo.secondary_damping_n_s_m),
            bogie_centre_distance_m: echo.bogie_centre_distance_m,
            axle_spacing_m: Some(echo.axle_spacing_m),
            vehicle_length_m: Some(echo.vehicle_length_m),
            static_axle_load_n: Some(echo.static_axle_load_n),
            hertz_constant_m_n_2_3: Some(echo.hertz_constant_m_n_2_3),
        }
    }

    #[test]
    fn an_empty_vehicle_is_the_latest_intercity_preset_on_normal_ballasted_track() {
        // Paper T1 (preset `intercity`, version 2) with every parameter of the preset, over the
        // `ballasted-normal` unevenness with no wheel roughness; the echo names the version.
        let model = parsed(&VehicleInput::default(), 100.0, &ExcitationInput::default())
            .expect("the defaults are valid");
        let intercity = preset(Preset::Intercity);
        assert_eq!(model.vehicle, intercity.parameters);
        assert_eq!(model.used.vehicle.preset, "intercity@2");
        assert_eq!(
            model.used.vehicle,
            vehicle_echo("intercity@2", &intercity.parameters)
        );
        assert_eq!(model.speed_m_s, 100.0 / 3.6);
        assert_eq!(model.used.unevenness.track, "ballasted-normal");
        assert_eq!(model.used.unevenness.wheel_roughness, "none");
        assert_eq!(model.unevenness_pointer, "/m/unevenness");
    }

    #[test]
    fn a_heavier_body_adds_g_times_each_axles_share_to_its_static_load() {
        // A bogie vehicle carries its body on four axles: 4000 kg more body is 1000 kg more per
        // axle, g · 1000 kg = 9806.65 N more static axle load, unless the load is given.
        let intercity = preset(Preset::Intercity).parameters;
        let heavier = VehicleInput {
            body_mass_kg: Some(intercity.body_mass_kg + 4000.0),
            ..VehicleInput::default()
        };
        let model = parsed(&heavier, 100.0, &ExcitationInput::default()).expect("valid");
        let added = model.vehicle.static_axle_load_n - intercity.static_axle_load_n;
        assert!(
            (added - STANDARD_GRAVITY_M_S2 * 1000.0).abs() < 1e-6,
            "{added}"
        );
        let given = VehicleInput {
            static_axle_load_n: Some(120e3),
            ..heavier
        };
        let model = parsed(&given, 100.0, &ExcitationInput::default()).expect("valid");
        assert_eq!(model.vehicle.static_axle_load_n, 120e3);
    }

    #[test]
    fn every_error_of_a_model_vehicle_is_found_at_its_pointer() {
        // One parse finds them all: a wheelset lighter than 200 kg, a speed above 400 km/h, an
        // unknown track unevenness, and a wheel spectrum with fewer values than wavelengths.
        let vehicle = VehicleInput {
            wheelset_mass_kg: Some(50.0),
            ..VehicleInput::default()
        };
        let excitation = ExcitationInput {
            track: Some(UnevennessInput::Preset("cobbles".into())),
            wheel_roughness: Some(UnevennessInput::Spectrum(WavelengthSpectrum {
                wavelengths_m: vec![0.5, 0.4, 0.315],
                levels_db: Some(vec![10.0, 9.0]),
                psd_m3: None,
            })),
        };
        let found = parsed(&vehicle, 500.0, &excitation).expect_err("refused");
        assert_eq!(
            found,
            [
                "/m/vehicle/wheelset_mass_kg",
                "/m/speed_km_h",
                "/m/unevenness/track",
                "/m/unevenness/wheel_roughness/levels_db",
            ]
        );
        // Beyond 5–400 km/h, or no number, only the speed is wrong.
        for speed_km_h in [4.9, 400.1, f64::NAN] {
            let found = parsed(
                &VehicleInput::default(),
                speed_km_h,
                &ExcitationInput::default(),
            );
            assert_eq!(
                found.expect_err("refused"),
                ["/m/speed_km_h"],
                "{speed_km_h}"
            );
        }
    }

    #[test]
    fn parameters_that_do_not_enter_the_model_are_refused_at_their_pointers() {
        // A wheelset model has no suspension and no body (1 DOF per axle); an articulated
        // vehicle has no bogie centre distance; an unknown preset or model is said where named.
        let wheelset = VehicleInput {
            model: Some("wheelset".into()),
            secondary_stiffness_n_m: Some(1e6),
            body_mass_kg: Some(40e3),
            wheelset_mass_kg: Some(1500.0),
            ..VehicleInput::default()
        };
        let found = parsed(&wheelset, 100.0, &ExcitationInput::default()).expect_err("refused");
        assert_eq!(
            found,
            [
                "/m/vehicle/body_mass_kg",
                "/m/vehicle/secondary_stiffness_n_m"
            ]
        );
        let articulated = VehicleInput {
            preset: Some("intercity-articulated".into()),
            bogie_centre_distance_m: Some(19.0),
            ..VehicleInput::default()
        };
        let found = parsed(&articulated, 100.0, &ExcitationInput::default());
        assert_eq!(
            found.expect_err("refused"),
            ["/m/vehicle/bogie_centre_distance_m"]
        );
        for (vehicle, pointer) in [
            (
                VehicleInput {
                    preset: Some("tgv".into()),
                    ..VehicleInput::default()
                },
                "/m/vehicle/preset",
            ),
            (
                VehicleInput {
                    model: Some("2-dof".into()),
                    ..VehicleInput::default()
                },
                "/m/vehicle/model",
            ),
        ] {
            let found = parsed(&vehicle, 100.0, &ExcitationInput::default());
            assert_eq!(found.expect_err("refused"), [pointer]);
        }
    }

    #[test]
    fn the_echo_of_a_model_vehicle_is_parsed_to_the_same_model() {
        // A fixed point: the echo names the preset's version and every parameter, so giving it
        // back changes nothing (an overridden intercity with wheel roughness, and the freight
        // wagon with disc-braked wheels).
        let cases = [
            (
                VehicleInput {
                    wheelset_mass_kg: Some(1800.0),
                    primary_stiffness_n_m: Some(2e6),
                    ..VehicleInput::default()
                },
                160.0,
                ExcitationInput {
                    track: None,
                    wheel_roughness: Some(UnevennessInput::Preset("high".into())),
                },
            ),
            (
                VehicleInput {
                    preset: Some("freight".into()),
                    ..VehicleInput::default()
                },
                100.0,
                ExcitationInput {
                    track: None,
                    wheel_roughness: Some(UnevennessInput::Preset("disc-braked".into())),
                },
            ),
        ];
        for (vehicle, speed_km_h, excitation) in cases {
            let first = parsed(&vehicle, speed_km_h, &excitation).expect("valid");
            let again = ExcitationInput {
                track: Some(UnevennessInput::Preset(first.used.unevenness.track.clone())),
                wheel_roughness: Some(UnevennessInput::Preset(
                    first.used.unevenness.wheel_roughness.clone(),
                )),
            };
            let second = parsed(
                &input_of(&first.used.vehicle),
                first.used.speed_km_h,
                &again,
            )
            .expect("its echo is valid");
            assert_eq!(second.used, first.used);
            assert_eq!(second.vehicle, first.vehicle);
            assert_eq!(second.unevenness, first.unevenness);
        }
    }
}
