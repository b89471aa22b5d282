//! The ground of a site identified from its measured line transfer mobilities: the ground whose
//! TM_L predicted by the track–ground model (with the site's own track) fits the measured ones
//! at every distance and band, in the least-squares sense of the levels in dB.
//!
//! The search ([`search`]) runs on the model at each band's centre frequency (one frequency a
//! band instead of the band average's five); the difference band average − centre at the best
//! point of the global stages corrects the local refinement, and the fit is reported with the
//! full band average. How well the data pin each parameter is [`intervals`].
//!
//! A site's Rayleigh-wave dispersion curve (SASW/MASW, ISO/TS 14837-32), when given, is fitted
//! with the TM_L: each phase velocity's residual in units of its standard deviation beside the
//! levels' (the fundamental mode of [`dispersion`](crate::domain::ground::dispersion)).

pub mod intervals;
pub mod parameters;
pub mod search;

use std::collections::HashMap;
use std::time::Instant;

use crate::domain::bands::Band;
use crate::domain::ground::LayeredGround;
use crate::domain::ground::dispersion::fundamental_rayleigh_phase_velocity_m_s;
use crate::domain::progress;
use crate::domain::track::Track;
use crate::domain::track_ground::{
    BandAveraging, DeadlinePassed, Discretisation, Site, StripCoupling,
};

pub use parameters::{Bounds, Fixed, GroundModel, Parameter, Parameterisation, Part, Quantity};
use search::{Best, Objective, Residuals, SearchPlan, Stopped};

/// One measured band: TM_L in dB re 1 (m/s)/(N/√m) and its standard deviation in dB.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasuredBand {
    pub band: Band,
    pub level_db: f64,
    pub std_db: f64,
}

/// TM_L measured at one distance from the track.
#[derive(Clone, Debug, PartialEq)]
pub struct MeasuredLine {
    pub distance_m: f64,
    pub bands: Vec<MeasuredBand>,
}

/// The fundamental Rayleigh mode's phase velocity measured at one frequency (SASW/MASW).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasuredPhaseVelocity {
    pub frequency_hz: f64,
    pub phase_velocity_m_s: f64,
    pub std_m_s: f64,
}

/// The standard deviation assumed for a phase velocity given without one: 5 % of it, the
/// scatter of repeated SASW/MASW surveys of one site.
pub const DEFAULT_PHASE_VELOCITY_STD: f64 = 0.05;

/// The fitted ground's phase velocity beside a measured one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhaseVelocityFit {
    pub frequency_hz: f64,
    pub measured_m_s: f64,
    /// None where the fitted ground traps no fundamental mode (its phase velocity would reach
    /// the half-space's S-wave speed, which the residual then uses).
    pub fitted_m_s: Option<f64>,
}

/// What to identify: the site's track and coupling, what was measured, the model to fit.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    pub track: Track,
    pub coupling: StripCoupling,
    pub measurements: Vec<MeasuredLine>,
    /// The site's dispersion curve, possibly empty.
    pub dispersion: Vec<MeasuredPhaseVelocity>,
    pub parameterisation: Parameterisation,
    /// Where TM_L of the fitted ground is also wanted, m.
    pub predict_distances_m: Vec<f64>,
    /// Frequencies per band of the reported fit (its band average).
    pub frequencies_per_band: usize,
}

/// The standard deviation assumed for a band given without one, dB.
pub const DEFAULT_STD_DB: f64 = 1.0;

/// A residual beyond this many standard deviations is a band the model cannot reach.
const UNREACHED_SIGMAS: f64 = 3.0;

/// An interval wider than this part of a parameter's searched range (in its coordinates, the
/// logarithm for speeds) is a parameter the data do not identify.
const UNIDENTIFIED_WIDTH: f64 = 0.5;

/// A fit within this much of a bound (in the box's coordinates) ends at it.
const AT_BOUND: f64 = 2e-3;

