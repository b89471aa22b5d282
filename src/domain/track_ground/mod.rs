//! The 2.5-D track–ground model (Sheng, Jones & Thompson, J. Sound Vib. 1999 and 2003): a track
//! invariant along x on the surface of layered ground, a harmonic vertical load on the rails, and
//! the line-source transfer mobility by Parseval's theorem over the along-track wavenumber,
//!
//! ```text
//! |TM_L(y)|² = (1/2π) ∫ |ṽ(k_x, y)|² dk_x,
//! ```
//!
//! the continuous form of the incoherent line of method §6.3. `docs/ground-model.md` §C–E derives
//! it and documents the convergence of each integral.

mod bessel_k;
mod compliance_split;
mod cosine_product;
mod cross_track;
mod dimensionless_table;
mod discretisation;
mod node_sums;
mod receptance;
mod rigid_strip;
mod strip_panels;
#[cfg(test)]
mod tests;
mod vector_unit;

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use num_complex::Complex64;

use crate::domain::bands::Band;
use crate::domain::ground::LayeredGround;
use crate::domain::quadrature::integrate_adaptive_until;
use crate::domain::track::Track;

use cross_track::{CrossTrack, Footprint, Interface};
pub use discretisation::Discretisation;
pub use receptance::{MAX_SEPARATION_M, RailReceptanceTable, SEPARATION_STEP_M};

/// How the track and the ground are made to move together (docs/ground-model.md §D, §G).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum StripCoupling {
    /// A uniform vertical stress over the strip, its displacement matched to the track's as the
    /// width average (the displacement the uniform stress does work on, so energy and
    /// reciprocity are kept). Profile `nominal` v2's.
    Average,
    /// The same stress, the displacement matched at the centre line (Sheng et al. 1999).
    Centre,
    /// The strip moves as a rigid body across its width; the contact stress is solved for.
    /// Profile `nominal` v3's, and the default.
    #[default]
    RigidStrip,
    /// The load spreads from the rail seats through the ballast: two uniform strips under the
    /// rails, widened with depth (`BallastedTrack::spread_footprint`), one strip once they merge;
    /// the displacement averaged over them. Ballasted tracks only (`applies_to`).
    BallastSpread,
}

impl StripCoupling {
    /// Whether this coupling means anything on `track`, and why not: track `none` loads no
    /// strip, and only ballast spreads a load (a slab loads its strip directly). `Site` computes
    /// such a pair as the nearest meaningful one (a point load; `Average`).
    pub fn applies_to(self, track: &Track) -> Result<(), &'static str> {
        match (self, track) {
            (_, Track::None) => Err("does not apply to track none, which loads no strip"),
            (StripCoupling::BallastSpread, Track::Slab(_)) => {
                Err("`ballast_spread` needs a ballasted track; a slab loads its strip directly")
            }
            _ => Ok(()),
        }
    }
}

/// How a band value is formed from single frequencies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BandAveraging {
    /// Mean of |TM_L|² over this many frequencies, the midpoints of equal parts of the band's
    /// width: the band level a white (flat) excitation would give, ∫|TM_L|²df / Δf.
    Energy { frequencies_per_band: usize },
    /// The exact centre frequency only.
    Centre,
}

impl BandAveraging {
    pub const DEFAULT_FREQUENCIES_PER_BAND: usize = 5;
    pub const MAX_FREQUENCIES_PER_BAND: usize = 16;

    /// The frequencies in Hz a band is evaluated at.
    pub fn frequencies_hz(self, band: Band) -> Vec<f64> {
        match self {
            BandAveraging::Centre => vec![band.centre_hz()],
            BandAveraging::Energy {
                frequencies_per_band: n,
            } => {
                let (low, high) = (band.lower_edge_hz(), band.upper_edge_hz());
                (0..n)
                    .map(|i| low + (high - low) * (i as f64 + 0.5) / n as f64)
                    .collect()
            }
        }
    }
}

