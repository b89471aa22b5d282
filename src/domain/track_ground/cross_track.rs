//! The cross-track integrals of the 2.5-D model at one frequency (docs/ground-model.md §D):
//! for an along-track wavenumber k_x, the ground displacement at distance y per unit force per
//! metre on a strip of width b,
//!
//! ```text
//! ũ(k_x, y) = (1/π) ∫₀^∞ H(√(k_x² + k_y²)) · W(k_y) · cos(k_y y) dk_y,   W = sinc(k_y b/2),
//! ```
//!
//! and the strip's own compliance (W = sinc, y = 0, for the centre; W = sinc², y = 0, for the
//! width average). H is split into its two-term large-wavenumber asymptote A, whose cosine
//! transforms are Bessel K functions, and a remainder R = H − A decaying like k⁻⁵, integrated by
//! Gauss–Legendre panels on a grid shared by every k_x. R is tabulated once per frequency on a
//! fine uniform grid and interpolated (4-point Lagrange), so a layered ground costs no more per
//! node than a half-space.

use std::sync::Arc;

use num_complex::Complex64;

use crate::domain::ground::LayeredGround;
use crate::domain::ground::halfspace::compliance_asymptote;
use crate::domain::quadrature::Rule;

use super::compliance_split::{Asymptote, RemainderTable, receiver_weights};
use super::dimensionless_table::{TableGrid, remainder_values};
use super::discretisation::Discretisation;
use super::rigid_strip::{self, RigidStrip, StripRule};

/// The wavenumber grids at one frequency: the remainder table (fine, then coarse) and the k_y
/// panels (fine over the poles and branch points, then fine enough for cos(k_y y) at the farthest
/// receiver: a uniform stress's rule; a rigid strip's panels beyond the poles follow the
/// remainder alone, `strip_panels`).
pub(super) struct Grids {
    fine_end: f64,
    cross_max: f64,
    /// The remainder table's grid in units of k_slow, and its coarse points at this frequency.
    table: TableGrid,
    coarse_count: usize,
    fine_panel: f64,
    coarse_panel: f64,
}

impl Grids {
    pub(super) fn new(
        ground: &LayeredGround,
        omega: f64,
        strip_width_m: f64,
        distances_m: &[f64],
        max_along_track: f64,
        disc: &Discretisation,
    ) -> Self {
        let k_slow = omega / ground.slowest_s_wave_m_s();
        let k_fast = omega / ground.fastest_s_wave_m_s();
        // Surface-wave poles have half-widths of about β·k; the fastest sets the smallest.
        let pole_width = ground.least_damping_ratio() * 0.9 * k_fast;
        let fine_end = 1.5 * k_slow;
        let layer_reach = ground
            .thinnest_layer_m()
            .map_or(0.0, |h| disc.layer_decay_lengths / h);
        let cross_max = (disc.max_wavenumber_factor * k_slow).max(layer_reach);
        // The receivers' integrals go on beyond cross_max under a smooth taper.
        let max_wavenumber = (TAPER_END * cross_max).hypot(max_along_track);
        let table = table_grid(ground, disc);
        let coarse_count = ((max_wavenumber / k_slow - table.coarse_start) / table.coarse_step)
            .ceil()
            .max(0.0) as usize
            + 4;
        let farthest = distances_m.iter().copied().fold(strip_width_m, f64::max);
        let period = 2.0 * std::f64::consts::PI / farthest.max(1e-9);
        let oscillation_panel = period / disc.panels_per_period;
        Self {
            fine_end,
            cross_max,
            table,
            coarse_count,
            fine_panel: (pole_width / disc.panels_per_pole_width).min(oscillation_panel),
            coarse_panel: oscillation_panel.min(0.25 * k_slow),
        }
    }

    /// Points of the remainder table (each one compliance evaluation).
    pub(super) fn table_points(&self) -> usize {
        self.table.fine_count + self.coarse_count
    }

    /// Gauss nodes of the k_y rule (8 per panel), as `Rule::add_interval` makes them.
    pub(super) fn cross_track_nodes(&self) -> usize {
        let panels = |a: f64, b: f64, width: f64| {
            if b <= a {
                0
            } else {
                ((b - a) / width).ceil().max(1.0) as usize
            }
        };
        8 * (panels(0.0, self.fine_end, self.fine_panel)
            + panels(self.fine_end, TAPER_END * self.cross_max, self.coarse_panel))
    }
}

