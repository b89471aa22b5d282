//! `POST /ground/identify` parsed into a domain problem, every offending field at its pointer.

use serde::Serialize;

use crate::domain::bands::Band;
use crate::domain::ground_identification::{
    Bounds, DEFAULT_PHASE_VELOCITY_STD, DEFAULT_STD_DB, Fixed, GroundModel, MeasuredBand,
    MeasuredLine, MeasuredPhaseVelocity, Parameterisation, Problem, ProblemError, check,
};
use crate::domain::reference::LineTransferMobility;
use crate::domain::track_ground::BandAveraging;

use crate::api::http::problem::ApiError;
use crate::api::input::ground_identification::dto::{
    BoundsInput, DispersionCurve, FixedInput, GroundModelInput, IdentifyParametersUsed,
    IdentifyRequest, MeasuredMobility,
};
use crate::api::input::parser::Parser;
use crate::api::input::site::echo;
use crate::api::input::site::parse as site;

/// Most measured distances, and most asked ones.
pub(crate) const MAX_DISTANCES: usize = 10;
/// Most layers a layered model fits: each adds two parameters and a basin.
pub(crate) const MAX_FITTED_LAYERS: usize = 3;
/// The highest band a measurement may have: the track–ground model's range for TM_L.
const HIGHEST_BAND_HZ: f64 = 250.0;
/// Most points of a dispersion curve.
pub(crate) const MAX_DISPERSION_POINTS: usize = 60;
/// A dispersion curve's frequencies, Hz: the range of the TM_L.
const DISPERSION_HZ: [f64; 2] = [1.0, 250.0];
/// Phase velocities a soil's Rayleigh waves take, m/s: from peat and soft clay (about 30) to
/// rock near the surface (about 2500).
const PHASE_VELOCITY_M_S: [f64; 2] = [20.0, 3000.0];

/// A request in domain terms, with what identifies it in the cache.
pub struct ParsedIdentify {
    pub problem: Problem,
    pub used: IdentifyParametersUsed,
    pub cache_key: String,
}

/// One measured band as the cache key holds it: nominal Hz, dB re 1 (m/s)/(N/√m), σ in dB.
type KeyBand = (f64, f64, f64);

/// The measurements as the cache tells identical requests apart.
#[derive(Serialize)]
struct CacheKey<'a> {
    used: &'a IdentifyParametersUsed,
    measurements: Vec<(f64, Vec<KeyBand>)>,
    /// Frequency, phase velocity and σ of each point of the dispersion curve.
    dispersion: Vec<(f64, f64, f64)>,
}

/// Where the parts of an identification were given: the body of `POST /ground/identify`, or a
/// site of another request, whose TM_L and fit options sit under fields of their own.
#[derive(Clone, Debug)]
pub(crate) struct IdentifyPointers {
    /// The site: its `track` and `coupling`.
    pub site: String,
    /// The measured TM_L list.
    pub measurements: String,
    /// The dispersion curve.
    pub dispersion: String,
    /// The object holding `model`, `fixed` and `bounds`.
    pub options: String,
}

impl IdentifyPointers {
    fn body() -> Self {
        Self {
            site: String::new(),
            measurements: "/measurements".into(),
            dispersion: "/rayleigh_dispersion".into(),
            options: String::new(),
        }
    }
}