/// One fitted parameter's value and how well the data pin it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    pub parameter: Parameter,
    pub value: f64,
    /// The 95 % interval, within the bounds.
    pub interval: (f64, f64),
    /// Whether the interval is narrower than half the searched range.
    pub identified: bool,
    /// `Some(true)` at the upper bound, `Some(false)` at the lower.
    pub at_bound: Option<bool>,
}

/// TM_L of the fitted ground at one distance, per band (dB).
#[derive(Clone, Debug, PartialEq)]
pub struct DistanceLevels {
    pub distance_m: f64,
    pub levels_db: Vec<(Band, f64)>,
}

/// The identified ground and what the fit says about it.
#[derive(Clone, Debug, PartialEq)]
pub struct Identification {
    pub ground: LayeredGround,
    pub estimates: Vec<Estimate>,
    /// At each measured distance (the request's order), on its measured bands.
    pub fitted: Vec<DistanceLevels>,
    /// Fitted − measured at each measured distance and band, dB.
    pub residuals: Vec<DistanceLevels>,
    /// √(mean squared residual), dB.
    pub rms_misfit_db: f64,
    /// The dispersion curve's fit, in its order (empty when none was given).
    pub dispersion: Vec<PhaseVelocityFit>,
    /// At each asked distance, on every measured band.
    pub predicted: Vec<DistanceLevels>,
    /// Forward model evaluations made (the same point twice counted once).
    pub evaluations: usize,
    /// The s of the intervals in units of the bands' standard deviations: √(reduced χ²), at
    /// least 1 (the data's noise as given, 1 dB a band where none is).
    pub residual_scale: f64,
    /// Bands whose residual exceeds three standard deviations at some distance.
    pub unreached_bands: Vec<Band>,
    pub computation_seconds: f64,
}

/// Why a problem cannot be identified, found before any model runs.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ProblemError {
    #[error(
        "a layered ground cannot be identified from one distance: with TM_L at one distance the \
         layers' S-wave speeds and thicknesses trade off against the damping (its decay with \
         distance is what separates them); give TM_L at two or more distances or the site's \
         Rayleigh-wave dispersion curve (`rayleigh_dispersion`), or fit \
         {{\"kind\": \"homogeneous\"}}"
    )]
    LayeredFromOneDistance,
    #[error(
        "{data} measured values for {parameters} parameters: give at least {needed} (more \
         bands or distances), or fix some parameters"
    )]
    TooFewValues {
        data: usize,
        parameters: usize,
        needed: usize,
    },
    #[error(
        "TM_L of {level_db:.1} dB at {band_hz} Hz is at or above 0 dB re 1 (m/s)/(N/√m): no \
         ground moves a metre per second under a newton per root metre (measured TM_L lie near \
         −150 to −100 dB); is the reference or the sign wrong?"
    )]
    PositiveLevel {
        measurement: usize,
        band_hz: f64,
        level_db: f64,
    },
    #[error(
        "TM_L at {far_m} m is at or above TM_L at {near_m} m in every band they share ({bands} \
         bands): on any ground it falls with distance; are the distances swapped?"
    )]
    RisesWithDistance {
        near: usize,
        far: usize,
        near_m: f64,
        far_m: f64,
        bands: usize,
    },
}

