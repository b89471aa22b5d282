//! The rail receptance of a site between two points of the rail, as a function of their
//! separation: what couples the axles of a train through the track (the off-diagonal terms of the
//! track's receptance matrix at the wheels).
//!
//! For an invariant track, the rail displacement at a separation x from a unit load is the
//! inverse Fourier transform of the along-track spectrum w̃(k_x), which is even in k_x:
//!
//! ```text
//! α_T(x) = (1/2π) ∫ w̃(k_x) e^{i k_x x} dk_x = (1/π) ∫₀^∞ w̃(k_x) cos(k_x x) dk_x.
//! ```
//!
//! One adaptive integration per frequency resolves w̃ (its poles and the oscillation of cos(k_x x)
//! up to the largest separation, through a few probe separations); every separation of a grid is
//! then summed over the same nodes. So the table is per site, whatever vehicle runs on it.

use std::collections::HashMap;
use std::time::Instant;

use num_complex::Complex64;

use super::cross_track::CrossTrack;
use super::{BandAveraging, DeadlinePassed, Discretisation, Site, map_frequencies};
use crate::domain::bands::Band;
use crate::domain::quadrature::{integrate_adaptive, kronrod_nodes};

/// Step of the separation grid, m. A twentieth of the shortest Rayleigh wavelength that matters
/// (0.75 m at 250 Hz on the medium soil) keeps linear interpolation within a few per cent of the
/// ground-borne part, which is itself small against the rail's near field at such frequencies.
pub const SEPARATION_STEP_M: f64 = 0.05;

/// Largest separation tabulated, m: every axle of a vehicle (bogie centres up to about 20 m plus
/// the wheelbase) and the nearest axles of its neighbours. Farther couplings are left out.
pub const MAX_SEPARATION_M: f64 = 30.0;

/// The rail receptance α_T(x) in m/N per frequency on a grid of separations.
#[derive(Clone, Debug, PartialEq)]
pub struct RailReceptanceTable {
    /// The frequencies, in band order and within a band ascending (as `BandAveraging` gives).
    pub frequencies: Vec<(Band, f64)>,
    /// Per frequency: α_T at separations m·SEPARATION_STEP_M, m = 0…(MAX/STEP).
    values: Vec<Vec<Complex64>>,
    /// Per frequency: whether the adaptive integration met its tolerance.
    pub converged: Vec<bool>,
    pub computation_seconds: f64,
}

impl RailReceptanceTable {
    /// α_T at a separation (either sign), linearly interpolated on the grid; None beyond
    /// `MAX_SEPARATION_M`.
    pub fn at(&self, frequency_index: usize, separation_m: f64) -> Option<Complex64> {
        let x = separation_m.abs() / SEPARATION_STEP_M;
        let row = &self.values[frequency_index];
        let below = x.floor() as usize;
        if below + 1 >= row.len() {
            return (below + 1 == row.len() && x == below as f64).then(|| row[below]);
        }
        let t = x - below as f64;
        Some(row[below] * (1.0 - t) + row[below + 1] * t)
    }

    /// A table from a closed form α_T(f, x) in m/N (an analytic track such as a beam on a Winkler
    /// foundation): for checks of what uses the table against known results.
    pub fn from_fn(frequencies: Vec<(Band, f64)>, alpha: impl Fn(f64, f64) -> Complex64) -> Self {
        let count = (MAX_SEPARATION_M / SEPARATION_STEP_M).round() as usize + 1;
        let values = frequencies
            .iter()
            .map(|&(_, f)| {
                (0..count)
                    .map(|m| alpha(f, m as f64 * SEPARATION_STEP_M))
                    .collect()
            })
            .collect();
        Self {
            converged: vec![true; frequencies.len()],
            frequencies,
            values,
            computation_seconds: 0.0,
        }
    }

    /// The point receptance α_T(0) at each frequency.
    pub fn point(&self, frequency_index: usize) -> Complex64 {
        self.values[frequency_index][0]
    }