impl Default for BandAveraging {
    fn default() -> Self {
        BandAveraging::Energy {
            frequencies_per_band: Self::DEFAULT_FREQUENCIES_PER_BAND,
        }
    }
}

/// A site: track, ground and how they are coupled.
#[derive(Clone, Debug, PartialEq)]
pub struct Site {
    pub track: Track,
    pub ground: LayeredGround,
    pub coupling: StripCoupling,
}

/// The model's answer at one frequency.
#[derive(Clone, Debug, PartialEq)]
pub struct FrequencyResponse {
    pub frequency_hz: f64,
    /// |TM_L| in (m/s)/(N/√m), one per receiver distance.
    pub line_transfer_mobility: Vec<f64>,
    /// Rail displacement at the load per unit load, m/N; none without a track.
    pub rail_receptance_m_per_n: Option<Complex64>,
    /// Whether the adaptive along-track integral met its tolerance and the interface was
    /// resolved (a rigid strip's stress basis beyond κa = 30 is not).
    pub converged: bool,
    pub integrand_evaluations: usize,
}

/// Seconds per k_y node per receiver (and per strip) per along-track evaluation, and per point of
/// the compliance table per layer, on the machine of BENCHMARKS.md (one thread), with the number
/// of along-track evaluations a frequency typically takes; calibrated on the half-space and
/// three-layer benchmarks (`estimate_is_calibrated_on_the_benchmarks`). Speed-ups (the table
/// lookup inlined, the coarse k_y rule beyond 2 ω/c_s,min) took the half-space benchmark's time
/// ×0.76 and the 16 m one's ×0.64 side by side: 7.7e-9 before. The three constants (and the
/// growth's e-fold, 2 before) were refitted on six kinds of site, cold, one thread
/// (`cargo bench --bench cost_estimate`, 2026-12-24: the estimate was 3.4–12.8× the time taken,
/// now 0.78–1.45×): the third round of speed-ups had made the sums about five times faster, and
/// a homogeneous ground's tables are shared by every frequency; 5.8e-9 and 6.9e-7 (one constant
/// for both kinds of table) before.
const SECONDS_PER_NODE_EVALUATION: f64 = 1.1e-9;
const SECONDS_PER_TABLE_POINT_PER_LAYER: f64 = 5.0e-7;
/// A homogeneous ground's table is one dimensionless table shared by every frequency and every
/// soil of its speed ratio and damping, rescaled: its points cost less than a layered ground's,
/// computed at each frequency.
const SECONDS_PER_SHARED_TABLE_POINT: f64 = 2.0e-7;
const TYPICAL_ALONG_TRACK_EVALUATIONS: f64 = 250.0;
/// Attenuation exponent of the farthest receiver (ζ·ω·y/c_s) up to which the typical count holds.
const ATTENUATION_BEFORE_GROWTH: f64 = 8.0;
/// Growth of the evaluations beyond it: e-fold per this much attenuation (2 before the refit on
/// six kinds of site: 12.8× the time taken on a soft, damped soil at 32 m).
const ATTENUATION_PER_E_FOLD: f64 = 4.0;
/// A bisection evaluates two 15-node intervals.
const EVALUATIONS_PER_INTERVAL: f64 = 30.0;
/// The rigid strip's cost over a uniform stress's, per along-track evaluation: its Galerkin
/// matrix and solve (`cargo bench --bench track_ground -- coupling`, 2026-12-17: 1.3–1.7× for
/// TM_L at three distances, 1.7–1.8× at one, 1.1–1.3× for the rail receptance; 2026-12-21,
/// after a round of speed-ups that sped the uniform stress's k_y sums more than the Galerkin
/// matrix: 1.9× at 16 m, 475 against 248 ms; later that day the rigid strip's product rules
/// beyond the poles made it as cheap as the uniform stress: 129 against 137 ms at three
/// distances; the third round of speed-ups, the rigid strip's sums laid out for the vector unit:
/// 218 against 324 ms, ×0.67, in one run on a loaded machine, but kept at 1.0: an estimate errs
/// on the side of refusing, and the pace ledger scales it to the machine after the first
/// computation).
const RIGID_STRIP_COST_FACTOR: f64 = 1.0;