/// The problem's data, checked for what no ground can give and what no fit can resolve.
pub fn check(problem: &Problem) -> Vec<ProblemError> {
    let mut errors = Vec::new();
    let distances = problem.measurements.len();
    if distances == 1
        && problem.dispersion.is_empty()
        && matches!(problem.parameterisation.model, GroundModel::Layered { .. })
    {
        errors.push(ProblemError::LayeredFromOneDistance);
    }
    for (measurement, line) in problem.measurements.iter().enumerate() {
        if let Some(b) = line.bands.iter().find(|b| b.level_db >= 0.0) {
            errors.push(ProblemError::PositiveLevel {
                measurement,
                band_hz: b.band.nominal_hz(),
                level_db: b.level_db,
            });
        }
    }
    for (near, a) in problem.measurements.iter().enumerate() {
        for (far, b) in problem.measurements.iter().enumerate() {
            if b.distance_m <= a.distance_m {
                continue;
            }
            let shared: Vec<(f64, f64)> = a
                .bands
                .iter()
                .filter_map(|x| {
                    let y = b.bands.iter().find(|y| y.band == x.band)?;
                    Some((x.level_db, y.level_db))
                })
                .collect();
            if shared.len() >= 3 && shared.iter().all(|(n, f)| f >= n) {
                errors.push(ProblemError::RisesWithDistance {
                    near,
                    far,
                    near_m: a.distance_m,
                    far_m: b.distance_m,
                    bands: shared.len(),
                });
            }
        }
    }
    let data: usize = problem
        .measurements
        .iter()
        .map(|m| m.bands.len())
        .sum::<usize>()
        + problem.dispersion.len();
    let parameters = problem.parameterisation.dimension();
    let needed = 2 * parameters + 2;
    if data < needed {
        errors.push(ProblemError::TooFewValues {
            data,
            parameters,
            needed,
        });
    }
    errors
}

/// The search's plan for a problem: its evaluations and the model frequencies they compute.
pub fn plan(problem: &Problem) -> (SearchPlan, usize, usize) {
    let dimension = problem.parameterisation.dimension();
    let search = SearchPlan::for_dimension(dimension);
    let bands = union_bands(&problem.measurements).len();
    // The global stages (or the profile), each round's band average and refinement, the
    // Jacobian's p points and the final band average.
    let global = match poisson_profiled(&problem.parameterisation) {
        Some(_) => POISSON_GRID.len() * (PROFILE_DESIGN + PROFILE_REFINEMENT) + 8 * dimension,
        None => {
            // A shared Poisson's ratio is profiled after the global stages.
            let profile = match shared_poisson(&problem.parameterisation) {
                Some(_) => {
                    POISSON_GRID.len() * PINNED_REFINEMENT * (dimension - 1)
                        + search.refinement_evaluations
                }
                None => 0,
            };
            search.global_evaluations()
                + LOCAL_STARTS * (search.refinement_evaluations / 2)
                + profile
        }
    };
    let centre_evaluations = global + CORRECTION_ROUNDS * search.refinement_evaluations + dimension;
    let averages = CORRECTION_ROUNDS + averaged_evaluations(dimension) + 1;
    let evaluations = centre_evaluations + averages;
    let frequencies = centre_evaluations * bands + averages * bands * problem.frequencies_per_band;
    (search, evaluations, frequencies)
}

/// Single-thread seconds the identification is estimated to take: its planned evaluations of
/// the ground at the middle of the bounds (the cost of a frequency grows as the soil softens,
/// so the middle is neither end).
pub fn estimated_seconds(problem: &Problem) -> f64 {
    let (_, _, frequencies) = plan(problem);
    let bands = union_bands(&problem.measurements);
    let middle = vec![0.5; problem.parameterisation.dimension()];
    let Ok(ground) = problem.parameterisation.ground(&middle) else {
        return 0.0;
    };
    let site = Site {
        track: problem.track,
        ground,
        coupling: problem.coupling,
    };
    let distances: Vec<f64> = problem.measurements.iter().map(|m| m.distance_m).collect();
    let centre = site.estimated_seconds(
        &bands,
        &distances,
        BandAveraging::Centre,
        &Discretisation::default(),
    );
    // Per frequency, whatever the averaging: the plan counts every frequency.
    let per_frequency = centre / bands.len().max(1) as f64;
    per_frequency * frequencies as f64
}

/// Every band measured at some distance, ascending.
fn union_bands(measurements: &[MeasuredLine]) -> Vec<Band> {
    let mut bands: Vec<Band> = measurements
        .iter()
        .flat_map(|m| m.bands.iter().map(|b| b.band))
        .collect();
    bands.sort();
    bands.dedup();
    bands
}