    /// α_T at every grid separation at one frequency: what the model store keeps (bit for bit).
    pub fn row(&self, frequency_index: usize) -> &[Complex64] {
        &self.values[frequency_index]
    }
}

/// α_T(x_m) at the grid separations from w̃(k_x): w̃ alone resolved by one adaptive
/// integration (as the point receptance needs), then on each of its final intervals the
/// degree-14 polynomial through its 15 Kronrod samples (barycentric form) integrated against
/// cos(k_x x_m) on sub-panels of at most [`PERIODS_PER_SUB_PANEL`] periods at the largest
/// separation: a product rule in the manner of Filon's, so the oscillation costs no evaluations
/// of w̃ (a fifth of the evaluations of resolving cos(k_x x) through probe separations,
/// as before; the two ways agree within 2.3e-4 of the point receptance at every separation,
/// mostly within 3e-5, on the nominal site from 1 to 250 Hz). `reach` ends the
/// integral (the rail is a free beam beyond it: its tail ∫_K^∞ dk/(EI k⁴) is added at x = 0,
/// negligible elsewhere).
pub(super) fn receptance_grid(
    mut rail_displacement: impl FnMut(f64) -> Complex64,
    breakpoints: &[f64],
    reach: f64,
    scale_wavenumber: f64,
    bending_stiffness: Complex64,
    tolerance: f64,
    max_intervals: usize,
) -> (Vec<Complex64>, bool) {
    let count = (MAX_SEPARATION_M / SEPARATION_STEP_M).round() as usize + 1;
    let mut samples: HashMap<u64, Complex64> = HashMap::new();
    let mut integrand = |k: f64, out: &mut [f64]| {
        let w = *samples
            .entry(k.to_bits())
            .or_insert_with(|| rail_displacement(k));
        out[0] = w.re / std::f64::consts::PI;
        out[1] = w.im / std::f64::consts::PI;
    };
    // The point receptance's scale, |w̃(0)| over the wavenumbers that carry it, sets the absolute
    // tolerance: couplings orders smaller than the point receptance need not be resolved to
    // their own relative tolerance.
    let mut at_zero = [0.0; 2];
    integrand(0.0, &mut at_zero);
    let scale = at_zero[0].hypot(at_zero[1]) * scale_wavenumber;
    let absolute = [tolerance * scale; 2];
    let result = integrate_adaptive(
        &mut integrand,
        2,
        breakpoints,
        tolerance,
        &absolute,
        max_intervals,
    );

    let interpolation = KronrodInterpolation::new();
    let mut grid = vec![Complex64::ZERO; count];
    let sub_panel_width = PERIODS_PER_SUB_PANEL * 2.0 * std::f64::consts::PI / MAX_SEPARATION_M;
    let mut values = [Complex64::ZERO; 15];
    let mut terms: Vec<(Complex64, f64)> = Vec::with_capacity(15);
    for &(a, b) in &result.intervals {
        for (value, (k, _, _)) in values.iter_mut().zip(kronrod_nodes(a, b)) {
            *value = *samples
                .entry(k.to_bits())
                .or_insert_with(|| rail_displacement(k));
        }
        let panels = ((b - a) / sub_panel_width).ceil().max(1.0) as usize;
        let width = (b - a) / panels as f64;
        for panel in 0..panels {
            let lo = a + panel as f64 * width;
            let hi = if panel + 1 == panels { b } else { lo + width };
            terms.clear();
            terms.extend(kronrod_nodes(lo, hi).map(|(k, weight, _)| {
                let t = (2.0 * k - (a + b)) / (b - a);
                (
                    interpolation.at(&values, t) * weight / std::f64::consts::PI,
                    k,
                )
            }));
            add_cosines(&mut grid, &terms);
        }
    }
    grid[0] += 1.0 / (3.0 * bending_stiffness * reach.powi(3)) / std::f64::consts::PI;
    (grid, result.converged)
}

