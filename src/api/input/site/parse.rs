//! Parsing a site (track, ground, coupling, band averaging, building) into the domain's types,
//! and echoing it back with every default filled in.

use crate::domain::readable::Readable;

use crate::domain::building::BuildingTerms;
use crate::domain::ground::{HalfSpace, Layer, LayeredGround, MAX_LAYERS};
use crate::domain::profile::{DEFAULT_WM_CONVENTION, SiteModel};
use crate::domain::track::{BallastedTrack, Rail, SlabTrack, Track};
use crate::domain::track_ground::{BandAveraging, Site, StripCoupling};
use crate::domain::weighting::WmConvention;

use crate::api::input::building::building_terms;
use crate::api::input::parser::Parser;
use crate::api::input::site::dto::WmConventionInput;
use crate::api::input::site::dto::{
    BandAveragingInput, CouplingInput, GroundInput, Material, SiteInput, TrackInput, TrackType,
};
use crate::api::input::site::echo::site_echo;
use crate::api::input::site::echo::wm_convention_echo;

// Bounds that keep a model request physical and its cost within seconds.

/// From very soft clay or peat to rock. The grids' cost grows as 1/c_s,min.
const S_WAVE_RANGE_M_S: (f64, f64) = (50.0, 2000.0);
const P_WAVE_MAX_M_S: f64 = 10_000.0;
/// Saturated soils reach c_p/c_s ≈ 15; beyond 20 the stiffness matrices lose accuracy.
const MAX_P_TO_S_RATIO: f64 = 20.0;
const DENSITY_RANGE_KG_M3: (f64, f64) = (1000.0, 3000.0);
/// Below 0.01 the surface-wave poles get so sharp that the integrals need many times the nodes.
const DAMPING_RANGE: (f64, f64) = (0.01, 0.3);
const THICKNESS_RANGE_M: (f64, f64) = (0.5, 100.0);
/// Fastest over slowest S wave: the wavenumber grids span this ratio (soft soil over rock: ≈ 6).
const MAX_S_WAVE_CONTRAST: f64 = 6.0;
pub(crate) const DISTANCE_RANGE_M: (f64, f64) = (1.0, 100.0);

fn in_range(parser: &mut Parser, value: f64, (low, high): (f64, f64), pointer: &str, unit: &str) {
    if !(value.is_finite() && value >= low && value <= high) {
        parser.error(
            pointer,
            format!(
                "must lie between {low} and {high}{unit}, got {}",
                Readable(value)
            ),
        );
    }
}

/// A material at `pointer`, omitted fields from the medium soil (an omitted P-wave speed keeps
/// its ratio to the S-wave speed, 2).
fn material(parser: &mut Parser, given: Material, pointer: &str) -> Option<HalfSpace> {
    let medium = HalfSpace::medium_soil();
    let s = given.s_wave_m_s.unwrap_or(medium.s_wave_m_s());
    let p = given
        .p_wave_m_s
        .unwrap_or(s * medium.p_wave_m_s() / medium.s_wave_m_s());
    let rho = given.density_kg_m3.unwrap_or(medium.density_kg_m3());
    let damping = given.damping_ratio.unwrap_or(medium.damping_ratio());
    let before = parser.error_count();
    in_range(
        parser,
        s,
        S_WAVE_RANGE_M_S,
        &format!("{pointer}/s_wave_m_s"),
        " m/s",
    );
    in_range(
        parser,
        rho,
        DENSITY_RANGE_KG_M3,
        &format!("{pointer}/density_kg_m3"),
        " kg/m³",
    );
    in_range(
        parser,
        damping,
        DAMPING_RANGE,
        &format!("{pointer}/damping_ratio"),
        "",
    );
    if parser.error_count() == before && !(p <= P_WAVE_MAX_M_S && p <= MAX_P_TO_S_RATIO * s) {
        parser.error(
            format!("{pointer}/p_wave_m_s"),
            format!(
                "must not exceed {P_WAVE_MAX_M_S} m/s nor {MAX_P_TO_S_RATIO} times the S-wave speed, got {p}"
            ),
        );
    }
    if parser.error_count() > before {
        return None;
    }
    match HalfSpace::new(s, p, rho, damping) {
        Ok(soil) => Some(soil),
        Err(error) => {
            parser.error(format!("{pointer}/p_wave_m_s"), error.to_string());
            None
        }
    }
}