/// The forward model: TM_L of the ground at a point of the box, per distance and band.
struct Forward<'a> {
    problem: &'a Problem,
    bands: Vec<Band>,
    distances_m: Vec<f64>,
    threads: usize,
    deadline: Option<Instant>,
    evaluations: usize,
    /// Centre-frequency levels already computed, by the point's bits.
    memo: HashMap<Vec<u64>, Option<Vec<Vec<f64>>>>,
    /// Band average − centre, per distance and band: zero during the global stages.
    correction: Vec<Vec<f64>>,
}

/// The value of a point whose ground is unphysical or whose model gives no finite level.
const UNUSABLE: f64 = 1e4;

impl Forward<'_> {
    fn site(&self, ground: LayeredGround) -> Site {
        Site {
            track: self.problem.track,
            ground,
            coupling: self.problem.coupling,
        }
    }

    /// Levels [distance][band] at `x` with `averaging` at `distances_m`, none when unusable.
    fn run(
        &mut self,
        x: &[f64],
        averaging: BandAveraging,
        distances_m: &[f64],
    ) -> Result<Option<Vec<Vec<f64>>>, Stopped> {
        self.evaluations += 1;
        let frequencies = match averaging {
            BandAveraging::Centre => 1,
            BandAveraging::Energy {
                frequencies_per_band,
            } => frequencies_per_band,
        } * self.bands.len();
        let Ok(ground) = self.problem.parameterisation.ground(x) else {
            count_skipped(frequencies);
            return Ok(None);
        };
        let prediction = self
            .site(ground)
            .predict(
                &self.bands,
                distances_m,
                averaging,
                &Discretisation::default(),
                self.threads,
                self.deadline,
            )
            .map_err(|DeadlinePassed| Stopped)?;
        let levels: Vec<Vec<f64>> = (0..distances_m.len())
            .map(|d| prediction.band_levels.iter().map(|(_, l)| l[d]).collect())
            .collect();
        let finite = levels.iter().flatten().all(|v| v.is_finite());
        Ok(finite.then_some(levels))
    }

    fn centre(&mut self, x: &[f64]) -> Result<Option<Vec<Vec<f64>>>, Stopped> {
        let key: Vec<u64> = x.iter().map(|v| v.to_bits()).collect();
        // Planned once: a point seen again costs nothing and counts nothing.
        if let Some(found) = self.memo.get(&key) {
            return Ok(found.clone());
        }
        let distances = self.distances_m.clone();
        let levels = self.run(x, BandAveraging::Centre, &distances)?;
        self.memo.insert(key, levels.clone());
        Ok(levels)
    }

    /// Weighted residuals (model + correction − measured)/σ, in the measurements' order.
    fn weighted(&self, levels: &[Vec<f64>], correction: &[Vec<f64>]) -> Vec<f64> {
        let mut out = Vec::new();
        for (d, line) in self.problem.measurements.iter().enumerate() {
            for measured in &line.bands {
                let k = self
                    .bands
                    .binary_search(&measured.band)
                    .expect("a measured band is in the union");
                let model = levels[d][k] + correction.get(d).map_or(0.0, |c| c[k]);
                out.push((model - measured.level_db) / measured.std_db);
            }
        }
        out
    }
}

/// An unusable point, not computed, still counts its planned frequencies as done.
fn count_skipped(frequencies: usize) {
    if let Some(progress) = progress::current() {
        for _ in 0..frequencies {
            progress.frequency_done();
        }
    }
}

impl Residuals for Forward<'_> {
    /// At the centre frequencies, with the band average's correction once it is known; then
    /// the dispersion curve's.
    fn residuals(&mut self, x: &[f64]) -> Result<Option<Vec<f64>>, Stopped> {
        let Some(levels) = self.centre(x)? else {
            return Ok(None);
        };
        let residuals = self.weighted(&levels, &self.correction);
        Ok(self.with_dispersion(x, residuals))
    }
}