/// The remainder table's grid in units of the slowest shear wavenumber, the same at every
/// frequency: points per pole half-width β·k_fast up to just beyond 1.5 k_slow (three of the
/// stencil's points overlapping the coarse part), then per k_slow.
fn table_grid(ground: &LayeredGround, disc: &Discretisation) -> TableGrid {
    let fast_over_slow = ground.slowest_s_wave_m_s() / ground.fastest_s_wave_m_s();
    let fine_step =
        ground.least_damping_ratio() * 0.9 * fast_over_slow / disc.table_points_per_pole_width;
    let fine_count = (1.5 / fine_step).ceil() as usize + 4;
    TableGrid {
        fine_step,
        fine_count,
        coarse_start: (fine_count - 3) as f64 * fine_step,
        coarse_step: (1.0 / disc.table_points_per_pole_width).max(fine_step),
    }
}

/// How the load meets the ground, fully resolved from the track and the coupling option.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Interface {
    /// A uniform stress over `footprint`, the displacement matched as its average over the
    /// footprint (`centre: false`, Galerkin with the load's own shape) or at the centre line.
    Uniform { footprint: Footprint, centre: bool },
    /// A rigid strip of this half-width, its stress solved on as many basis functions as the
    /// frequency needs (`Discretisation::rigid_strip_min_terms`).
    Rigid { half_width_m: f64 },
}

/// Where a uniform stress acts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Footprint {
    /// One strip centred on the track (width 0: a point load).
    Strip { width_m: f64 },
    /// Two strips of `width_m` centred `spacing_m` apart, half the force on each.
    RailSeats { spacing_m: f64, width_m: f64 },
}

impl Footprint {
    /// Width of ground the footprint spans, from its outer edges.
    pub(super) fn overall_width_m(self) -> f64 {
        match self {
            Footprint::Strip { width_m } => width_m,
            Footprint::RailSeats { spacing_m, width_m } => spacing_m + width_m,
        }
    }

    /// The load's cross-track transform per unit force: sinc(k w/2), times cos(k g/2) for two.
    fn transform(self, k: f64) -> f64 {
        match self {
            Footprint::Strip { width_m } => sinc(0.5 * k * width_m),
            Footprint::RailSeats { spacing_m, width_m } => {
                (0.5 * k * spacing_m).cos() * sinc(0.5 * k * width_m)
            }
        }
    }
}

impl Interface {
    pub(super) fn overall_width_m(self) -> f64 {
        match self {
            Interface::Uniform { footprint, .. } => footprint.overall_width_m(),
            Interface::Rigid { half_width_m, .. } => 2.0 * half_width_m,
        }
    }
}

/// What each k_y node contributes, by interface.
enum Load {
    /// Per node the weight w_j·W(k_y)/π for the receivers (tapered) and for the coupling.
    Uniform {
        footprint: Footprint,
        centre: bool,
        /// Node-major, `receivers` per node, so the k_y sum reads one run of memory.
        receiver_weights: Vec<f64>,
        coupling_weights: Vec<f64>,
        /// Nodes up to `cross_max`: those beyond carry no coupling weight, so a strip alone (the
        /// rail receptance) stops there.
        coupling_nodes: usize,
    },
    Rigid(RigidStrip),
}

/// A k_y rule and what the load puts on its nodes.
struct Quadrature {
    /// k_y² per node: the k_y sums need only √(k_x² + k_y²).
    nodes_squared: Vec<f64>,
    load: Load,
}

/// Everything the k_x integrand needs at one frequency.
pub(super) struct CrossTrack {
    /// False where the interface's own discretisation is known not to suffice (a rigid strip
    /// beyond `rigid_strip::CHECKED_KAPPA_A`).
    pub(super) resolved: bool,
    asymptote: Asymptote,
    table: RemainderTable,
    /// The k_y rule below `far_from` (fine over the surface-wave poles) and from it on.
    near: Quadrature,
    far: Quadrature,
    far_from: f64,
    distances_m: Vec<f64>,
}

/// Along-track wavenumbers from this many slowest shear wavenumbers on take the far rule.
const FAR_FROM: f64 = 2.0;

fn k_slow_of(ground: &LayeredGround, omega: f64) -> f64 {
    omega / ground.slowest_s_wave_m_s()
}