/// The ground at `pointer` (default: the medium soil); `ground_echo` names what was used.
pub fn ground(
    parser: &mut Parser,
    given: Option<&GroundInput>,
    pointer: &str,
) -> Option<LayeredGround> {
    let given = given.cloned().unwrap_or_default();
    let top_level = Material {
        s_wave_m_s: given.s_wave_m_s,
        p_wave_m_s: given.p_wave_m_s,
        density_kg_m3: given.density_kg_m3,
        damping_ratio: given.damping_ratio,
    };
    let layered = given.layers.is_some() || given.halfspace.is_some();
    if !layered {
        return material(parser, top_level, pointer).map(LayeredGround::homogeneous);
    }
    if top_level != Material::default() {
        parser.error(
            pointer,
            "give either the four material fields (a half-space) or layers and halfspace, not both",
        );
        return None;
    }
    let layers_in = given.layers.unwrap_or_default();
    if layers_in.is_empty() {
        parser.error(
            format!("{pointer}/layers"),
            "give at least one layer, or describe a half-space by the four material fields alone",
        );
        return None;
    }
    if layers_in.len() > MAX_LAYERS {
        parser.error(
            format!("{pointer}/layers"),
            format!("at most {MAX_LAYERS} layers, got {}", layers_in.len()),
        );
        return None;
    }
    let before = parser.error_count();
    let mut layers = Vec::new();
    for (i, layer) in layers_in.iter().enumerate() {
        let at = format!("{pointer}/layers/{i}");
        in_range(
            parser,
            layer.thickness_m,
            THICKNESS_RANGE_M,
            &format!("{at}/thickness_m"),
            " m",
        );
        let given = Material {
            s_wave_m_s: layer.s_wave_m_s,
            p_wave_m_s: layer.p_wave_m_s,
            density_kg_m3: layer.density_kg_m3,
            damping_ratio: layer.damping_ratio,
        };
        if let Some(soil) = material(parser, given, &at) {
            layers.push(Layer {
                thickness_m: layer.thickness_m,
                soil,
            });
        }
    }
    let halfspace = material(
        parser,
        given.halfspace.unwrap_or_default(),
        &format!("{pointer}/halfspace"),
    );
    let halfspace = halfspace?;
    if layers.len() != layers_in.len() || parser.error_count() > before {
        return None;
    }
    let ground = match LayeredGround::new(layers, halfspace) {
        Ok(ground) => ground,
        Err(error) => {
            parser.error(format!("{pointer}/layers"), error.to_string());
            return None;
        }
    };
    let contrast = ground.fastest_s_wave_m_s() / ground.slowest_s_wave_m_s();
    if contrast > MAX_S_WAVE_CONTRAST {
        // Point at the layer whose S-wave speed is farthest from the half-space's.
        let halfspace_s = ground.halfspace().s_wave_m_s();
        let distance = |l: &Layer| (l.soil.s_wave_m_s() / halfspace_s).ln().abs();
        let (culprit, _) = ground
            .layers()
            .iter()
            .enumerate()
            .max_by(|(_, a), (_, b)| distance(a).total_cmp(&distance(b)))
            .expect("a layered ground has layers");
        let culprit = format!("{pointer}/layers/{culprit}");
        parser.error(
            format!("{culprit}/s_wave_m_s"),
            format!(
                "the fastest S wave may be at most {MAX_S_WAVE_CONTRAST} times the slowest, got {contrast:.3}"
            ),
        );
        return None;
    }
    Some(ground)
}