impl Forward<'_> {
    /// `residuals` of the levels followed by the dispersion curve's at `x`.
    fn with_dispersion(&self, x: &[f64], mut residuals: Vec<f64>) -> Option<Vec<f64>> {
        if !self.problem.dispersion.is_empty() {
            let ground = self.problem.parameterisation.ground(x).ok()?;
            residuals.extend(dispersion_fit(&self.problem.dispersion, &ground).1);
        }
        Some(residuals)
    }
}

/// The forward model with the full band average, for the last refinement: the band average's
/// correction to the centre frequency moves with the point, most where a layer resonates, so the
/// corrected centre frequencies' minimum is not the band average's (one soft layer ended 5 %
/// thick and 4 % fast at 0.7 dB rms on noise-free data without this stage).
struct Averaged<'f, 'a> {
    forward: &'f mut Forward<'a>,
    averaging: BandAveraging,
}

impl Residuals for Averaged<'_, '_> {
    fn residuals(&mut self, x: &[f64]) -> Result<Option<Vec<f64>>, Stopped> {
        let distances = self.forward.distances_m.clone();
        let Some(levels) = self.forward.run(x, self.averaging, &distances)? else {
            return Ok(None);
        };
        let residuals = self.forward.weighted(&levels, &[]);
        Ok(self.forward.with_dispersion(x, residuals))
    }
}

/// Evaluations of the band-averaged refinement: three Levenberg–Marquardt steps.
fn averaged_evaluations(dimension: usize) -> usize {
    1 + AVERAGED_STEPS * (dimension + 1)
}
const AVERAGED_STEPS: usize = 3;

/// The fitted ground's dispersion beside the measured curve, and the weighted residuals
/// (fitted − measured)/σ; a frequency where the ground traps no mode counts as the half-space's
/// S-wave speed, the limit its mode leaks at.
fn dispersion_fit(
    measured: &[MeasuredPhaseVelocity],
    ground: &LayeredGround,
) -> (Vec<PhaseVelocityFit>, Vec<f64>) {
    measured
        .iter()
        .map(|m| {
            let fitted = fundamental_rayleigh_phase_velocity_m_s(ground, m.frequency_hz);
            let model = fitted.unwrap_or(ground.halfspace().s_wave_m_s());
            let fit = PhaseVelocityFit {
                frequency_hz: m.frequency_hz,
                measured_m_s: m.phase_velocity_m_s,
                fitted_m_s: fitted,
            };
            (fit, (model - m.phase_velocity_m_s) / m.std_m_s)
        })
        .unzip()
}

impl Objective for Forward<'_> {
    fn value(&mut self, x: &[f64]) -> Result<f64, Stopped> {
        Ok(match self.residuals(x)? {
            Some(r) => r.iter().map(|v| v * v).sum::<f64>() / r.len() as f64,
            None => UNUSABLE,
        })
    }
}

/// Why an identification gave no ground.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IdentifyFailure {
    /// The deadline passed or the work was cancelled.
    Stopped,
    /// The best fit's band-averaged TM_L is not finite (its centre frequencies were): the
    /// model cannot report the fit it found.
    FitNotComputable,
}

impl From<Stopped> for IdentifyFailure {
    fn from(Stopped: Stopped) -> Self {
        IdentifyFailure::Stopped
    }
}