/// The parts of a cost estimate, single-thread seconds ([`Site::estimated_parts`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EstimateParts {
    /// The cross-track sums at the typical number of along-track evaluations.
    pub typical_s: f64,
    /// What the growth of the evaluations with the farthest receiver's attenuation adds.
    pub growth_s: f64,
    /// The compliance tables.
    pub tables_s: f64,
}

/// The along-track integration was stopped because its deadline passed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the track–ground computation passed its deadline")]
pub struct DeadlinePassed;

impl Site {
    /// The interface the coupling option makes of this track.
    fn interface(&self) -> Interface {
        let width_m = self.track.strip_width_m();
        let strip = |centre| Interface::Uniform {
            footprint: Footprint::Strip { width_m },
            centre,
        };
        match (self.coupling, &self.track) {
            (StripCoupling::Centre, _) => strip(true),
            (StripCoupling::RigidStrip, _) if width_m > 0.0 => Interface::Rigid {
                half_width_m: 0.5 * width_m,
            },
            (StripCoupling::BallastSpread, Track::Ballasted(track)) => {
                let (spacing_m, width_m) = track.spread_footprint();
                Interface::Uniform {
                    footprint: if width_m >= spacing_m {
                        Footprint::Strip {
                            width_m: spacing_m + width_m,
                        }
                    } else {
                        Footprint::RailSeats { spacing_m, width_m }
                    },
                    centre: false,
                }
            }
            _ => strip(false),
        }
    }

    /// Where the along-track integral ends: beyond the surface waves, the decay of e^{−k_x d} at
    /// the nearest receiver's distance d to the strip, and the rail's wavenumbers.
    fn along_track_reach(&self, omega: f64, distances_m: &[f64], disc: &Discretisation) -> f64 {
        let k_slow = omega / self.ground.slowest_s_wave_m_s();
        let half_width = 0.5 * self.interface().overall_width_m();
        let nearest = distances_m
            .iter()
            .map(|&y| (y - half_width).max(1.0))
            .fold(f64::INFINITY, f64::min);
        (disc.max_wavenumber_factor * k_slow)
            .max(disc.decay_lengths / nearest)
            .max(disc.rail_reach * self.track.rail_wavenumber_rad_m(omega))
    }

    /// A rough single-thread cost of `predict` at these frequencies, in seconds on the benchmark
    /// machine, from the sizes of its grids (exact) and a typical number of along-track
    /// evaluations (an average): for refusing requests that would run for minutes.
    pub fn estimated_seconds(
        &self,
        bands: &[Band],
        distances_m: &[f64],
        averaging: BandAveraging,
        disc: &Discretisation,
    ) -> f64 {
        bands
            .iter()
            .flat_map(|&band| averaging.frequencies_hz(band))
            .map(|f| self.frequency_estimated_seconds(f, distances_m, disc))
            .sum()
    }

    /// The along-track integrand evaluations one frequency is expected to need: a typical 250
    /// until the farthest receiver's field is attenuated by more than e^−8 (A = ζ·ω·y/c_s > 8),
    /// then growing exponentially in A up to the interval budget, as measured on soils of
    /// 50–400 m/s and damping ratios 0.01–0.1 at 16–98 m (`BENCHMARKS.md`): the integral of a
    /// field 70 dB down needs ever finer resolution of its cancellations.
    fn along_track_evaluations(
        &self,
        omega: f64,
        distances_m: &[f64],
        disc: &Discretisation,
    ) -> f64 {
        let farthest = distances_m.iter().fold(0.0f64, |a, &y| a.max(y.abs()));
        let damping = self.ground.largest_damping_ratio();
        let attenuation = damping * omega * farthest / self.ground.slowest_s_wave_m_s();
        let growth = ((attenuation - ATTENUATION_BEFORE_GROWTH) / ATTENUATION_PER_E_FOLD).exp();
        (TYPICAL_ALONG_TRACK_EVALUATIONS * growth.max(1.0))
            .min(EVALUATIONS_PER_INTERVAL * disc.max_intervals as f64)
    }