/// The track at `pointer` (default: ballasted, Table 2); `track_echo` names every parameter used.
pub fn track(parser: &mut Parser, given: Option<&TrackInput>, pointer: &str) -> Option<Track> {
    let given = given.cloned().unwrap_or_default();
    let before = parser.error_count();
    let refuse = |parser: &mut Parser, fields: &[(&str, bool)], kind: &str| {
        for (name, present) in fields {
            if *present {
                parser.error(
                    format!("{pointer}/{name}"),
                    format!("does not apply to a {kind} track"),
                );
            }
        }
    };
    let track = match given.kind {
        TrackType::None => {
            refuse(parser, &rail_fields(&given), "none");
            refuse(parser, &ballasted_fields(&given), "none");
            refuse(parser, &slab_fields(&given), "none");
            Track::None
        }
        TrackType::Ballasted => {
            refuse(parser, &slab_fields(&given), "ballasted");
            Track::Ballasted(ballasted_with_defaults(&given))
        }
        TrackType::Slab => {
            refuse(parser, &ballasted_fields(&given), "slab");
            Track::Slab(slab_with_defaults(&given))
        }
    };
    if parser.error_count() > before {
        return None;
    }
    if let Err(error) = track.validate() {
        parser.error(format!("{pointer}/{}", error.parameter), error.to_string());
        return None;
    }
    Some(track)
}

/// The rail of Table 2 with what `given` overrides.
fn rail_with_defaults(given: &TrackInput) -> Rail {
    let table2 = Rail::table2();
    Rail {
        bending_stiffness_n_m2: given
            .rail_bending_stiffness_n_m2
            .unwrap_or(table2.bending_stiffness_n_m2),
        mass_kg_m: given.rail_mass_kg_m.unwrap_or(table2.mass_kg_m),
        loss_factor: given.rail_loss_factor.unwrap_or(table2.loss_factor),
    }
}

/// The ballasted track of Table 2 with what `given` overrides.
fn ballasted_with_defaults(given: &TrackInput) -> BallastedTrack {
    let d = BallastedTrack::table2();
    BallastedTrack {
        rail: rail_with_defaults(given),
        railpad_stiffness_n_m: given
            .railpad_stiffness_n_m
            .unwrap_or(d.railpad_stiffness_n_m),
        railpad_loss_factor: given.railpad_loss_factor.unwrap_or(d.railpad_loss_factor),
        sleeper_spacing_m: given.sleeper_spacing_m.unwrap_or(d.sleeper_spacing_m),
        sleeper_mass_kg: given.sleeper_mass_kg.unwrap_or(d.sleeper_mass_kg),
        ballast_mass_kg_m: given.ballast_mass_kg_m.unwrap_or(d.ballast_mass_kg_m),
        ballast_stiffness_n_m: given
            .ballast_stiffness_n_m
            .unwrap_or(d.ballast_stiffness_n_m),
        ballast_loss_factor: given.ballast_loss_factor.unwrap_or(d.ballast_loss_factor),
        ballast_bottom_width_m: given
            .ballast_bottom_width_m
            .unwrap_or(d.ballast_bottom_width_m),
        sleeper_length_m: given.sleeper_length_m.unwrap_or(d.sleeper_length_m),
        rail_seat_spacing_m: given.rail_seat_spacing_m.unwrap_or(d.rail_seat_spacing_m),
        ballast_height_m: given.ballast_height_m.unwrap_or(d.ballast_height_m),
        load_spread_slope: given.load_spread_slope.unwrap_or(d.load_spread_slope),
    }
}