/// Identifies the ground of `problem` (checked with [`check`]) on `threads` threads, stopping
/// at `deadline` or when the thread's progress is cancelled. The same problem gives the same
/// answer bit for bit.
pub fn identify(
    problem: &Problem,
    threads: usize,
    deadline: Option<Instant>,
) -> Result<Identification, IdentifyFailure> {
    let started = Instant::now();
    let (search, _, frequencies) = plan(problem);
    let bands = union_bands(&problem.measurements);
    let mut forward = Forward {
        problem,
        bands,
        distances_m: problem.measurements.iter().map(|m| m.distance_m).collect(),
        threads,
        deadline,
        evaluations: 0,
        memo: HashMap::new(),
        correction: Vec::new(),
    };
    let whole_plan = progress::current();
    let mut run = move || -> Result<Identification, IdentifyFailure> {
        let mut best = match poisson_profiled(&problem.parameterisation) {
            Some(poisson) => profile_over_poisson(&mut forward, poisson)?,
            None => global_then_local(&mut forward, &search)?,
        };
        let averaging = BandAveraging::Energy {
            frequencies_per_band: problem.frequencies_per_band,
        };
        // The band average's correction to the centre frequency, at the best point so far,
        // then refined on; again, since the correction moves with the point.
        let measured_distances = forward.distances_m.clone();
        for _ in 0..CORRECTION_ROUNDS {
            if let (Some(average), Some(centre)) = (
                forward.run(&best.x, averaging, &measured_distances)?,
                forward.centre(&best.x)?,
            ) {
                forward.correction = difference(&average, &centre);
            }
            best = search::refine(&mut forward, &best.x, search.refinement_evaluations)?;
        }
        let dimension = best.x.len();
        let mut averaged = Averaged {
            forward: &mut forward,
            averaging,
        };
        best = search::refine(&mut averaged, &best.x, averaged_evaluations(dimension))?;
        finish(&mut forward, &best, averaging, started)
    };
    match &whole_plan {
        Some(progress) => progress.announced(frequencies, run),
        None => run(),
    }
}

/// The index of a homogeneous ground's Poisson's ratio, when it is fitted: its misfit is
/// profiled over a grid of it rather than searched in it.
fn poisson_profiled(parameterisation: &Parameterisation) -> Option<usize> {
    if parameterisation.model != GroundModel::Homogeneous {
        return None;
    }
    (parameterisation.parameters.iter()).position(|p| p.quantity == Quantity::PoissonRatio)
}

/// Poisson's ratio's coordinates of the profile: four values across its range.
const POISSON_GRID: [f64; 4] = [0.1, 0.37, 0.63, 0.9];
/// Per value of the profile: a design of this many points in the other parameters, then a
/// refinement from its best of this many evaluations.
const PROFILE_DESIGN: usize = 6;
const PROFILE_REFINEMENT: usize = 12;

/// A homogeneous soil: for each Poisson's ratio of [`POISSON_GRID`], the other parameters from a
/// quasi-random design refined by least squares; the best of the profile. Measured on a soft soil
/// (`tests.rs`), the misfit over (c_s, ν, ζ) has a second basin at a high Poisson's ratio with a
/// lower speed and damping (mean squared misfit 0.45–0.6 against 0.09 at the truth) where a CMA-ES
/// of 7 × 9 settled from three starts of twelve; Poisson's ratio, the parameter TM_L pins least,
/// is where the basins lie apart, so a profile over it reaches both.
fn profile_over_poisson(forward: &mut Forward<'_>, poisson: usize) -> Result<Best, Stopped> {
    let dimension = forward.problem.parameterisation.dimension();
    let mut best = Best {
        x: vec![0.5; dimension],
        value: f64::INFINITY,
    };
    for &pinned in &POISSON_GRID {
        let insert = |rest: &[f64]| -> Vec<f64> {
            let mut x = rest.to_vec();
            x.insert(poisson, pinned);
            x
        };
        let mut start = Best {
            x: vec![0.5; dimension - 1],
            value: f64::INFINITY,
        };
        for point in search::halton(PROFILE_DESIGN, dimension - 1) {
            let value = forward.value(&insert(&point))?;
            if value < start.value {
                start = Best { x: point, value };
            }
        }
        let mut reduced = Pinned {
            forward: &mut *forward,
            index: poisson,
            value: pinned,
        };
        let refined = search::refine(&mut reduced, &start.x, PROFILE_REFINEMENT)?;
        if refined.value < best.value {
            best = Best {
                x: insert(&refined.x),
                value: refined.value,
            };
        }
    }
    // Then every parameter together, Poisson's ratio free.
    search::refine(forward, &best.x, 8 * dimension)
}