/// Periods of cos(k_x·MAX_SEPARATION_M) per 15-point Kronrod sub-panel of the grid sums: its
/// error on two periods of a cosine is below 1e-8.
const PERIODS_PER_SUB_PANEL: f64 = 2.0;

/// Σ weighted·cos(k·m·step) over `terms` (weighted, k) added to every grid separation m, by
/// rotation: e^{ik·step} to the m-th power. Four terms at a time, whose rotations are
/// independent, so the processor overlaps them.
fn add_cosines(grid: &mut [Complex64], terms: &[(Complex64, f64)]) {
    const LANES: usize = 4;
    for chunk in terms.chunks(LANES) {
        let mut weighted = [Complex64::ZERO; LANES];
        let mut rotation = [Complex64::ONE; LANES];
        for (lane, &(w, k)) in chunk.iter().enumerate() {
            weighted[lane] = w;
            rotation[lane] = Complex64::from_polar(1.0, k * SEPARATION_STEP_M);
        }
        let mut phase = [Complex64::ONE; LANES];
        for value in grid.iter_mut() {
            for lane in 0..LANES {
                *value += weighted[lane] * phase[lane].re;
                phase[lane] *= rotation[lane];
            }
        }
    }
}

/// Barycentric Lagrange interpolation through the 15 Kronrod nodes of [−1, 1], in the order
/// [`kronrod_nodes`] gives them (Berrut & Trefethen, SIAM Review 46, 2004, eq. 4.2).
struct KronrodInterpolation {
    nodes: [f64; 15],
    weights: [f64; 15],
}

impl KronrodInterpolation {
    fn new() -> Self {
        let mut nodes = [0.0; 15];
        for (node, (t, _, _)) in nodes.iter_mut().zip(kronrod_nodes(-1.0, 1.0)) {
            *node = t;
        }
        let mut weights = [0.0; 15];
        for (i, weight) in weights.iter_mut().enumerate() {
            *weight = 1.0
                / (0..15)
                    .filter(|&j| j != i)
                    .map(|j| nodes[i] - nodes[j])
                    .product::<f64>();
        }
        Self { nodes, weights }
    }

    /// The interpolant of `values` (at the nodes) at t ∈ [−1, 1].
    fn at(&self, values: &[Complex64; 15], t: f64) -> Complex64 {
        let mut numerator = Complex64::ZERO;
        let mut denominator = 0.0;
        for ((&node, &weight), &value) in self.nodes.iter().zip(&self.weights).zip(values) {
            let difference = t - node;
            if difference == 0.0 {
                return value;
            }
            let term = weight / difference;
            numerator += value * term;
            denominator += term;
        }
        numerator / denominator
    }
}

/// A receptance table costs this many times what `Site::estimated_seconds` gives for the same
/// frequencies without receivers: its integral resolves w̃ alone (90–330 evaluations per
/// frequency, about the responses' typical count), many of them beyond 2 ω/c_s,min where the
/// k_y rule is coarse, and the grid sums cost no evaluations. Measured on five sites of the paper
/// (nominal, soft pads, slab, soft and stiff soil), single thread, on the quiet machine of
/// BENCHMARKS.md (`cargo bench --bench track_ground -- rail_receptance`, 2026-12-21):
/// 0.47–0.56 s, where 0.7 (first set on a loaded machine) estimated 0.65–0.90 of it; 1.0 reads
/// 0.93–1.29 of it, the side a refusal threshold should err on. After the second round of speed-ups
/// (the same bench, later that day: 0.24–0.29 s) 1.0 read 1.15–2.07 of it and 0.8 reads
/// 0.92–1.66.
const RECEPTANCE_COST_FACTOR: f64 = 0.8;