    /// [`Site::estimated_seconds`] in its three parts, summed over the frequencies: the
    /// cross-track sums at the typical number of along-track evaluations, what the growth of
    /// that number with attenuation adds, and the compliance tables (the cost estimate's
    /// bench fits its constants on them).
    pub fn estimated_parts(
        &self,
        bands: &[Band],
        distances_m: &[f64],
        averaging: BandAveraging,
        disc: &Discretisation,
    ) -> EstimateParts {
        bands
            .iter()
            .flat_map(|&band| averaging.frequencies_hz(band))
            .map(|f| self.frequency_estimated_parts(f, distances_m, disc))
            .fold(EstimateParts::default(), |sum, part| EstimateParts {
                typical_s: sum.typical_s + part.typical_s,
                growth_s: sum.growth_s + part.growth_s,
                tables_s: sum.tables_s + part.tables_s,
            })
    }

    /// [`Site::estimated_seconds`] at one frequency.
    fn frequency_estimated_seconds(
        &self,
        frequency_hz: f64,
        distances_m: &[f64],
        disc: &Discretisation,
    ) -> f64 {
        let parts = self.frequency_estimated_parts(frequency_hz, distances_m, disc);
        parts.typical_s + parts.growth_s + parts.tables_s
    }

    fn frequency_estimated_parts(
        &self,
        frequency_hz: f64,
        distances_m: &[f64],
        disc: &Discretisation,
    ) -> EstimateParts {
        let layers = self.ground.layers().len() as f64;
        let omega = 2.0 * std::f64::consts::PI * frequency_hz;
        let grids = cross_track::Grids::new(
            &self.ground,
            omega,
            self.interface().overall_width_m(),
            distances_m,
            self.along_track_reach(omega, distances_m, disc),
            disc,
        );
        let coupling_factor = match self.interface() {
            Interface::Rigid { .. } => RIGID_STRIP_COST_FACTOR,
            Interface::Uniform { .. } => 1.0,
        };
        let per_evaluation = grids.cross_track_nodes() as f64
            * (distances_m.len() + 1) as f64
            * SECONDS_PER_NODE_EVALUATION
            * coupling_factor;
        let evaluations = self.along_track_evaluations(omega, distances_m, disc);
        let typical = evaluations.min(TYPICAL_ALONG_TRACK_EVALUATIONS);
        EstimateParts {
            typical_s: per_evaluation * typical,
            growth_s: per_evaluation * (evaluations - typical),
            tables_s: grids.table_points() as f64
                * (layers + 1.0)
                * if layers == 0.0 {
                    SECONDS_PER_SHARED_TABLE_POINT
                } else {
                    SECONDS_PER_TABLE_POINT_PER_LAYER
                },
        }
    }

    /// Solves the model at one frequency for receivers at `distances_m` (perpendicular to the
    /// track centre line, on the surface; either side, the sign does not matter).
    pub fn respond(
        &self,
        frequency_hz: f64,
        distances_m: &[f64],
        disc: &Discretisation,
    ) -> FrequencyResponse {
        self.respond_until(frequency_hz, distances_m, disc, None)
            .expect("no deadline")
    }