/// The global stages (design, CMA-ES), then brief refinements from its best point and design
/// points far from it; the best of them.
fn global_then_local(forward: &mut Forward<'_>, search: &SearchPlan) -> Result<Best, Stopped> {
    let dimension = forward.problem.parameterisation.dimension();
    let global = search::global_search(forward, dimension, search)?;
    let mut best = Best {
        x: global.best.x.clone(),
        value: f64::INFINITY,
    };
    for start in global.starts(LOCAL_STARTS, STARTS_APART) {
        let refined = search::refine(forward, &start, search.refinement_evaluations / 2)?;
        if refined.value < best.value {
            best = refined;
        }
    }
    // A shared Poisson's ratio: the best point refined with it held at each value of the grid,
    // then freed, since its misfit has basins apart in it (one soft layer ended at 1.4 dB rms
    // at ν 0.36 for a truth of 0.3 without this).
    let Some(poisson) = shared_poisson(&forward.problem.parameterisation) else {
        return Ok(best);
    };
    let mut profiled = best.clone();
    for &pinned in &POISSON_GRID {
        let mut start = best.x.clone();
        start.remove(poisson);
        let mut reduced = Pinned {
            forward: &mut *forward,
            index: poisson,
            value: pinned,
        };
        let refined = search::refine(&mut reduced, &start, PINNED_REFINEMENT * (dimension - 1))?;
        if refined.value < profiled.value {
            let mut x = refined.x;
            x.insert(poisson, pinned);
            profiled = Best {
                x,
                value: refined.value,
            };
        }
    }
    if profiled.x == best.x {
        return Ok(best);
    }
    search::refine(forward, &profiled.x, search.refinement_evaluations)
}

/// Evaluations per free parameter of each pinned refinement of a layered ground's profile.
const PINNED_REFINEMENT: usize = 5;

/// The index of a Poisson's ratio shared by every material, when it is fitted.
fn shared_poisson(parameterisation: &Parameterisation) -> Option<usize> {
    (parameterisation.parameters.iter())
        .position(|p| p.quantity == Quantity::PoissonRatio && p.part == Part::All)
}

/// The forward model with one coordinate held at `value`: the others are the search's.
struct Pinned<'f, 'a> {
    forward: &'f mut Forward<'a>,
    index: usize,
    value: f64,
}

impl Residuals for Pinned<'_, '_> {
    fn residuals(&mut self, rest: &[f64]) -> Result<Option<Vec<f64>>, Stopped> {
        let mut x = rest.to_vec();
        x.insert(self.index, self.value);
        self.forward.residuals(&x)
    }
}

fn difference(a: &[Vec<f64>], b: &[Vec<f64>]) -> Vec<Vec<f64>> {
    a.iter()
        .zip(b)
        .map(|(x, y)| x.iter().zip(y).map(|(p, q)| p - q).collect())
        .collect()
}