/// The slab track of Table 2 with what `given` overrides.
fn slab_with_defaults(given: &TrackInput) -> SlabTrack {
    let d = SlabTrack::table2();
    SlabTrack {
        rail: rail_with_defaults(given),
        fastener_stiffness_n_m: given
            .fastener_stiffness_n_m
            .unwrap_or(d.fastener_stiffness_n_m),
        fastener_loss_factor: given.fastener_loss_factor.unwrap_or(d.fastener_loss_factor),
        fastener_spacing_m: given.fastener_spacing_m.unwrap_or(d.fastener_spacing_m),
        slab_mass_kg_m: given.slab_mass_kg_m.unwrap_or(d.slab_mass_kg_m),
        slab_width_m: given.slab_width_m.unwrap_or(d.slab_width_m),
        slab_bending_stiffness_n_m2: given
            .slab_bending_stiffness_n_m2
            .unwrap_or(d.slab_bending_stiffness_n_m2),
        slab_loss_factor: given.slab_loss_factor.unwrap_or(d.slab_loss_factor),
    }
}

/// The rail parameters, and whether each is given.
fn rail_fields(given: &TrackInput) -> [(&'static str, bool); 3] {
    [
        (
            "rail_bending_stiffness_n_m2",
            given.rail_bending_stiffness_n_m2.is_some(),
        ),
        ("rail_mass_kg_m", given.rail_mass_kg_m.is_some()),
        ("rail_loss_factor", given.rail_loss_factor.is_some()),
    ]
}

/// The parameters only a ballasted track has, and whether each is given.
fn ballasted_fields(given: &TrackInput) -> [(&'static str, bool); 12] {
    [
        (
            "railpad_stiffness_n_m",
            given.railpad_stiffness_n_m.is_some(),
        ),
        ("railpad_loss_factor", given.railpad_loss_factor.is_some()),
        ("sleeper_spacing_m", given.sleeper_spacing_m.is_some()),
        ("sleeper_mass_kg", given.sleeper_mass_kg.is_some()),
        ("ballast_mass_kg_m", given.ballast_mass_kg_m.is_some()),
        (
            "ballast_stiffness_n_m",
            given.ballast_stiffness_n_m.is_some(),
        ),
        ("ballast_loss_factor", given.ballast_loss_factor.is_some()),
        (
            "ballast_bottom_width_m",
            given.ballast_bottom_width_m.is_some(),
        ),
        ("sleeper_length_m", given.sleeper_length_m.is_some()),
        ("rail_seat_spacing_m", given.rail_seat_spacing_m.is_some()),
        ("ballast_height_m", given.ballast_height_m.is_some()),
        ("load_spread_slope", given.load_spread_slope.is_some()),
    ]
}

/// The parameters only a slab track has, and whether each is given.
fn slab_fields(given: &TrackInput) -> [(&'static str, bool); 7] {
    [
        (
            "fastener_stiffness_n_m",
            given.fastener_stiffness_n_m.is_some(),
        ),
        ("fastener_loss_factor", given.fastener_loss_factor.is_some()),
        ("fastener_spacing_m", given.fastener_spacing_m.is_some()),
        ("slab_mass_kg_m", given.slab_mass_kg_m.is_some()),
        ("slab_width_m", given.slab_width_m.is_some()),
        (
            "slab_bending_stiffness_n_m2",
            given.slab_bending_stiffness_n_m2.is_some(),
        ),
        ("slab_loss_factor", given.slab_loss_factor.is_some()),
    ]
}

/// The coupling at `pointer`: a given one is refused where it does not apply to the track
/// (`StripCoupling::applies_to`).
pub fn coupling(
    parser: &mut Parser,
    track: Option<&Track>,
    given: Option<CouplingInput>,
    pointer: &str,
) -> StripCoupling {
    let coupling = match given.unwrap_or_default() {
        CouplingInput::Average => StripCoupling::Average,
        CouplingInput::Centre => StripCoupling::Centre,
        CouplingInput::RigidStrip => StripCoupling::RigidStrip,
        CouplingInput::BallastSpread => StripCoupling::BallastSpread,
    };
    if let (Some(track), Some(_)) = (track, given)
        && let Err(why) = coupling.applies_to(track)
    {
        parser.error(pointer, why);
    }
    coupling
}

/// Band averaging at `pointer` (the prefix of `frequencies_per_band`).
pub fn averaging(
    parser: &mut Parser,
    kind: Option<BandAveragingInput>,
    frequencies_per_band: Option<usize>,
    pointer: &str,
) -> Option<BandAveraging> {
    match kind.unwrap_or_default() {
        BandAveragingInput::Centre => {
            if frequencies_per_band.is_some() {
                parser.error(
                    format!("{pointer}frequencies_per_band"),
                    "applies to energy averaging only",
                );
                return None;
            }
            Some(BandAveraging::Centre)
        }
        BandAveragingInput::Energy => {
            let n = frequencies_per_band.unwrap_or(BandAveraging::DEFAULT_FREQUENCIES_PER_BAND);
            if !(1..=BandAveraging::MAX_FREQUENCIES_PER_BAND).contains(&n) {
                parser.error(
                    format!("{pointer}frequencies_per_band"),
                    format!(
                        "must lie between 1 and {}, got {n}",
                        BandAveraging::MAX_FREQUENCIES_PER_BAND
                    ),
                );
                return None;
            }
            Some(BandAveraging::Energy {
                frequencies_per_band: n,
            })
        }
    }
}

/// A receiver distance from the track centre line at `pointer`.
pub(crate) fn receiver_distance(parser: &mut Parser, value: f64, pointer: &str) -> Option<f64> {
    let before = parser.error_count();
    in_range(parser, value, DISTANCE_RANGE_M, pointer, " m");
    (parser.error_count() == before).then_some(value)
}

/// Receiver distances at `pointer`: each in range and none listed twice.
pub(crate) fn receiver_distances(parser: &mut Parser, distances_m: &[f64], pointer: &str) {
    for (i, &d) in distances_m.iter().enumerate() {
        let at = format!("{pointer}/{i}");
        if receiver_distance(parser, d, &at).is_some() && distances_m[..i].contains(&d) {
            parser.error(at, format!("{d} m is listed twice"));
        }
    }
}

/// A parsed site profile request: the model, distance, building terms, and the echo.
pub struct ParsedSite {
    pub model: SiteModel,
    pub distance_m: f64,
    pub building: BuildingTerms,
    pub wm_convention: WmConvention,
    pub echo: SiteInput,
}

/// A `site` of `POST /tvi` at `pointer`.
pub fn site(parser: &mut Parser, given: &SiteInput, pointer: &str) -> Option<ParsedSite> {
    let track = track(parser, given.track.as_ref(), &format!("{pointer}/track"));
    let ground = ground(parser, given.ground.as_ref(), &format!("{pointer}/ground"));
    let distance = receiver_distance(
        parser,
        given.distance_m.unwrap_or(16.0),
        &format!("{pointer}/distance_m"),
    );
    let averaging = averaging(
        parser,
        given.band_averaging,
        given.frequencies_per_band,
        &format!("{pointer}/"),
    );
    let building = match &given.building {
        None => Some(BuildingTerms::NominalGroundFloor),
        Some(building) => building_terms(parser, building, &format!("{pointer}/building")),
    };
    let coupling = coupling(
        parser,
        track.as_ref(),
        given.coupling,
        &format!("{pointer}/coupling"),
    );
    let model = SiteModel {
        site: Site {
            track: track?,
            ground: ground?,
            coupling,
        },
        averaging: averaging?,
    };
    let distance_m = distance?;
    let wm_convention = wm_convention(given.vibration_weighting);
    let echo = SiteInput {
        building: given.building.clone(),
        ..site_echo(&model, distance_m)
    };
    Some(ParsedSite {
        model,
        distance_m,
        building: building?,
        wm_convention,
        echo,
    })
}

impl ParsedSite {
    /// The echo of the site as a profile of its own (`site` in `POST /tvi`): the site with its
    /// W_m convention, which is also what identical site profiles are recognised by. Elsewhere
    /// (levels, studies, force densities) the convention is not the site's and `echo` has none.
    pub(crate) fn profile_echo(&self) -> SiteInput {
        SiteInput {
            vibration_weighting: Some(wm_convention_echo(self.wm_convention)),
            ..self.echo.clone()
        }
    }
}

/// The W_m convention a caller picked, else the default of site profiles and `POST /levels`.
pub(crate) fn wm_convention(given: Option<WmConventionInput>) -> WmConvention {
    match given {
        None => DEFAULT_WM_CONVENTION,
        Some(WmConventionInput::WmCurve) => WmConvention::Curve,
        Some(WmConventionInput::WmVelocity) => WmConvention::VelocityForm,
    }
}

#[cfg(test)]
mod tests {
    use serde_json::{Value, json};

    use super::*;

    /// The site parsed at `/site`, or the pointer of each error found.
    fn parsed(body: Value) -> Result<ParsedSite, Vec<String>> {
        let given: SiteInput = serde_json::from_value(body).expect("a site's shape");
        let mut parser = Parser::default();
        let result = site(&mut parser, &given, "/site");
        match parser.finish(result) {
            Ok(site) => Ok(site),
            Err(error) => Err(error.field_pointers()),
        }
    }

    #[test]
    fn an_empty_site_is_the_papers_nominal_site() {
        // Paper Table 2's ballasted track on its medium soil (C_s 200 m/s, C_p 400 m/s,
        // 1800 kg/m³, damping 0.025), the receiver at 16 m, the nominal building: every default
        // is said in the echo, which is what identical sites are recognised by.
        let site = parsed(json!({})).expect("the defaults are valid");
        assert_eq!(site.distance_m, 16.0);
        assert_eq!(site.building, BuildingTerms::NominalGroundFloor);
        assert_eq!(site.wm_convention, DEFAULT_WM_CONVENTION);
        let echo = serde_json::to_value(&site.echo).unwrap();
        assert_eq!(
            echo["ground"],
            json!({"s_wave_m_s": 200.0, "p_wave_m_s": 400.0, "density_kg_m3": 1800.0,
                   "damping_ratio": 0.025})
        );
        assert_eq!(echo["track"]["type"], "ballasted");
        assert_eq!(echo["track"]["railpad_stiffness_n_m"], 150e6);
        assert_eq!(echo["track"]["sleeper_spacing_m"], 0.6);
        assert_eq!(echo["coupling"], "rigid_strip");
        assert_eq!(echo["band_averaging"], "energy");
        assert_eq!(echo["frequencies_per_band"], 5);
        assert_eq!(echo["distance_m"], 16.0);
    }

    #[test]
    fn the_echo_of_a_site_is_parsed_to_the_same_site() {
        // A fixed point: the echo names every parameter, so parsing it again changes nothing
        // (slab track on soft soil, another distance and averaging).
        let given = json!({"track": {"type": "slab"}, "ground": {"s_wave_m_s": 100, "p_wave_m_s": 200},
                           "distance_m": 32, "band_averaging": "energy", "frequencies_per_band": 3});
        let first = parsed(given).expect("valid");
        let echo = serde_json::to_value(&first.echo).unwrap();
        let second = parsed(echo.clone()).expect("its echo is valid");
        assert_eq!(serde_json::to_value(&second.echo).unwrap(), echo);
        assert_eq!(second.distance_m, 32.0);
    }

    #[test]
    fn every_error_of_a_site_is_found_at_its_pointer() {
        // One parse finds them all: a receiver closer than 1 m, an S-wave speed below 50 m/s, a
        // damping ratio above 0.3, no frequency per band.
        let errors = parsed(json!({"distance_m": 0.5,
                                    "ground": {"s_wave_m_s": 20, "damping_ratio": 0.9},
                                    "frequencies_per_band": 0}))
        .err()
        .expect("refused");
        let pointers: Vec<&str> = errors.iter().map(String::as_str).collect();
        for pointer in [
            "/site/distance_m",
            "/site/ground/s_wave_m_s",
            "/site/ground/damping_ratio",
            "/site/frequencies_per_band",
        ] {
            assert!(pointers.contains(&pointer), "{pointer} not in {pointers:?}");
        }
    }
}