/// How the k_y rules of one frequency are laid out beyond their first part.
struct Rules {
    fine_end: f64,
    cross_max: f64,
    coarse_panel: f64,
    /// The rigid strip's Galerkin panels beyond the poles.
    coupling_coarse_panel: f64,
}

impl Rules {
    /// The rule with panels of `first_panel` up to `fine_end` (none, for a rigid strip where k_x
    /// is far beyond the poles: its coarse panels start at k_y = 0), the coarse ones to
    /// `cross_max` and the taper's beyond, and the load's weights on it.
    fn quadrature(
        &self,
        first_panel: Option<f64>,
        interface: Interface,
        rigid_terms: usize,
        rigid_table: Option<Arc<rigid_strip::AsymptoteTable>>,
        distances_m: &[f64],
    ) -> Quadrature {
        let (fine_end, cross_max) = (self.fine_end, self.cross_max);
        let taper_end = TAPER_END * cross_max;
        match (interface, rigid_table) {
            (Interface::Rigid { half_width_m }, Some(table)) => {
                let mut fine = Rule::default();
                if let Some(panel) = first_panel {
                    fine.add_interval(0.0, fine_end, panel);
                }
                let layout = StripRule {
                    fine: &fine,
                    coarse_start: if first_panel.is_some() { fine_end } else { 0.0 },
                    coupling_end: cross_max,
                    taper_end,
                    coarse_panel: self.coupling_coarse_panel,
                    taper: &|k| taper(k, cross_max, taper_end),
                };
                let strip = RigidStrip::new(half_width_m, rigid_terms, layout, table, distances_m);
                Quadrature {
                    nodes_squared: strip.nodes_squared().to_vec(),
                    load: Load::Rigid(strip),
                }
            }
            (Interface::Uniform { footprint, centre }, _) => {
                let mut rule = Rule::default();
                rule.add_interval(0.0, fine_end, first_panel.unwrap_or(self.coarse_panel));
                rule.add_interval(fine_end, cross_max, self.coarse_panel);
                rule.add_interval(cross_max, taper_end, self.coarse_panel);
                let tapers: Vec<f64> = rule
                    .nodes
                    .iter()
                    .map(|&k| taper(k, cross_max, taper_end))
                    .collect();
                Quadrature {
                    nodes_squared: rule.nodes.iter().map(|&k| k * k).collect(),
                    load: uniform_load(&rule, &tapers, cross_max, footprint, centre, distances_m),
                }
            }
            (Interface::Rigid { .. }, None) => unreachable!("a rigid strip has its table"),
        }
    }
}

/// A uniform stress's weights on `rule`: the receivers' (tapered) and the coupling's.
fn uniform_load(
    rule: &Rule,
    tapers: &[f64],
    cross_max: f64,
    footprint: Footprint,
    centre: bool,
    distances_m: &[f64],
) -> Load {
    let per_receiver = receiver_weights(rule, tapers, distances_m, |k| footprint.transform(k));
    let receiver_weights = (0..rule.nodes.len())
        .flat_map(|j| per_receiver.iter().map(move |weights| weights[j]))
        .collect();
    // The strip's own compliance (y = 0, no oscillation) keeps its sharp end at cross_max.
    let coupling_weights = rule
        .nodes
        .iter()
        .zip(&rule.weights)
        .map(|(&k, &w)| {
            if k > cross_max {
                return 0.0;
            }
            let shape = if centre {
                footprint.transform(k)
            } else {
                footprint.transform(k).powi(2)
            };
            w * shape / std::f64::consts::PI
        })
        .collect::<Vec<f64>>();
    let coupling_nodes = coupling_weights
        .iter()
        .rposition(|&w| w != 0.0)
        .map_or(0, |last| last + 1);
    Load::Uniform {
        footprint,
        centre,
        receiver_weights,
        coupling_weights,
        coupling_nodes,
    }
}

/// The receivers' cross-track integrals run on from `cross_max` to this multiple of it, under a
/// taper that falls from 1 to 0 with every derivative continuous (a C^∞ smooth step). Cutting the
/// remainder off sharply at `cross_max` left a step whose cosine transform decays only like 1/y:
/// a floor near −210 dB that far, strongly damped receivers hit (soft soil, 32 m, 250 Hz read
/// −207.4 dB for −213.2). Under the taper what is left out decays faster than any power of y; near
/// the load the tail adds the part of the remainder the cut used to drop.
const TAPER_END: f64 = 1.5;