    /// [`Site::respond`] that gives up (`None`) once `deadline` has passed, also in the middle of
    /// the frequency's along-track integral.
    pub fn respond_until(
        &self,
        frequency_hz: f64,
        distances_m: &[f64],
        disc: &Discretisation,
        deadline: Option<Instant>,
    ) -> Option<FrequencyResponse> {
        let distances: Vec<f64> = distances_m.iter().map(|y| y.abs()).collect();
        let distances_m = distances.as_slice();
        let omega = 2.0 * std::f64::consts::PI * frequency_hz;
        let k_slow = omega / self.ground.slowest_s_wave_m_s();
        let k_fast = omega / self.ground.fastest_s_wave_m_s();
        let rail_k = self.track.rail_wavenumber_rad_m(omega);
        let max_along = self.along_track_reach(omega, distances_m, disc);
        let cross = CrossTrack::new(
            &self.ground,
            omega,
            self.interface(),
            distances_m,
            max_along,
            disc,
        );

        let receivers = distances_m.len();
        let has_rail = !matches!(self.track, Track::None);
        let components = receivers + if has_rail { 2 } else { 0 };
        let mut displacement = vec![Complex64::ZERO; receivers];
        let mut integrand = |k_x: f64, out: &mut [f64]| {
            let strip = cross.evaluate(k_x, &mut displacement);
            let response = self.track.respond(k_x, omega, strip);
            for (d, u) in displacement.iter().enumerate() {
                // ṽ = iω·F·ũ; the 1/π is (1/2π) times the two symmetric halves of the k_x axis.
                out[d] = (omega * response.ground_force * u).norm_sqr() / std::f64::consts::PI;
            }
            if let Some(w) = response.rail_displacement {
                out[receivers] = w.re / std::f64::consts::PI;
                out[receivers + 1] = w.im / std::f64::consts::PI;
            }
        };
        // A scale for the receptance's absolute tolerance: its k_x = 0 value over the rail's reach.
        let mut at_zero = vec![0.0; components];
        integrand(0.0, &mut at_zero);
        let receptance_scale = if has_rail {
            (at_zero[receivers].hypot(at_zero[receivers + 1])) * rail_k.max(k_slow)
        } else {
            0.0
        };
        let absolute: Vec<f64> = (0..components)
            .map(|c| {
                if c < receivers {
                    0.0
                } else {
                    disc.along_track_tolerance * receptance_scale
                }
            })
            .collect();
        let mut breakpoints: Vec<f64> = vec![
            0.0,
            0.8 * k_fast,
            1.2 * k_slow,
            2.0 * k_slow,
            rail_k,
            2.0 * rail_k,
            max_along,
        ]
        .into_iter()
        .filter(|&k| k >= 0.0 && k <= max_along)
        .collect();
        breakpoints.sort_by(f64::total_cmp);
        breakpoints.dedup_by(|a, b| (*a - *b).abs() < 1e-12 * max_along);
        let result = integrate_adaptive_until(
            integrand,
            components,
            &breakpoints,
            disc.along_track_tolerance,
            &absolute,
            disc.max_intervals,
            deadline,
        )?;

        let rail_receptance_m_per_n = self.track.rail().map(|rail| {
            // Beyond max_along the rail is a free beam: ∫_K^∞ dk/(EI k⁴) = 1/(3 EI K³).
            let ei = 2.0 * rail.bending_stiffness_n_m2 * Complex64::new(1.0, rail.loss_factor);
            let tail = 1.0 / (3.0 * ei * max_along.powi(3)) / std::f64::consts::PI;
            Complex64::new(result.values[receivers], result.values[receivers + 1]) + tail
        });
        Some(FrequencyResponse {
            frequency_hz,
            line_transfer_mobility: result.values[..receivers]
                .iter()
                .map(|p| p.max(0.0).sqrt())
                .collect(),
            rail_receptance_m_per_n,
            converged: result.converged && cross.resolved,
            integrand_evaluations: result.evaluations + 1,
        })
    }