impl Site {
    /// A rough single-thread cost of `rail_receptance_table` in seconds, for refusing requests
    /// that would run for minutes.
    pub fn estimated_receptance_seconds(
        &self,
        bands: &[Band],
        averaging: BandAveraging,
        disc: &Discretisation,
    ) -> f64 {
        RECEPTANCE_COST_FACTOR * self.estimated_seconds(bands, &[], averaging, disc)
    }

    /// The rail receptance table of this site at the frequencies of `bands` under `averaging`,
    /// spread over `threads` threads; with a `deadline`, stopped before the next frequency once
    /// it has passed. None for a site without a track (no rail to run on).
    pub fn rail_receptance_table(
        &self,
        bands: &[Band],
        averaging: BandAveraging,
        disc: &Discretisation,
        threads: usize,
        deadline: Option<Instant>,
    ) -> Result<Option<RailReceptanceTable>, DeadlinePassed> {
        let Some(rail) = self.track.rail() else {
            return Ok(None);
        };
        let started = Instant::now();
        let bending_stiffness =
            2.0 * rail.bending_stiffness_n_m2 * Complex64::new(1.0, rail.loss_factor);
        let frequencies: Vec<(Band, f64)> = bands
            .iter()
            .flat_map(|&band| {
                averaging
                    .frequencies_hz(band)
                    .into_iter()
                    .map(move |f| (band, f))
            })
            .collect();
        let plan: Vec<f64> = frequencies.iter().map(|&(_, f)| f).collect();
        let rows = map_frequencies(&plan, threads, deadline, |f| {
            Some(self.receptance_row(f, bending_stiffness, disc))
        })?;
        let (values, converged) = rows.into_iter().unzip();
        Ok(Some(RailReceptanceTable {
            frequencies,
            values,
            converged,
            computation_seconds: started.elapsed().as_secs_f64(),
        }))
    }

    fn receptance_row(
        &self,
        frequency_hz: f64,
        bending_stiffness: Complex64,
        disc: &Discretisation,
    ) -> (Vec<Complex64>, bool) {
        let omega = 2.0 * std::f64::consts::PI * frequency_hz;
        let k_slow = omega / self.ground.slowest_s_wave_m_s();
        let k_fast = omega / self.ground.fastest_s_wave_m_s();
        let rail_k = self.track.rail_wavenumber_rad_m(omega);
        let reach = self.along_track_reach(omega, &[], disc);
        let cross = CrossTrack::new(&self.ground, omega, self.interface(), &[], reach, disc);
        let breakpoints = receptance_breakpoints(
            reach,
            &[
                0.8 * k_fast,
                1.2 * k_slow,
                2.0 * k_slow,
                rail_k,
                2.0 * rail_k,
            ],
        );
        let track = self.track;
        let (grid, converged) = receptance_grid(
            |k| {
                let strip = cross.evaluate(k, &mut []);
                track
                    .respond(k, omega, strip)
                    .rail_displacement
                    .unwrap_or(Complex64::ZERO)
            },
            &breakpoints,
            reach,
            rail_k.max(k_slow),
            bending_stiffness,
            disc.along_track_tolerance,
            disc.max_intervals,
        );
        (grid, converged && cross.resolved)
    }
}