/// Parses the identification given at `at`.
pub(crate) fn identify_request(
    parser: &mut Parser,
    request: &IdentifyRequest,
    at: &IdentifyPointers,
) -> Option<ParsedIdentify> {
    let prefix = at.site.as_str();
    let options = at.options.as_str();
    let track = site::track(parser, request.track.as_ref(), &format!("{prefix}/track"));
    let coupling = site::coupling(
        parser,
        track.as_ref(),
        request.coupling,
        &format!("{prefix}/coupling"),
    );
    let measurements = measurements(parser, &request.measurements, &at.measurements);
    let dispersion = match &request.rayleigh_dispersion {
        Some(curve) => dispersion(parser, curve, &at.dispersion),
        None => Some(Vec::new()),
    };
    let model_input = request.model.unwrap_or(GroundModelInput::Homogeneous);
    let model = ground_model(parser, model_input, &format!("{options}/model"));
    let fixed_input = request.fixed.unwrap_or_default();
    let fixed = fixed(parser, &fixed_input, &format!("{options}/fixed"));
    let bounds_input = request.bounds.unwrap_or_default();
    let bounds = bounds(parser, &bounds_input, &format!("{options}/bounds"));
    let predict = request.predict_distances_m.clone().unwrap_or_default();
    if predict.len() > MAX_DISTANCES {
        parser.error(
            format!("{prefix}/predict_distances_m"),
            format!(
                "give at most {MAX_DISTANCES} distances, got {}",
                predict.len()
            ),
        );
    } else {
        site::receiver_distances(parser, &predict, &format!("{prefix}/predict_distances_m"));
    }
    let (track, measurements, model, dispersion) = (track?, measurements?, model?, dispersion?);
    let parameterisation = Parameterisation::new(model, fixed, &bounds);
    let frequencies_per_band = BandAveraging::DEFAULT_FREQUENCIES_PER_BAND;
    let problem = Problem {
        track,
        coupling,
        measurements,
        dispersion,
        parameterisation,
        predict_distances_m: predict.clone(),
        frequencies_per_band,
    };
    let before = parser.error_count();
    for error in check(&problem) {
        parser.error(
            problem_pointer(&error, &request.measurements, at),
            error.to_string(),
        );
    }
    if parser.error_count() > before {
        return None;
    }
    let used = IdentifyParametersUsed {
        track: echo::track_echo(&problem.track),
        coupling: echo::coupling_echo(coupling),
        model: model_input,
        fixed: FixedInput {
            density_kg_m3: Some(fixed.density_kg_m3),
            ..fixed_input
        },
        bounds: BoundsInput {
            s_wave_m_s: Some(bounds.s_wave_m_s.into()),
            poisson_ratio: Some(bounds.poisson_ratio.into()),
            damping_ratio: Some(bounds.damping_ratio.into()),
            thickness_m: Some(bounds.thickness_m.into()),
            s_wave_ratio: Some(bounds.s_wave_ratio.into()),
        },
        predict_distances_m: predict,
        frequencies_per_band,
    };
    let cache_key = serde_json::to_string(&CacheKey {
        used: &used,
        measurements: problem
            .measurements
            .iter()
            .map(|m| {
                let bands = m
                    .bands
                    .iter()
                    .map(|b| (b.band.nominal_hz(), b.level_db, b.std_db));
                (m.distance_m, bands.collect())
            })
            .collect(),
        dispersion: (problem.dispersion.iter())
            .map(|p| (p.frequency_hz, p.phase_velocity_m_s, p.std_m_s))
            .collect(),
    })
    .expect("an identification's parameters serialise");
    Some(ParsedIdentify {
        problem,
        used,
        cache_key,
    })
}

/// Parses a whole body: 422 with every error.
pub fn parse(request: &IdentifyRequest) -> Result<ParsedIdentify, ApiError> {
    let mut parser = Parser::default();
    let parsed = identify_request(&mut parser, request, &IdentifyPointers::body());
    parser.finish(parsed)
}

fn problem_pointer(
    error: &ProblemError,
    given: &[MeasuredMobility],
    at: &IdentifyPointers,
) -> String {
    let list = at.measurements.as_str();
    match error {
        ProblemError::LayeredFromOneDistance => format!("{}/model", at.options),
        ProblemError::TooFewValues { .. } => list.to_string(),
        ProblemError::PositiveLevel {
            measurement,
            band_hz,
            ..
        } => {
            let index = given[*measurement]
                .line_transfer_mobility
                .frequencies_hz
                .iter()
                .position(|f| Band::from_frequency(*f).is_ok_and(|b| b.nominal_hz() == *band_hz))
                .unwrap_or(0);
            format!("{list}/{measurement}/line_transfer_mobility/levels_db/{index}")
        }
        ProblemError::RisesWithDistance { far, .. } => {
            format!("{list}/{far}/line_transfer_mobility")
        }
    }
}

fn measurements(
    parser: &mut Parser,
    given: &[MeasuredMobility],
    list: &str,
) -> Option<Vec<MeasuredLine>> {
    if given.is_empty() || given.len() > MAX_DISTANCES {
        parser.error(
            list,
            format!(
                "give TM_L at 1 to {MAX_DISTANCES} distances, got {}",
                given.len()
            ),
        );
        return None;
    }
    let distances: Vec<f64> = given.iter().map(|m| m.distance_m).collect();
    let before = parser.error_count();
    for (i, &d) in distances.iter().enumerate() {
        let at = format!("{list}/{i}/distance_m");
        if site::receiver_distance(parser, d, &at).is_some() && distances[..i].contains(&d) {
            parser.error(
                at,
                format!("{d} m is measured twice: give each distance once"),
            );
        }
    }
    let lines: Vec<Option<MeasuredLine>> = given
        .iter()
        .enumerate()
        .map(|(i, m)| measured_line(parser, m, &format!("{list}/{i}")))
        .collect();
    let lines: Option<Vec<MeasuredLine>> = lines.into_iter().collect();
    if parser.error_count() > before {
        return None;
    }
    lines
}