    /// TM_L in dB re 1 (m/s)/(N/√m) per band and distance, with every frequency's response,
    /// spread over `threads` threads (frequencies are independent). With a `deadline`, each thread
    /// stops before its next frequency once it has passed, and the whole is an error.
    pub fn predict(
        &self,
        bands: &[Band],
        distances_m: &[f64],
        averaging: BandAveraging,
        disc: &Discretisation,
        threads: usize,
        deadline: Option<Instant>,
    ) -> Result<Prediction, DeadlinePassed> {
        let started = Instant::now();
        let plan: Vec<(usize, f64)> = bands
            .iter()
            .enumerate()
            .flat_map(|(b, &band)| {
                averaging
                    .frequencies_hz(band)
                    .into_iter()
                    .map(move |f| (b, f))
            })
            .collect();
        let frequencies: Vec<f64> = plan.iter().map(|&(_, f)| f).collect();
        let responses = map_frequencies(&frequencies, threads, deadline, |f| {
            self.respond_until(f, distances_m, disc, deadline)
        })?;

        let band_levels = bands
            .iter()
            .enumerate()
            .map(|(b, &band)| {
                let members: Vec<&FrequencyResponse> = plan
                    .iter()
                    .zip(&responses)
                    .filter(|((owner, _), _)| *owner == b)
                    .map(|(_, r)| r)
                    .collect();
                let levels_db = (0..distances_m.len())
                    .map(|d| {
                        let power = members
                            .iter()
                            .map(|r| r.line_transfer_mobility[d].powi(2))
                            .sum::<f64>()
                            / members.len() as f64;
                        10.0 * power.log10()
                    })
                    .collect();
                (band, levels_db)
            })
            .collect();
        Ok(Prediction {
            band_levels,
            responses,
            computation_time: started.elapsed(),
        })
    }
}

/// `compute` at every frequency, in their order, spread over `threads` threads. The threads take
/// the next frequency from a shared queue, the costliest (highest) first, so they finish together
/// however the costs fall and whatever else the machine runs (longest processing time first:
/// the last frequency taken is among the cheapest). With a `deadline`, each
/// thread stops before its next frequency once it has passed (and `compute` may give up within
/// one, answering `None`), and the whole is an error. The frequencies are counted into the
/// calling thread's [`crate::domain::progress`], whose cancelling stops them as the deadline does.
pub(crate) fn map_frequencies<T: Send>(
    frequencies: &[f64],
    threads: usize,
    deadline: Option<Instant>,
    compute: impl Fn(f64) -> Option<T> + Sync,
) -> Result<Vec<T>, DeadlinePassed> {
    let threads = threads.clamp(1, frequencies.len().max(1));
    let compute = &compute;
    // The progress of the thread that asks is counted into by the threads that compute.
    let progress = crate::domain::progress::current();
    if let Some(progress) = &progress {
        progress.plan(frequencies.len());
    }
    let progress = progress.as_deref();
    if !crate::domain::progress::held_for_tests(deadline, progress) {
        return Err(DeadlinePassed);
    }
    let mut order: Vec<usize> = (0..frequencies.len()).collect();
    order.sort_by(|&a, &b| frequencies[b].total_cmp(&frequencies[a]));
    let (order, next) = (&order, &AtomicUsize::new(0));
    let per_thread: Result<Vec<Vec<(usize, T)>>, DeadlinePassed> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|_| {
                scope.spawn(move || {
                    std::iter::from_fn(|| order.get(next.fetch_add(1, Ordering::Relaxed)))
                        .map(|&i| {
                            // A cancelled job stops as one past its deadline does.
                            if deadline.is_some_and(|d| Instant::now() > d)
                                || progress.is_some_and(|p| p.is_cancelled())
                            {
                                return Err(DeadlinePassed);
                            }
                            let response = compute(frequencies[i])
                                .map(|r| (i, r))
                                .ok_or(DeadlinePassed);
                            if let Some(progress) = progress {
                                progress.frequency_done();
                            }
                            response
                        })
                        .collect::<Result<Vec<_>, _>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("the track–ground model does not panic"))
            .collect()
    });
    let mut results: Vec<(usize, T)> = per_thread?.into_iter().flatten().collect();
    results.sort_by_key(|(i, _)| *i);
    Ok(results.into_iter().map(|(_, r)| r).collect())
}

/// TM_L per band and receiver, and the single-frequency responses they were formed from.
#[derive(Clone, Debug, PartialEq)]
pub struct Prediction {
    /// Per band: TM_L in dB re 1 (m/s)/(N/√m), one per receiver distance.
    pub band_levels: Vec<(Band, Vec<f64>)>,
    pub responses: Vec<FrequencyResponse>,
    pub computation_time: Duration,
}