/// The reported fit at `best`: the band average at every measured and asked distance, the
/// Jacobian's intervals, the findings.
fn finish(
    forward: &mut Forward<'_>,
    best: &Best,
    averaging: BandAveraging,
    started: Instant,
) -> Result<Identification, IdentifyFailure> {
    let problem = forward.problem;
    let measured = forward.distances_m.clone();
    let all_distances: Vec<f64> = measured
        .iter()
        .chain(&problem.predict_distances_m)
        .copied()
        .collect();
    let Some(levels) = forward.run(&best.x, averaging, &all_distances)? else {
        // The best point was usable at its centre frequencies; its band average is not.
        return Err(IdentifyFailure::FitNotComputable);
    };
    let ground = (problem.parameterisation.ground(&best.x))
        .map_err(|_| IdentifyFailure::FitNotComputable)?;
    let (dispersion, dispersion_residuals) = dispersion_fit(&problem.dispersion, &ground);
    let mut residuals = forward.weighted(&levels[..measured.len()], &[]);
    let levels_count = residuals.len();
    residuals.extend(dispersion_residuals);
    let data = residuals.len();
    let ssr: f64 = residuals.iter().map(|r| r * r).sum();
    let dimension = best.x.len();
    let base = (forward.residuals(&best.x)?).ok_or(IdentifyFailure::FitNotComputable)?;
    let jacobian = search::jacobian(forward, &best.x, &base, JACOBIAN_STEP)?;
    let reduced = ssr / (data - dimension).max(1) as f64;
    // The data's noise is each band's standard deviation (1 dB where none is given), or the
    // residuals' scatter where that is larger (a model that cannot reach the data).
    let residual_scale = reduced.max(1.0).sqrt();
    let widths = intervals::half_widths(&jacobian, residual_scale * residual_scale);
    let estimates = problem
        .parameterisation
        .parameters
        .iter()
        .zip(&best.x)
        .zip(widths)
        .map(|((parameter, &x), width)| {
            let (low, high) = ((x - width).max(0.0), (x + width).min(1.0));
            Estimate {
                parameter: *parameter,
                value: parameter.value(x),
                interval: (parameter.value(low), parameter.value(high)),
                identified: high - low < UNIDENTIFIED_WIDTH,
                at_bound: if x < AT_BOUND {
                    Some(false)
                } else if x > 1.0 - AT_BOUND {
                    Some(true)
                } else {
                    None
                },
            }
        })
        .collect();
    let per_distance = |d: usize, values: &dyn Fn(&MeasuredBand, f64) -> f64| DistanceLevels {
        distance_m: measured[d],
        levels_db: problem.measurements[d]
            .bands
            .iter()
            .map(|b| {
                let k = forward.bands.binary_search(&b.band).expect("measured band");
                (b.band, values(b, levels[d][k]))
            })
            .collect(),
    };
    let fitted: Vec<DistanceLevels> = (0..measured.len())
        .map(|d| per_distance(d, &|_, model| model))
        .collect();
    let residual_levels: Vec<DistanceLevels> = (0..measured.len())
        .map(|d| per_distance(d, &|b, model| model - b.level_db))
        .collect();
    let mut unreached_bands: Vec<Band> = residual_levels
        .iter()
        .zip(&problem.measurements)
        .flat_map(|(r, m)| {
            r.levels_db
                .iter()
                .zip(&m.bands)
                .filter(|((_, r), b)| r.abs() > UNREACHED_SIGMAS * b.std_db.max(DEFAULT_STD_DB))
                .map(|((band, _), _)| *band)
        })
        .collect();
    unreached_bands.sort();
    unreached_bands.dedup();
    let predicted = problem
        .predict_distances_m
        .iter()
        .enumerate()
        .map(|(i, &distance_m)| DistanceLevels {
            distance_m,
            levels_db: forward
                .bands
                .iter()
                .zip(&levels[measured.len() + i])
                .map(|(&band, &level)| (band, level))
                .collect(),
        })
        .collect();
    let rms = (residual_levels
        .iter()
        .flat_map(|r| r.levels_db.iter().map(|(_, v)| v * v))
        .sum::<f64>()
        / levels_count as f64)
        .sqrt();
    Ok(Identification {
        ground,
        estimates,
        fitted,
        residuals: residual_levels,
        rms_misfit_db: rms,
        dispersion,
        predicted,
        evaluations: forward.evaluations,
        residual_scale,
        unreached_bands,
        computation_seconds: started.elapsed().as_secs_f64(),
    })
}

/// Rounds of the band average's correction and the refinement on it.
const CORRECTION_ROUNDS: usize = 2;

/// Local refinements from the global stages' best point and design points far from it (a
/// homogeneous soil's misfit has a second basin at a high Poisson's ratio, which a CMA-ES of
/// this size can settle in), each with half a refinement's evaluations.
const LOCAL_STARTS: usize = 3;
const STARTS_APART: f64 = 0.25;

/// The step of the intervals' Jacobian, in the box's coordinates (1 % of a speed's log range).
const JACOBIAN_STEP: f64 = 0.01;

#[cfg(test)]
mod tests;