/// A dispersion curve: ascending frequencies within the TM_L's range, a soil's phase
/// velocities, positive standard deviations.
fn dispersion(
    parser: &mut Parser,
    given: &DispersionCurve,
    pointer: &str,
) -> Option<Vec<MeasuredPhaseVelocity>> {
    let before = parser.error_count();
    let n = given.frequencies_hz.len();
    if n == 0 || n > MAX_DISPERSION_POINTS {
        parser.error(
            format!("{pointer}/frequencies_hz"),
            format!("give 1 to {MAX_DISPERSION_POINTS} frequencies, got {n}"),
        );
        return None;
    }
    for (field, len) in [
        ("phase_velocity_m_s", Some(given.phase_velocity_m_s.len())),
        ("std_m_s", given.std_m_s.as_ref().map(Vec::len)),
    ] {
        if let Some(len) = len
            && len != n
        {
            parser.error(
                format!("{pointer}/{field}"),
                format!("give one value per frequency: {n} frequencies, {len} values"),
            );
        }
    }
    let [low_hz, high_hz] = DISPERSION_HZ;
    for (k, &f) in given.frequencies_hz.iter().enumerate() {
        let at = format!("{pointer}/frequencies_hz/{k}");
        if !(low_hz..=high_hz).contains(&f) {
            parser.error(
                at,
                format!(
                    "{f} Hz is outside {low_hz}–{high_hz} Hz, the range of the TM_L it is fitted with"
                ),
            );
        } else if k > 0 && f <= given.frequencies_hz[k - 1] {
            parser.error(
                at,
                format!(
                    "{f} Hz follows {} Hz: give the frequencies ascending, each once",
                    given.frequencies_hz[k - 1]
                ),
            );
        }
    }
    let [slowest, fastest] = PHASE_VELOCITY_M_S;
    for (k, &c) in given.phase_velocity_m_s.iter().enumerate() {
        if !(slowest..=fastest).contains(&c) {
            parser.error(
                format!("{pointer}/phase_velocity_m_s/{k}"),
                format!(
                    "{c} m/s is outside {slowest}–{fastest} m/s, the phase velocities of a \
                     soil's Rayleigh waves: is it in km/s, or a wavelength?"
                ),
            );
        }
    }
    if let Some(stds) = &given.std_m_s {
        for (k, (&std, &c)) in stds.iter().zip(&given.phase_velocity_m_s).enumerate() {
            if !(std > 0.0 && std < c) {
                parser.error(
                    format!("{pointer}/std_m_s/{k}"),
                    format!(
                        "a standard deviation of {std} m/s: give one above 0 and below the phase \
                         velocity ({c} m/s)"
                    ),
                );
            }
        }
    }
    if parser.error_count() > before {
        return None;
    }
    let std_m_s = |k: usize, c: f64| {
        given
            .std_m_s
            .as_ref()
            .map_or(DEFAULT_PHASE_VELOCITY_STD * c, |s| s[k])
    };
    Some(
        (given.frequencies_hz.iter().zip(&given.phase_velocity_m_s))
            .enumerate()
            .map(
                |(k, (&frequency_hz, &phase_velocity_m_s))| MeasuredPhaseVelocity {
                    frequency_hz,
                    phase_velocity_m_s,
                    std_m_s: std_m_s(k, phase_velocity_m_s),
                },
            )
            .collect(),
    )
}

fn measured_line(
    parser: &mut Parser,
    given: &MeasuredMobility,
    pointer: &str,
) -> Option<MeasuredLine> {
    let spectrum_pointer = format!("{pointer}/line_transfer_mobility");
    let spectrum = parser
        .spectrum::<LineTransferMobility>(&given.line_transfer_mobility, &spectrum_pointer)?;
    let before = parser.error_count();
    for (k, &f) in given
        .line_transfer_mobility
        .frequencies_hz
        .iter()
        .enumerate()
    {
        if Band::from_frequency(f).is_ok_and(|b| b.nominal_hz() > HIGHEST_BAND_HZ) {
            parser.error(
                format!("{spectrum_pointer}/frequencies_hz/{k}"),
                format!(
                    "{f} Hz is above {HIGHEST_BAND_HZ} Hz, the track–ground model's range for TM_L"
                ),
            );
        }
    }
    let stds = match &given.std_db {
        None => vec![DEFAULT_STD_DB; spectrum.len()],
        Some(stds) if stds.len() != given.line_transfer_mobility.frequencies_hz.len() => {
            parser.error(
                format!("{pointer}/std_db"),
                format!(
                    "has {} values for {} bands; give one per band",
                    stds.len(),
                    given.line_transfer_mobility.frequencies_hz.len()
                ),
            );
            return None;
        }
        Some(stds) => {
            for (k, &s) in stds.iter().enumerate() {
                if !(0.05..=20.0).contains(&s) {
                    parser.error(
                        format!("{pointer}/std_db/{k}"),
                        format!("a standard deviation of {s} dB: give 0.05–20 dB"),
                    );
                }
            }
            // In the spectrum's canonical (ascending) band order.
            let mut by_band: Vec<(Band, f64)> = given
                .line_transfer_mobility
                .frequencies_hz
                .iter()
                .zip(stds)
                .filter_map(|(f, &s)| Some((Band::from_frequency(*f).ok()?, s)))
                .collect();
            by_band.sort_by_key(|(b, _)| *b);
            by_band.into_iter().map(|(_, s)| s).collect()
        }
    };
    if parser.error_count() > before {
        return None;
    }
    Some(MeasuredLine {
        distance_m: given.distance_m,
        bands: spectrum
            .iter()
            .zip(stds)
            .map(|((band, level_db), std_db)| MeasuredBand {
                band,
                level_db,
                std_db,
            })
            .collect(),
    })
}