/// Breakpoints of the receptance integral: where the integrand changes scale (as for the
/// responses' along-track integral); the oscillation of cos(k_x x) is left to the product rule.
pub(super) fn receptance_breakpoints(reach: f64, scales: &[f64]) -> Vec<f64> {
    let mut points: Vec<f64> = scales
        .iter()
        .copied()
        .chain([0.0, reach])
        .filter(|&k| (0.0..=reach).contains(&k))
        .collect();
    points.sort_by(f64::total_cmp);
    points.dedup_by(|a, b| (*a - *b).abs() < 1e-12 * reach);
    points
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::track::{SlabTrack, Track, winkler_beam_transfer_receptance};

    /// On a rigid foundation the slab track is a rail on its fasteners, a Winkler beam, whose
    /// transfer receptance at any separation is known by residues.
    #[test]
    fn on_a_rigid_foundation_every_separation_is_the_winkler_beam_one() {
        let slab = SlabTrack::table2();
        let track = Track::Slab(slab);
        let rail = slab.rail;
        let ei = 2.0 * rail.bending_stiffness_n_m2 * Complex64::new(1.0, rail.loss_factor);
        let mass = 2.0 * rail.mass_kg_m;
        let fastener = 2.0 * slab.fastener_stiffness_n_m / slab.fastener_spacing_m
            * Complex64::new(1.0, slab.fastener_loss_factor);
        for f in [5.0, 63.0, 250.0] {
            let omega = 2.0 * std::f64::consts::PI * f;
            let disc = Discretisation::default();
            let rail_k = track.rail_wavenumber_rad_m(omega);
            let reach = disc.rail_reach * rail_k;
            let (grid, converged) = receptance_grid(
                |k| {
                    track
                        .respond(k, omega, Complex64::ZERO)
                        .rail_displacement
                        .unwrap()
                },
                &receptance_breakpoints(reach, &[rail_k, 2.0 * rail_k]),
                reach,
                rail_k,
                ei,
                1e-6,
                2000,
            );
            assert!(converged, "{f} Hz");
            let point = winkler_beam_transfer_receptance(ei, mass, fastener, omega, 0.0);
            for x in [0.0, 1.25, 2.5, 7.5, 20.0] {
                let analytic = winkler_beam_transfer_receptance(ei, mass, fastener, omega, x);
                let numeric = grid[(x / SEPARATION_STEP_M).round() as usize];
                assert!(
                    (numeric - analytic).norm() < 1e-4 * point.norm(),
                    "{f} Hz, {x} m: {numeric} against {analytic}"
                );
            }
        }
    }

    /// The nominal site (track on the medium soil): the default discretisation against one twice
    /// as fine with a tenfold tighter tolerance, at low, P2 and high frequencies.
    #[test]
    fn the_nominal_site_s_receptance_is_converged_at_every_separation() {
        let site = crate::domain::profile::nominal_v2_site().site;
        let bands: Vec<Band> = [0, 10, 17, 24]
            .into_iter()
            .filter_map(Band::from_index)
            .collect();
        let default_disc = Discretisation::default();
        let table = |disc: &Discretisation| {
            site.rail_receptance_table(&bands, BandAveraging::Centre, disc, 2, None)
                .expect("no deadline")
                .expect("a track")
        };
        let (coarse, fine) = (table(&default_disc), table(&default_disc.refined()));
        for (i, band) in bands.iter().enumerate() {
            assert!(coarse.converged[i] && fine.converged[i]);
            let point = fine.point(i).norm();
            for x in [0.0, 1.8, 2.56, 7.5, 19.0, 29.0] {
                let (a, b) = (coarse.at(i, x).unwrap(), fine.at(i, x).unwrap());
                assert!(
                    (a - b).norm() < 2e-3 * point,
                    "{band:?} at {x} m: {a} against {b}"
                );
            }
        }
    }

    #[test]
    fn interpolation_is_exact_on_the_grid_and_nothing_beyond_it() {
        let table = RailReceptanceTable {
            frequencies: vec![(Band::from_index(0).unwrap(), 1.0)],
            values: vec![
                (0..=(MAX_SEPARATION_M / SEPARATION_STEP_M).round() as usize)
                    .map(|m| Complex64::new(m as f64, -(m as f64)))
                    .collect(),
            ],
            converged: vec![true],
            computation_seconds: 0.0,
        };
        assert_eq!(table.at(0, 0.1), Some(Complex64::new(2.0, -2.0)));
        assert_eq!(table.at(0, -0.125), Some(Complex64::new(2.5, -2.5)));
        assert!(table.at(0, MAX_SEPARATION_M).is_some());
        assert_eq!(table.at(0, MAX_SEPARATION_M + 0.01), None);
    }
}