/// 1 below `start`, 0 beyond `end`, and between them 1 − S(t), S(t) = e^{−1/t}/(e^{−1/t} +
/// e^{−1/(1−t)}), t = (k − start)/(end − start): smooth to every order at both ends.
fn taper(k: f64, start: f64, end: f64) -> f64 {
    if k <= start {
        return 1.0;
    }
    if k >= end {
        return 0.0;
    }
    let t = (k - start) / (end - start);
    let (rise, fall) = ((-1.0 / t).exp(), (-1.0 / (1.0 - t)).exp());
    1.0 - rise / (rise + fall)
}

fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-8 { 1.0 } else { x.sin() / x }
}

impl CrossTrack {
    /// `max_along_track` is the largest k_x the caller will ask for.
    pub(super) fn new(
        ground: &LayeredGround,
        omega: f64,
        interface: Interface,
        distances_m: &[f64],
        max_along_track: f64,
        disc: &Discretisation,
    ) -> Self {
        let surface = ground.surface_soil();
        let kappa = omega / surface.s_wave_m_s();
        let (c1, c3) = compliance_asymptote(surface);
        let shear = surface.complex_shear_modulus_pa();
        let a1 = c1 / shear;
        let a3 = (c3 + 0.5 * c1) * kappa * kappa / shear;

        let grids = Grids::new(
            ground,
            omega,
            interface.overall_width_m(),
            distances_m,
            max_along_track,
            disc,
        );
        let Grids {
            fine_end,
            cross_max,
            fine_panel,
            coarse_panel,
            ..
        } = grids;
        let k_slow = k_slow_of(ground, omega);
        let (fine, coarse) =
            remainder_values(ground, k_slow, &grids.table, grids.coarse_count, |k| {
                remainder(ground, k, omega, kappa, a1, a3)
            });
        let table = RemainderTable {
            fine_step: grids.table.fine_step * k_slow,
            fine,
            coarse_start: grids.table.coarse_start * k_slow,
            coarse_step: grids.table.coarse_step * k_slow,
            coarse,
        };

        let kappa_a = match interface {
            Interface::Rigid { half_width_m } => omega / ground.slowest_s_wave_m_s() * half_width_m,
            Interface::Uniform { .. } => 0.0,
        };
        let rules = Rules {
            fine_end,
            cross_max,
            coarse_panel,
            coupling_coarse_panel: 0.25 * omega / ground.slowest_s_wave_m_s(),
        };
        let rigid_terms = rigid_strip::terms_for(
            kappa_a,
            disc.rigid_strip_min_terms,
            disc.rigid_strip_kappa_a_per_term,
        );
        let asymptote = Asymptote { kappa, a1, a3 };
        let largest_decay = max_along_track.hypot(kappa);
        let rigid_table = match interface {
            Interface::Rigid { half_width_m } => Some(Arc::new(rigid_strip::asymptote_table(
                &asymptote,
                half_width_m,
                rigid_terms,
                largest_decay,
            ))),
            Interface::Uniform { .. } => None,
        };
        let build = |first_panel: Option<f64>| {
            rules.quadrature(
                first_panel,
                interface,
                rigid_terms,
                rigid_table.clone(),
                distances_m,
            )
        };
        // Beyond FAR_FROM slowest shear wavenumbers every pole and branch point of
        // R(√(k_x² + k_y²)) lies far off the real k_y axis (the Rayleigh wavenumber is below
        // 1.46 κ_slow for every Poisson ratio, so at least 1.3 κ_slow off): the fine panels over
        // them would only resolve a smooth function. There, the coarse panels serve from k_y = 0
        // (half a period of sin(2k_y a) at most for a rigid strip's basis), changing the sums by
        // the Gauss rule's error on an analytic integrand (TM_L moved by less than 1e-9 dB).
        Self {
            resolved: kappa_a <= rigid_strip::CHECKED_KAPPA_A,
            asymptote,
            table,
            near: build(Some(fine_panel)),
            far: build(match interface {
                Interface::Rigid { .. } => None,
                Interface::Uniform { .. } => Some(coarse_panel.max(fine_panel)),
            }),
            far_from: FAR_FROM * k_slow_of(ground, omega),
            distances_m: distances_m.to_vec(),
        }
    }

    /// The direct compliance H(k) as the table represents it (for tests).
    #[cfg(test)]
    pub(super) fn compliance(&self, k: f64) -> Complex64 {
        let kappa = self.asymptote.kappa;
        self.table.eval(k) + self.asymptote.at_squared(k * k + kappa * kappa)
    }