fn ground_model(
    parser: &mut Parser,
    given: GroundModelInput,
    pointer: &str,
) -> Option<GroundModel> {
    match given {
        GroundModelInput::Homogeneous => Some(GroundModel::Homogeneous),
        GroundModelInput::Layered { layers, per_layer } => {
            if !(1..=MAX_FITTED_LAYERS).contains(&layers) {
                parser.error(
                    format!("{pointer}/layers"),
                    format!(
                        "fit 1 to {MAX_FITTED_LAYERS} layers over the half-space, got {layers}"
                    ),
                );
                return None;
            }
            Some(GroundModel::Layered { layers, per_layer })
        }
    }
}

/// A value at `pointer` within `range`.
fn within(parser: &mut Parser, value: f64, range: (f64, f64), pointer: &str, unit: &str) -> bool {
    let ok = value.is_finite() && range.0 <= value && value <= range.1;
    if !ok {
        parser.error(
            pointer,
            format!("{value}{unit} is outside {}–{}{unit}", range.0, range.1),
        );
    }
    ok
}

const S_WAVE_RANGE: (f64, f64) = (50.0, 2000.0);
const POISSON_RANGE: (f64, f64) = (0.05, 0.49);
const DAMPING_RANGE: (f64, f64) = (0.01, 0.3);
const THICKNESS_RANGE: (f64, f64) = (0.5, 100.0);
const DENSITY_RANGE: (f64, f64) = (1000.0, 3000.0);
const S_WAVE_RATIO_RANGE: (f64, f64) = (1.0 / 6.0, 6.0);

fn fixed(parser: &mut Parser, given: &FixedInput, pointer: &str) -> Fixed {
    let mut fixed = Fixed::default();
    if let Some(density) = given.density_kg_m3
        && within(
            parser,
            density,
            DENSITY_RANGE,
            &format!("{pointer}/density_kg_m3"),
            " kg/m³",
        )
    {
        fixed.density_kg_m3 = density;
    }
    if let Some(nu) = given.poisson_ratio
        && within(
            parser,
            nu,
            POISSON_RANGE,
            &format!("{pointer}/poisson_ratio"),
            "",
        )
    {
        fixed.poisson_ratio = Some(nu);
    }
    if let Some(zeta) = given.damping_ratio
        && within(
            parser,
            zeta,
            DAMPING_RANGE,
            &format!("{pointer}/damping_ratio"),
            "",
        )
    {
        fixed.damping_ratio = Some(zeta);
    }
    fixed
}

fn bounds(parser: &mut Parser, given: &BoundsInput, pointer: &str) -> Bounds {
    let defaults = Bounds::default();
    let mut pair = |value: Option<[f64; 2]>, default: (f64, f64), range, name: &str, unit: &str| {
        let Some([low, high]) = value else {
            return default;
        };
        let at = format!("{pointer}/{name}");
        let ok = within(parser, low, range, &format!("{at}/0"), unit)
            & within(parser, high, range, &format!("{at}/1"), unit);
        if ok && low >= high {
            parser.error(
                at,
                format!("the lower bound {low} must lie below the upper {high}"),
            );
        }
        if ok && low < high {
            (low, high)
        } else {
            default
        }
    };
    Bounds {
        s_wave_m_s: pair(
            given.s_wave_m_s,
            defaults.s_wave_m_s,
            S_WAVE_RANGE,
            "s_wave_m_s",
            " m/s",
        ),
        poisson_ratio: pair(
            given.poisson_ratio,
            defaults.poisson_ratio,
            POISSON_RANGE,
            "poisson_ratio",
            "",
        ),
        damping_ratio: pair(
            given.damping_ratio,
            defaults.damping_ratio,
            DAMPING_RANGE,
            "damping_ratio",
            "",
        ),
        thickness_m: pair(
            given.thickness_m,
            defaults.thickness_m,
            THICKNESS_RANGE,
            "thickness_m",
            " m",
        ),
        s_wave_ratio: pair(
            given.s_wave_ratio,
            defaults.s_wave_ratio,
            S_WAVE_RATIO_RANGE,
            "s_wave_ratio",
            "",
        ),
    }
}