    /// (strip compliance in m²/N, receiver displacements in m²/N per distance) at k_x.
    pub(super) fn evaluate(&self, k_x: f64, receivers: &mut [Complex64]) -> Complex64 {
        #[cfg(target_arch = "x86_64")]
        if super::vector_unit::has_avx2() {
            // SAFETY: the processor has AVX2.
            return unsafe { self.evaluate_avx2(k_x, receivers) };
        }
        self.evaluate_inlined(k_x, receivers)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn evaluate_avx2(&self, k_x: f64, receivers: &mut [Complex64]) -> Complex64 {
        self.evaluate_inlined(k_x, receivers)
    }

    #[inline(always)]
    fn evaluate_inlined(&self, k_x: f64, receivers: &mut [Complex64]) -> Complex64 {
        let quadrature = if k_x >= self.far_from {
            &self.far
        } else {
            &self.near
        };
        let (footprint, centre, receiver_weights, coupling_weights, coupling_nodes) =
            match &quadrature.load {
                Load::Rigid(rigid) => {
                    return rigid.evaluate(k_x, &self.table, &self.asymptote, receivers);
                }
                Load::Uniform {
                    footprint,
                    centre,
                    receiver_weights,
                    coupling_weights,
                    coupling_nodes,
                } => (
                    *footprint,
                    *centre,
                    receiver_weights,
                    coupling_weights,
                    *coupling_nodes,
                ),
            };
        receivers.fill(Complex64::ZERO);
        let kx2 = k_x * k_x;
        let stride = self.distances_m.len();
        let strip = if stride == 0 {
            strip_sum(
                &self.table,
                kx2,
                &quadrature.nodes_squared[..coupling_nodes],
                coupling_weights,
            )
        } else {
            let receivers = &mut receivers[..stride];
            let mut strip = Complex64::ZERO;
            for ((&k_y2, &coupling), weights) in quadrature
                .nodes_squared
                .iter()
                .zip(coupling_weights)
                .zip(receiver_weights.chunks_exact(stride))
            {
                let r = self.table.eval((kx2 + k_y2).sqrt());
                strip += r * coupling;
                for (u, &w) in receivers.iter_mut().zip(weights) {
                    *u += r * w;
                }
            }
            strip
        };
        let mut strip = strip;
        let a = (kx2 + self.asymptote.kappa * self.asymptote.kappa).sqrt();
        let box_at = |centre_m: f64, width_m: f64| -> Complex64 {
            if width_m <= 0.0 {
                return self.asymptote.line(a, centre_m);
            }
            let (lo, hi) = (centre_m - 0.5 * width_m, centre_m + 0.5 * width_m);
            // g is even in t: a box wholly on the negative side is its mirror image.
            let (lo, hi) = if hi <= 0.0 { (-hi, -lo) } else { (lo, hi) };
            self.asymptote.over(a, lo, hi, |_| 1.0 / width_m)
        };
        for (d, &y) in self.distances_m.iter().enumerate() {
            receivers[d] += match footprint {
                Footprint::Strip { width_m } => box_at(y, width_m),
                Footprint::RailSeats { spacing_m, width_m } => {
                    0.5 * (box_at(y - 0.5 * spacing_m, width_m)
                        + box_at(y + 0.5 * spacing_m, width_m))
                }
            };
        }
        strip += match footprint {
            Footprint::Strip { width_m } if width_m <= 0.0 => Complex64::ZERO,
            Footprint::Strip { width_m: b } if centre => {
                2.0 * self.asymptote.over(a, 0.0, 0.5 * b, |_| 1.0 / b)
            }
            Footprint::Strip { width_m } => self.box_autocorrelation(a, width_m),
            Footprint::RailSeats { spacing_m, width_m } => {
                // Half the force on each strip, the displacement averaged over both: half the
                // one strip's own average and half the other's, a triangle centred on g.
                let (g, w) = (spacing_m, width_m);
                // Split at the triangle's kink, which a Gauss panel across it would blur.
                let triangle = |t: f64| (w - (t - g).abs()) / (w * w);
                let cross = self.asymptote.over(a, g - w, g, triangle)
                    + self.asymptote.over(a, g, g + w, triangle);
                0.5 * (self.box_autocorrelation(a, w) + cross)
            }
        };
        strip
    }

    /// The width average of the asymptote's displacement under a uniform unit force on a strip
    /// of width b: ∫ (b − |t|)/b² g(t) dt over [−b, b].
    fn box_autocorrelation(&self, a: f64, b: f64) -> Complex64 {
        2.0 * self.asymptote.over(a, 0.0, b, |t| (b - t) / (b * b))
    }
}

/// Σ_j R(√(k_x² + k_y,j²))·w_j: the strip's share of the remainder, the whole k_y sum of the
/// rail receptance (no receivers).
fn strip_sum(
    table: &RemainderTable,
    kx2: f64,
    nodes_squared: &[f64],
    weights: &[f64],
) -> Complex64 {
    let mut strip = Complex64::ZERO;
    for (&k_y2, &w) in nodes_squared.iter().zip(weights) {
        strip += table.eval((kx2 + k_y2).sqrt()) * w;
    }
    strip
}

fn remainder(
    ground: &LayeredGround,
    k: f64,
    omega: f64,
    kappa: f64,
    a1: Complex64,
    a3: Complex64,
) -> Complex64 {
    let q = k * k + kappa * kappa;
    ground.surface_compliance(k, omega) - a1 / q.sqrt() - a3 / (q * q.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::ground::{HalfSpace, halfspace_surface_compliance};

    #[test]
    fn tabulated_compliance_matches_the_closed_form_across_the_poles() {
        let soil = HalfSpace::medium_soil();
        let ground = LayeredGround::homogeneous(soil);
        let omega = 2.0 * std::f64::consts::PI * 40.0;
        let kappa = omega / soil.s_wave_m_s();
        let cross = CrossTrack::new(
            &ground,
            omega,
            Interface::Uniform {
                footprint: Footprint::Strip { width_m: 3.6 },
                centre: false,
            },
            &[16.0],
            6.0 * kappa,
            &Discretisation::default(),
        );
        let mut worst: f64 = 0.0;
        for i in 0..4000 {
            let k = i as f64 * 0.0013 * kappa + 1e-3;
            let exact = halfspace_surface_compliance(&soil, k, omega);
            worst = worst.max((cross.compliance(k) - exact).norm() / exact.norm());
        }
        assert!(worst < 1e-3, "worst relative interpolation error {worst}");
    }

    /// ∫ of the asymptote's transform over [0, T] by panels halving towards t = 0 down to 1e-16·T,
    /// 10 Gauss panels each: a reference far finer than the model's rules.
    fn reference_from_zero(cross: &CrossTrack, a: f64, end: f64) -> Complex64 {
        let mut sum = Complex64::ZERO;
        let mut hi = end;
        for _ in 0..54 {
            let lo = 0.5 * hi;
            let mut rule = Rule::default();
            rule.add_interval(lo, hi, (hi - lo) / 10.0);
            for (&t, &w) in rule.nodes.iter().zip(&rule.weights) {
                sum += cross.asymptote.line(a, t) * w;
            }
            hi = lo;
        }
        sum
    }

    #[test]
    fn strip_integrals_of_the_asymptote_match_a_much_finer_reference() {
        let soil = HalfSpace::medium_soil();
        let ground = LayeredGround::homogeneous(soil);
        let omega = 2.0 * std::f64::consts::PI * 20.0;
        let cross = CrossTrack::new(
            &ground,
            omega,
            Interface::Uniform {
                footprint: Footprint::Strip { width_m: 3.6 },
                centre: false,
            },
            &[16.0],
            10.0,
            &Discretisation::default(),
        );
        // Across the singularity (a receiver under the strip), from it (the centre coupling),
        // just beside it (a receiver at the strip's edge) and away from it (16 m).
        for a in [0.3, 1.0, 5.0] {
            for (t1, t2) in [(-0.8f64, 2.8f64), (0.0, 1.8), (0.05, 3.65), (14.2, 17.8)] {
                let got = cross.asymptote.over(a, t1, t2, |_| 1.0);
                let reference = if t1 < 0.0 {
                    reference_from_zero(&cross, a, -t1) + reference_from_zero(&cross, a, t2)
                } else if t1 == 0.0 {
                    reference_from_zero(&cross, a, t2)
                } else {
                    // Away from t = 0: 2000 panels, each far narrower than the distance to it.
                    let mut rule = Rule::default();
                    rule.add_interval(t1, t2, (t2 - t1) / 2000.0);
                    rule.nodes
                        .iter()
                        .zip(&rule.weights)
                        .map(|(&t, &w)| cross.asymptote.line(a, t) * w)
                        .sum()
                };
                // Relative, except where e^{−a·t} makes the piece negligible (and truncated).
                let scale = reference.norm() + 1e-12 * reference_from_zero(&cross, a, t2).norm();
                let error = (got - reference).norm() / scale;
                assert!(error < 1e-5, "a {a}, [{t1}, {t2}]: error {error:e}");
            }
        }
    }

    #[test]
    fn asymptote_coefficients_match_the_closed_form_at_large_wavenumbers() {
        // s³·(h(s) − c₁/s) → c₃.
        let soil = HalfSpace::medium_soil();
        let omega = 2.0 * std::f64::consts::PI * 10.0;
        let kappa = omega / soil.s_wave_m_s();
        let (c1, c3) = compliance_asymptote(&soil);
        let s = 300.0;
        let h = halfspace_surface_compliance(&soil, s * kappa, omega)
            * soil.complex_shear_modulus_pa()
            * kappa;
        let estimate = (h - c1 / s) * s.powi(3);
        assert!(
            (estimate - c3).norm() < 1e-3 * c3.norm(),
            "{estimate} vs {c3}"
        );
    }

    #[test]
    fn static_point_load_line_response_is_the_transform_of_boussinesq() {
        // At very low frequency ũ(k_x, y) → (1 − ν)/(πG)·K₀(k_x y): the along-track transform of
        // u_z = (1 − ν)/(2πG r).
        let soil = HalfSpace::new(200.0, 400.0, 1800.0, 0.025).unwrap();
        let ground = LayeredGround::homogeneous(soil);
        let omega = 2.0 * std::f64::consts::PI * 0.01;
        let y = 8.0;
        let cross = CrossTrack::new(
            &ground,
            omega,
            Interface::Uniform {
                footprint: Footprint::Strip { width_m: 0.0 },
                centre: true,
            },
            &[y],
            2.0,
            &Discretisation::default(),
        );
        let g = soil.complex_shear_modulus_pa();
        for k_x in [0.05, 0.2, 0.5] {
            let mut u = [Complex64::ZERO];
            cross.evaluate(k_x, &mut u);
            let expected =
                (1.0 - soil.poisson_ratio()) / (std::f64::consts::PI * g) * pxfm::f_k0(k_x * y);
            assert!(
                (u[0] - expected).norm() < 2e-3 * expected.norm(),
                "{k_x}: {} vs {expected}",
                u[0]
            );
        }
    }

    #[test]
    fn two_rail_seat_strips_that_touch_are_one_strip_of_both_widths() {
        // `ballast_spread`'s limit: strips of width w → g, g apart, each with half the force, are
        // one uniform strip of width 2g, for the strip's compliance and at receivers between the
        // strips' centres, at an edge and beyond.
        let soil = HalfSpace::medium_soil();
        let ground = LayeredGround::homogeneous(soil);
        let omega = 2.0 * std::f64::consts::PI * 31.5;
        let spacing_m = 1.5;
        let distances = [0.4, 1.5, 4.0, 16.0];
        let build = |footprint| {
            CrossTrack::new(
                &ground,
                omega,
                Interface::Uniform {
                    footprint,
                    centre: false,
                },
                &distances,
                3.0,
                &Discretisation::default(),
            )
        };
        let pair = build(Footprint::RailSeats {
            spacing_m,
            width_m: spacing_m * (1.0 - 1e-12),
        });
        let strip = build(Footprint::Strip {
            width_m: 2.0 * spacing_m,
        });
        for k_x in [0.0, 0.3, 1.0, 2.5] {
            let (mut at_pair, mut at_strip) = ([Complex64::ZERO; 4], [Complex64::ZERO; 4]);
            let (g_pair, g_strip) = (
                pair.evaluate(k_x, &mut at_pair),
                strip.evaluate(k_x, &mut at_strip),
            );
            assert!(
                (g_pair - g_strip).norm() < 1e-6 * g_strip.norm(),
                "{k_x}: {g_pair} vs {g_strip}"
            );
            for ((p, s), y) in at_pair.iter().zip(&at_strip).zip(distances) {
                assert!((p - s).norm() < 1e-6 * s.norm(), "{k_x}, {y} m: {p} vs {s}");
            }
        }
        // Apart, the pair is not the strip: the test can tell them apart.
        let apart = build(Footprint::RailSeats {
            spacing_m,
            width_m: 0.5,
        });
        let g_apart = apart.evaluate(0.3, &mut [Complex64::ZERO; 4]);
        let g_strip = strip.evaluate(0.3, &mut [Complex64::ZERO; 4]);
        assert!((g_apart - g_strip).norm() > 0.05 * g_strip.norm());
    }
}

/// The rigid strip (`super::rigid_strip`) through the interface that selects it: its static
/// compliance against the classical result, and the κa beyond which it says it is not resolved.
#[cfg(test)]
mod rigid_strip_tests {
    use super::{CrossTrack, Discretisation, Footprint, Interface};
    use crate::domain::ground::{HalfSpace, LayeredGround};

    /// Static compliance of the strip at k_x, in units of (1 − ν)/(πG).
    fn static_compliance(interface: Interface, half_width_m: f64, k_x_a: f64) -> f64 {
        let soil = HalfSpace::new(200.0, 400.0, 1800.0, 0.025).unwrap();
        let ground = LayeredGround::homogeneous(soil);
        let omega = 2.0 * std::f64::consts::PI * 0.01;
        let k_x = k_x_a / half_width_m;
        let cross = CrossTrack::new(
            &ground,
            omega,
            interface,
            &[],
            2.0 * k_x,
            &Discretisation::default(),
        );
        let strip = cross.evaluate(k_x, &mut []);
        let unit =
            (1.0 - soil.poisson_ratio()) / (std::f64::consts::PI * soil.complex_shear_modulus_pa());
        (strip / unit).re
    }

    #[test]
    fn static_rigid_strip_compliance_is_the_classical_result() {
        // docs/ground-model.md §G: a boundary-element rigid strip (160 Chebyshev-graded panels,
        // converged to 1e-4; docs/calc/strip_coupling_static.py), and at small k_x·a the classical
        // rigid strip's ln(4/(k_x a)) − γ.
        // Statically the compliance depends on k_x·a alone; at 0.01 Hz the slowest wavenumber
        // (3e-4 rad/m) must stay far below k_x, so the smallest k_x·a are taken on a narrow strip.
        let rigid = |half_width_m| Interface::Rigid { half_width_m };
        for (k_x_a, boundary_elements) in [
            (0.01, 5.4144),
            (0.1, 3.1195),
            (0.3, 2.0587),
            (1.0, 1.0498),
            (3.0, 0.4488),
        ] {
            let a = if k_x_a < 0.1 { 0.018 } else { 1.8 };
            let got = static_compliance(rigid(a), a, k_x_a);
            assert!(
                (got - boundary_elements).abs() < 1e-4 * boundary_elements,
                "k_x·a {k_x_a}: {got} vs {boundary_elements}"
            );
        }
        let got = static_compliance(rigid(0.018), 0.018, 1e-3);
        let classical = (4.0f64 / 1e-3).ln() - 0.577_215_664_901_532_9;
        assert!(
            (got - classical).abs() < 1e-4 * classical,
            "{got} vs {classical}"
        );
        let a = 1.8;
        // A rigid strip is stiffer than a uniform stress averaged over it: §G's table has the
        // ratio 1.036 at k_x·a = 0.1 and 1.061 at 1.
        let average = Interface::Uniform {
            footprint: Footprint::Strip { width_m: 2.0 * a },
            centre: false,
        };
        for (k_x_a, expected) in [(0.1, 1.036), (1.0, 1.061)] {
            let ratio =
                static_compliance(average, a, k_x_a) / static_compliance(rigid(a), a, k_x_a);
            assert!((ratio - expected).abs() < 1e-3, "k_x·a {k_x_a}: {ratio}");
        }
    }

    #[test]
    fn a_strip_beyond_the_checked_kappa_a_says_it_is_not_resolved() {
        // A 10 m rigid strip on the medium soil: κa = 23.6 at 150 Hz, 31.4 at 200 Hz.
        let ground = LayeredGround::homogeneous(HalfSpace::medium_soil());
        for (f, resolved) in [(150.0, true), (200.0, false)] {
            let cross = CrossTrack::new(
                &ground,
                2.0 * std::f64::consts::PI * f,
                Interface::Rigid { half_width_m: 5.0 },
                &[],
                1.0,
                &Discretisation::default(),
            );
            assert_eq!(cross.resolved, resolved, "{f} Hz");
        }
    }
}
