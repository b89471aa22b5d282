//! The rigid strip (`coupling: "rigid_strip"`, docs/ground-model.md §G): the strip moves as a
//! rigid body, w(y) = w across its width 2a, and the contact stress that makes it so is solved for.
//!
//! Galerkin in the basis of the rigid strip's static stress and its even Chebyshev corrections,
//!
//! ```text
//! φ_n(y) = T_2n(y/a) / (π a √(1 − y²/a²)),   Φ_n(k_y) = ∫ φ_n cos(k_y y) dy = (−1)^n J_2n(k_y a),
//! ```
//!
//! (n = 0 is Sadowsky's p = F/(π√(a² − y²)), Johnson, *Contact Mechanics*, 1985, §5.2; only φ_0
//! carries force: ∫ φ_n dy = δ_n0). Testing the rigid condition against each φ_m gives
//! G c = w e₀ with G_mn = (1/π) ∫₀^∞ H(√(k_x² + k_y²)) Φ_m Φ_n dk_y, so the strip's compliance is
//! 1/(G⁻¹)₀₀ and the stress per unit force is c/c₀.
//!
//! H = R + A as in `cross_track`. R (decaying like k⁻⁵) is integrated on the shared k_y rule
//! over the surface-wave poles and on coarser nodes of the matrix's own beyond. A (like 1/k) times
//! Φ_mΦ_n (like 1/k) depends on k_x only through s = √(k_x² + κ²): its share of G is tabulated in
//! s once per frequency, each point a rule of its own to K with K·a ≥ 4ν², beyond which J_ν has
//! its large-argument form, Φ_mΦ_n → (1 + sin 2ka)/(π k a) for every m, n, and the rest is
//! closed-form. The receivers' share of A is integrated in space, with t = a cos θ turning the
//! stress's edge singularities into cos 2nθ.

use std::sync::Arc;

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use crate::domain::quadrature::Rule;

use super::compliance_split::{Asymptote, RemainderTable, lagrange4_stencil, unit_rule};
use super::node_sums::weighted_sums;
use super::strip_panels::{Panels, panel_weights};

/// Most basis functions (T_0, T_2, …, T_14): the asymptote table's cost grows like N²ν².
pub const MAX_TERMS: usize = 8;

/// Up to this κ·a the capped basis is checked converged within 0.08 dB (soft soil, 3.6 m strip,
/// 250 Hz: κa = 28; docs/ground-model.md §G); beyond it a response says it is not converged
/// (with 8 functions a 10 m strip on a 50 m/s soil at 250 Hz, κa ≈ 160, reads 0.3–0.6 dB low).
pub const CHECKED_KAPPA_A: f64 = 30.0;

/// J_0(x), J_2(x), …, J_2(count−1)(x): forward recurrence from pxfm's J_0 and J_1 where it is
/// stable (orders below x), else Miller's backward recurrence normalised by
/// J_0 + 2 Σ J_2k = 1 (Abramowitz & Stegun 9.1.46, 9.12).
pub(super) fn even_order_bessel_j(x: f64, out: &mut [f64]) {
    let highest = 2 * out.len().saturating_sub(1);
    if x.abs() < 1e-300 {
        out.fill(0.0);
        if let Some(first) = out.first_mut() {
            *first = 1.0;
        }
        return;
    }
    if x >= highest as f64 {
        let (mut previous, mut current) = (pxfm::f_j0(x), pxfm::f_j1(x));
        out[0] = previous;
        for order in 1..highest {
            // J_{order+1} from J_order and J_{order−1}.
            let next = 2.0 * order as f64 / x * current - previous;
            previous = current;
            current = next;
            let reached = order + 1;
            if reached % 2 == 0 {
                out[reached / 2] = current;
            }
        }
        return;
    }
    // Start far enough above both the highest order and x that the starting error has died out.
    let start = {
        let s = highest + (40.0 * highest.max(1) as f64).sqrt() as usize + x as usize + 16;
        s + s % 2
    };
    let (mut above, mut current) = (0.0f64, 1e-300f64);
    let mut normalisation = 0.0;
    for order in (1..=start).rev() {
        let below = 2.0 * order as f64 / x * current - above;
        above = current;
        current = below;
        let order = order - 1;
        if order % 2 == 0 {
            normalisation += if order == 0 { current } else { 2.0 * current };
            if order <= highest {
                out[order / 2] = current;
            }
        }
        if current.abs() > 1e250 {
            // Rescale to stay in range; the normalisation absorbs it.
            above *= 1e-250;
            current *= 1e-250;
            normalisation *= 1e-250;
            out.iter_mut().for_each(|v| *v *= 1e-250);
        }
    }
    out.iter_mut().for_each(|v| *v /= normalisation);
}

/// Φ_n(k_y) = (−1)^n J_2n(k_y a).
fn basis_transforms(k_y: f64, half_width: f64, out: &mut [f64]) {
    even_order_bessel_j(k_y * half_width, out);
    out.iter_mut().skip(1).step_by(2).for_each(|v| *v = -*v);
}

/// Index of (m, n), m ≤ n, in the packed upper triangle.
fn packed(m: usize, n: usize, terms: usize) -> usize {
    let (m, n) = if m <= n { (m, n) } else { (n, m) };
    m * terms - m * (m + 1) / 2 + n
}

/// A point of a receiver's integral over the strip: its distance to the receiver and per basis
/// function the weight cos(2nθ)·w/π.
struct SpacePoint {
    distance_m: f64,
    weights: [f64; MAX_TERMS],
}

/// The asymptote's share of G as a function of the decay s = √(k_x² + κ²), tabulated on a grid
/// uniform in ln s (it behaves like −ln s for small s·a and like 1/s for large), packed (m, n)
/// per point, and interpolated by 4-point Lagrange: per k_x it then costs a few products
/// instead of a long k_y sum.
pub(super) struct AsymptoteTable {
    log_start: f64,
    log_step: f64,
    products: usize,
    values: Vec<Complex64>,
}

/// Points of the table per decade of s.
const TABLE_POINTS_PER_DECADE: f64 = 24.0;

impl AsymptoteTable {
    fn new(asymptote: &Asymptote, a: f64, terms: usize, largest_decay: f64) -> Self {
        let products = terms * (terms + 1) / 2;
        // The long rule: graded towards k_y = 0, where A varies on the scale of s ≥ κ, then a
        // period of sin(2k_y a) per panel up to K, with K·a ≥ 4ν² for the highest order ν so
        // that J_ν has its large-argument form beyond K.
        let highest_order = 2.0 * (terms - 1) as f64;
        let end = (40.0f64).max(4.0 * highest_order * highest_order) / a;
        let period = std::f64::consts::PI / a;
        let mut rule = Rule::default();
        let mut lo = 0.0;
        let mut hi = (0.25 * asymptote.kappa).min(period);
        while hi < period {
            rule.add_interval(lo, hi, hi - lo);
            lo = hi;
            hi *= 2.0;
        }
        rule.add_interval(lo, end, period);
        let mut phi = [0.0; MAX_TERMS];
        let nodes = rule.nodes.len();
        // Per packed (m, n), a row over the nodes (`node_sums`).
        let mut weighted_products = vec![0.0; nodes * products];
        for (j, (&k, &w)) in rule.nodes.iter().zip(&rule.weights).enumerate() {
            basis_transforms(k, a, &mut phi[..terms]);
            let mut p = 0;
            for m in 0..terms {
                for n in m..terms {
                    weighted_products[p * nodes + j] = w * phi[m] * phi[n] / std::f64::consts::PI;
                    p += 1;
                }
            }
        }
        let log_step = std::f64::consts::LN_10 / TABLE_POINTS_PER_DECADE;
        // One step below κ and two beyond the largest decay, for the 4-point stencil.
        let log_start = asymptote.kappa.max(1e-12).ln() - log_step;
        let count =
            ((largest_decay.max(asymptote.kappa).ln() - log_start) / log_step).ceil() as usize + 3;
        let mut values = Vec::with_capacity(count * products);
        let mut sums = vec![Complex64::ZERO; products];
        let mut at_nodes = vec![0.0; 2 * nodes];
        for i in 0..count {
            let s = (log_start + i as f64 * log_step).exp();
            asymptote_products(
                asymptote,
                s * s,
                &rule.nodes,
                &weighted_products,
                &mut at_nodes,
                &mut sums,
            );
            let tail = asymptote_tail(asymptote, a, end, s);
            values.extend(sums.iter().map(|&sum| tail + sum));
        }
        Self {
            log_start,
            log_step,
            products,
            values,
        }
    }

    /// Adds the asymptote's share at decay s to the packed `galerkin`.
    fn add_at(&self, s: f64, galerkin: &mut [Complex64]) {
        let points = self.values.len() / self.products;
        let position = (s.ln() - self.log_start) / self.log_step;
        let (first, weights) = lagrange4_stencil(position, points);
        for (offset, w) in weights.into_iter().enumerate() {
            let row = &self.values[(first + offset) * self.products..][..self.products];
            for (g, &v) in galerkin.iter_mut().zip(row) {
                *g += v * w;
            }
        }
    }
}

/// Σ_j A(√(s² + k_j²))·(w_j Φ_mΦ_n(k_j)/π) into the packed `sums`, `weighted_products` a row
/// per product; `at_nodes` (twice the nodes) takes A's real, then imaginary parts.
fn asymptote_products(
    asymptote: &Asymptote,
    s2: f64,
    nodes: &[f64],
    weighted_products: &[f64],
    at_nodes: &mut [f64],
    sums: &mut [Complex64],
) {
    #[cfg(target_arch = "x86_64")]
    if super::vector_unit::has_avx2() {
        // SAFETY: the processor has AVX2.
        return unsafe {
            asymptote_products_avx2(asymptote, s2, nodes, weighted_products, at_nodes, sums)
        };
    }
    asymptote_products_inlined(asymptote, s2, nodes, weighted_products, at_nodes, sums);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn asymptote_products_avx2(
    asymptote: &Asymptote,
    s2: f64,
    nodes: &[f64],
    weighted_products: &[f64],
    at_nodes: &mut [f64],
    sums: &mut [Complex64],
) {
    asymptote_products_inlined(asymptote, s2, nodes, weighted_products, at_nodes, sums);
}

#[inline(always)]
fn asymptote_products_inlined(
    asymptote: &Asymptote,
    s2: f64,
    nodes: &[f64],
    weighted_products: &[f64],
    at_nodes: &mut [f64],
    sums: &mut [Complex64],
) {
    let (re, im) = at_nodes.split_at_mut(nodes.len());
    for ((&k, re), im) in nodes.iter().zip(re.iter_mut()).zip(im.iter_mut()) {
        let value = asymptote.at_squared(s2 + k * k);
        (*re, *im) = (value.re, value.im);
    }
    weighted_sums(re, im, weighted_products, sums);
}

/// (1/π)∫_K^∞ A(√(k² + s²))·(1 + sin 2ka)/(π k a) dk, the same for every (m, n): the
/// non-oscillating part in closed form, the oscillating one by its leading term
/// A(K)·cos(2Ka)/(2a·πKa) (integration by parts).
fn asymptote_tail(asymptote: &Asymptote, a: f64, big: f64, s: f64) -> Complex64 {
    let x = s / big;
    // ∫_K^∞ dk/(k√(k² + s²)) = asinh(s/K)/s and ∫_K^∞ dk/(k(k² + s²)^{3/2}) =
    // (asinh(s/K) − (s/K)/√(1 + s²/K²))/s³, by series where s/K is small.
    let (first, third) = if x < 1e-3 {
        (
            (1.0 - x * x / 6.0) / big,
            (1.0 / 3.0 - 0.3 * x * x) / (big * big * big),
        )
    } else {
        (
            x.asinh() / s,
            (x.asinh() - x / (1.0 + x * x).sqrt()) / (s * s * s),
        )
    };
    let steady = asymptote.a1 * first + asymptote.a3 * third;
    let oscillating =
        asymptote.at_squared(s * s + big * big) / big * ((2.0 * big * a).cos() / (2.0 * a));
    (steady + oscillating) / (std::f64::consts::PI * std::f64::consts::PI * a)
}

/// The asymptote's share of the Galerkin matrix of a strip of half-width `a` with `terms` basis
/// functions, up to `largest_decay`, the largest √(k_x² + κ²) the caller will ask for: one per
/// frequency, shared by the k_y rules.
pub(super) fn asymptote_table(
    asymptote: &Asymptote,
    a: f64,
    terms: usize,
    largest_decay: f64,
) -> AsymptoteTable {
    AsymptoteTable::new(asymptote, a, terms, largest_decay)
}

/// What the rigid strip needs at one frequency, beside `CrossTrack`'s table and asymptote.
pub(super) struct RigidStrip {
    terms: usize,
    /// k_y² of every node: the fine ones over the surface-wave poles (if any), then those of
    /// the panels beyond them (`strip_panels`), to the end of the receivers' taper.
    nodes_squared: Vec<f64>,
    /// Nodes below this index serve the Galerkin matrix (those below the strip's own end).
    galerkin_nodes: usize,
    /// Per packed (m, n), a row over the Galerkin nodes of each node's weight of Φ_mΦ_n/π: each
    /// entry of G is one sum over the nodes (`node_sums`).
    coupling_rows: Vec<f64>,
    /// Per receiver and basis function n (receiver by receiver), a row over every node of the
    /// weight of R in ũ_n(y), ũ(y) = Σ_n c_n ũ_n(y): w·Φ_n·cos(k_y y)/π on the fine nodes, the
    /// product rule's Φ_n·taper·cos(k_y y)/π beyond them.
    receiver_rows: Vec<f64>,
    asymptote_table: Arc<AsymptoteTable>,
    receiver_points: Vec<Vec<SpacePoint>>,
}

/// The basis functions a rigid strip of half-width a needs where the slowest shear wavenumber is
/// κ: `min_terms`, and one more for each `kappa_a_per_term` of κ·a beyond the first.
pub(super) fn terms_for(kappa_a: f64, min_terms: usize, kappa_a_per_term: f64) -> usize {
    let extra = (kappa_a / kappa_a_per_term - 1.0).ceil().max(0.0) as usize;
    (min_terms + extra).clamp(1, MAX_TERMS)
}

/// How `CrossTrack` lays out the rigid strip's k_y rule at one frequency.
pub(super) struct StripRule<'a> {
    /// The fine panels over the surface-wave poles, from k_y = 0 to `coarse_start` (none where
    /// k_x is far beyond them).
    pub(super) fine: &'a Rule,
    pub(super) coarse_start: f64,
    /// Where the strip's own integral ends, and the receivers' under their taper.
    pub(super) coupling_end: f64,
    pub(super) taper_end: f64,
    /// The remainder's scale of variation beyond the poles (a quarter of the slowest S
    /// wavenumber), which the coarse panels follow.
    pub(super) coarse_panel: f64,
    /// The receivers' taper, 1 up to `coupling_end` and 0 at `taper_end`.
    pub(super) taper: &'a dyn Fn(f64) -> f64,
}

impl RigidStrip {
    /// `asymptote_table` from [`asymptote_table`] for the same strip and terms.
    pub(super) fn new(
        half_width_m: f64,
        terms: usize,
        layout: StripRule,
        asymptote_table: Arc<AsymptoteTable>,
        distances_m: &[f64],
    ) -> Self {
        debug_assert!((1..=MAX_TERMS).contains(&terms), "{terms} basis functions");
        let a = half_width_m;
        let pi = std::f64::consts::PI;
        let fine = layout.fine;
        let galerkin_fine = fine.nodes.len();
        let products = terms * (terms + 1) / 2;
        // Beyond the poles: panels following the remainder, sub-panels of half a period of
        // sin(2k_y a) for the basis, and the receivers' cos(k_y y) by the product rule.
        let panels = panel_weights(&Panels {
            start: layout.coarse_start,
            coupling_end: layout.coupling_end,
            taper_end: layout.taper_end,
            panel: layout.coarse_panel,
            sub_panel: 0.5 * pi / a,
            terms,
            distances_m,
            basis: &|k, out| basis_transforms(k, a, out),
            taper: layout.taper,
        });
        let galerkin_nodes = galerkin_fine + panels.galerkin_nodes;
        let nodes = galerkin_fine + panels.nodes.len();
        let receivers = distances_m.len();
        let mut coupling_rows = vec![0.0; products * galerkin_nodes];
        let mut receiver_rows = vec![0.0; receivers * terms * nodes];
        let mut phi = [0.0; MAX_TERMS];
        for (j, (&k, &w)) in fine.nodes.iter().zip(&fine.weights).enumerate() {
            basis_transforms(k, a, &mut phi[..terms]);
            let mut p = 0;
            for m in 0..terms {
                for n in m..terms {
                    coupling_rows[p * galerkin_nodes + j] = w * phi[m] * phi[n] / pi;
                    p += 1;
                }
            }
            for (d, &y) in distances_m.iter().enumerate() {
                let weight = w * (layout.taper)(k) * (k * y).cos() / pi;
                for (n, &transform) in phi[..terms].iter().enumerate() {
                    receiver_rows[(d * terms + n) * nodes + j] = weight * transform;
                }
            }
        }
        for (i, row) in panels.products.chunks_exact(products).enumerate() {
            for (p, &weight) in row.iter().enumerate() {
                coupling_rows[p * galerkin_nodes + galerkin_fine + i] = weight;
            }
        }
        if receivers > 0 {
            for (i, row) in panels.receivers.chunks_exact(receivers * terms).enumerate() {
                for (q, &weight) in row.iter().enumerate() {
                    receiver_rows[q * nodes + galerkin_fine + i] = weight;
                }
            }
        }
        Self {
            terms,
            nodes_squared: fine
                .nodes
                .iter()
                .chain(&panels.nodes)
                .map(|&k| k * k)
                .collect(),
            galerkin_nodes,
            coupling_rows,
            receiver_rows,
            asymptote_table,
            receiver_points: distances_m
                .iter()
                .map(|&y| space_points(y, a, terms))
                .collect(),
        }
    }

    /// k_y² of the strip's nodes, which [`RigidStrip::evaluate`] takes back.
    pub(super) fn nodes_squared(&self) -> &[f64] {
        &self.nodes_squared
    }

    /// (strip compliance in m²/N, receiver displacements in m²/N per unit force) at k_x: the
    /// Galerkin matrix first, then, with the stress solved, the receivers.
    #[inline(always)]
    pub(super) fn evaluate(
        &self,
        k_x: f64,
        table: &RemainderTable,
        asymptote: &Asymptote,
        receivers: &mut [Complex64],
    ) -> Complex64 {
        let terms = self.terms;
        let products = terms * (terms + 1) / 2;
        let kx2 = k_x * k_x;
        // Without receivers (the rail receptance) only the Galerkin nodes are needed.
        let needed = if receivers.is_empty() {
            self.galerkin_nodes
        } else {
            self.nodes_squared.len()
        };
        // R at every node: its real parts, then its imaginary parts.
        let mut values = vec![0.0; 2 * needed];
        let (re, im) = values.split_at_mut(needed);
        table.eval_at_nodes(kx2, &self.nodes_squared[..needed], re, im);
        let g = self.galerkin_nodes;
        let mut galerkin = [Complex64::ZERO; MAX_TERMS * (MAX_TERMS + 1) / 2];
        weighted_sums(
            &re[..g],
            &im[..g],
            &self.coupling_rows,
            &mut galerkin[..products],
        );
        let decay = (kx2 + asymptote.kappa * asymptote.kappa).sqrt();
        self.asymptote_table
            .add_at(decay, &mut galerkin[..products]);

        let matrix = DMatrix::from_fn(terms, terms, |m, n| galerkin[packed(m, n, terms)]);
        let mut unit = DVector::zeros(terms);
        unit[0] = Complex64::ONE;
        let solved = matrix
            .lu()
            .solve(&unit)
            .filter(|c| c[0].norm() > 0.0 && c.iter().all(|v| v.is_finite()));
        // A singular system (not met in practice) falls back on the one-term Sadowsky strip.
        let (compliance, stress) = match solved {
            Some(c) => {
                let force = c[0];
                let mut stress = [Complex64::ZERO; MAX_TERMS];
                for (s, &v) in stress.iter_mut().zip(c.iter()) {
                    *s = v / force;
                }
                (Complex64::ONE / force, stress)
            }
            None => {
                let mut stress = [Complex64::ZERO; MAX_TERMS];
                stress[0] = Complex64::ONE;
                (galerkin[0], stress)
            }
        };
        let stress = &stress[..terms];

        if !receivers.is_empty() {
            // ũ_n(y) per receiver and basis function, then the stress's coefficients.
            let mut shares = vec![Complex64::ZERO; receivers.len() * terms];
            weighted_sums(re, im, &self.receiver_rows, &mut shares);
            for (u, shares) in receivers.iter_mut().zip(shares.chunks_exact(terms)) {
                *u = stress
                    .iter()
                    .zip(shares)
                    .map(|(&c, &s)| c * s)
                    .sum::<Complex64>();
            }
        }
        for (u, points) in receivers.iter_mut().zip(&self.receiver_points) {
            for point in points {
                let shape: Complex64 = stress
                    .iter()
                    .zip(&point.weights)
                    .map(|(&c, &w)| c * w)
                    .sum();
                *u += asymptote.line(decay, point.distance_m) * shape;
            }
        }
        compliance
    }
}

/// From this many half-widths off the centre line a receiver's points are equally spaced.
const WELL_CLEAR: f64 = 2.0;

/// The points of (1/π)∫₀^π cos(2nθ) g(y − a cos θ) dθ for a receiver at y ≥ 2a, well clear of
/// the strip: the midpoint rule in θ. The integrand is even and 2π-periodic in θ and analytic in
/// the strip |Im θ| < d = acosh(y/a) (g's only singularity is at y − a cos θ = 0), so N points
/// err like e^{−d(2N − 2n)} for cos(2nθ) (Trefethen & Weideman, SIAM Rev. 2014, §3); and g's
/// factor e^{−s(y − a cos θ)}, of decay s, has Fourier coefficients I_m(sa)/I_0(sa), below 1e-14
/// from m = sa + 20 on (for sa ≤ 30). Decays beyond s·(y − a) = 32 leave g below e^{−32} of its
/// value at small s, so N = n_max + ⌈max(32/d, 32a/(y − a) + 20)/2⌉ points serve every decay
/// that matters, to the few parts in 10¹⁰ that the K functions' polynomial approximations allow
/// (`well_clear_of_the_strip_the_midpoint_rule_matches_a_far_finer_one`).
fn clear_space_points(y: f64, a: f64, terms: usize) -> Vec<SpacePoint> {
    let clearance = (y / a).acosh();
    let decay_reach = 32.0 * a / (y - a);
    let harmonics = (32.0 / clearance).max(decay_reach + 20.0);
    let count = terms.saturating_sub(1) + (0.5 * harmonics).ceil() as usize;
    midpoint_space_points(y, a, terms, count)
}

/// The midpoint rule of `count` points in θ for [`clear_space_points`].
fn midpoint_space_points(y: f64, a: f64, terms: usize, count: usize) -> Vec<SpacePoint> {
    let pi = std::f64::consts::PI;
    (0..count)
        .map(|i| {
            let theta = (i as f64 + 0.5) * pi / count as f64;
            let mut weights = [0.0; MAX_TERMS];
            for (n, w) in weights.iter_mut().enumerate().take(terms) {
                *w = (2.0 * n as f64 * theta).cos() / count as f64;
            }
            SpacePoint {
                distance_m: y - a * theta.cos(),
                weights,
            }
        })
        .collect()
}

/// The points of (1/π)∫₀^π cos(2nθ) g(y − a cos θ) dθ for a receiver at y.
fn space_points(y: f64, a: f64, terms: usize) -> Vec<SpacePoint> {
    if y >= WELL_CLEAR * a {
        clear_space_points(y, a, terms)
    } else {
        graded_space_points(y, a, terms)
    }
}

/// [`space_points`] for any receiver: Gauss panels graded geometrically away from the point of
/// the strip nearest the receiver (θ = 0 outside the strip, θ = acos(y/a) under it, where g has
/// its log singularity), the first panel mapped by u³.
fn graded_space_points(y: f64, a: f64, terms: usize) -> Vec<SpacePoint> {
    let pi = std::f64::consts::PI;
    let smallest = pi * 2f64.powi(-14);
    // A receiver at the edge (to rounding) has its singularity at θ = 0 too.
    let on_strip = y <= a * (1.0 + 1e-9);
    let (singular, first) = if y >= a {
        // The receiver's image in θ lies √(2(y − a)/a) from θ = 0.
        let reach = (2.0 * (y - a) / a).sqrt();
        (0.0, (reach / 8.0).clamp(smallest, pi / 4.0))
    } else {
        ((y / a).acos(), smallest)
    };
    // cos(2nθ) of the highest order, half a period per 8-point panel at most.
    let widest = pi / (2 * terms.max(2)) as f64;
    let mut points = Vec::new();
    let mut push = |theta: f64, weight: f64| {
        let mut weights = [0.0; MAX_TERMS];
        for (n, w) in weights.iter_mut().enumerate().take(terms) {
            *w = weight * (2.0 * n as f64 * theta).cos() / pi;
        }
        // y − a·cos θ, written so that it keeps its digits where the receiver is at the edge.
        let half = 0.5 * theta;
        points.push(SpacePoint {
            distance_m: (y - a + 2.0 * a * half.sin() * half.sin()).abs(),
            weights,
        });
    };
    for (end, direction) in [(pi, 1.0), (0.0, -1.0)] {
        let room = (end - singular) * direction;
        if room <= 0.0 {
            continue;
        }
        let unit = unit_rule(1);
        let width = first.min(widest).min(room);
        for (&u, &w) in unit.nodes.iter().zip(&unit.weights) {
            if on_strip {
                // The log singularity at the panel's end, smoothed by θ = θ_s ± width·u³.
                push(
                    singular + direction * width * u * u * u,
                    w * 3.0 * width * u * u,
                );
            } else {
                push(singular + direction * width * u, w * width);
            }
        }
        let mut lo = width;
        while lo < room {
            let hi = (2.0 * lo).min(lo + widest).min(room);
            for (&u, &w) in unit.nodes.iter().zip(&unit.weights) {
                push(singular + direction * (lo + u * (hi - lo)), w * (hi - lo));
            }
            lo = hi;
        }
    }
    points
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn even_order_bessel_functions_match_reference_values() {
        // scipy.special.jv (Cephes), 2026-12-17.
        let cases = [
            (1.0, 1, 0.114_903_484_931_900_5),
            (2.0, 2, 0.033_995_719_807_568_43),
            (10.0, 3, -0.014_458_842_084_784_946),
            (1.0, 5, 2.630_615_123_687_454e-10),
            (20.0, 7, -0.146_397_944_002_559_62),
            (5.0, 7, 2.801_295_809_571_658e-6),
            (30.0, 4, 0.062_890_853_316_458_52),
            (3.0, 0, -0.260_051_954_901_933_4),
        ];
        for (x, index, expected) in cases {
            let mut out = [0.0; 8];
            even_order_bessel_j(x, &mut out);
            let error = (out[index] - expected).abs() / expected.abs();
            assert!(
                error < 1e-12,
                "J_{}({x}) = {} vs {expected}",
                2 * index,
                out[index]
            );
        }
    }

    #[test]
    fn well_clear_of_the_strip_the_midpoint_rule_matches_a_far_finer_one() {
        // The asymptote's line response g = (1/π)[a1 K₀(s t) + a3 (t/s) K₁(s t)] under each basis
        // function's cos 2nθ, at receivers from 2a (the closest that takes the midpoint rule) to
        // 18a, for decays s up to where g has fallen by e^{−32} (s·(y − a) = 32): against the same
        // rule with 400 points, and against the graded panels used closer in. Both agree within
        // 1e-9 of the n = 0 integral: what is left is the kinks of the K functions' piecewise
        // polynomial approximations (A&S 9.8.5–8 switch at s·t = 2), not the rules.
        let asymptote = Asymptote {
            kappa: 1.0,
            a1: Complex64::new(1.0, 0.2),
            a3: Complex64::new(-0.4, 0.1),
        };
        let a = 1.8;
        for y in [2.0 * a, 3.0 * a, 8.0, 32.0] {
            for fraction in [0.001, 0.02, 0.1, 0.3, 1.0] {
                let decay = fraction * 32.0 / (y - a);
                let integrate = |points: Vec<SpacePoint>, n: usize| -> Complex64 {
                    points
                        .iter()
                        .map(|p| asymptote.line(decay, p.distance_m) * p.weights[n])
                        .sum()
                };
                let scale = integrate(clear_space_points(y, a, MAX_TERMS), 0).norm();
                for n in 0..MAX_TERMS {
                    let clear = integrate(clear_space_points(y, a, MAX_TERMS), n);
                    let reference = integrate(midpoint_space_points(y, a, MAX_TERMS, 400), n);
                    let graded = integrate(graded_space_points(y, a, MAX_TERMS), n);
                    for (name, value) in [("midpoint", clear), ("graded", graded)] {
                        assert!(
                            (value - reference).norm() <= 1e-9 * scale,
                            "y {y}, decay {decay}, n {n}: {name} {value} vs {reference}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn space_points_integrate_the_chebyshev_moments() {
        // (1/π)∫₀^π cos(2nθ)·1 dθ = δ_n0: the stress shapes carry force only in φ_0. At a receiver
        // under the strip (y = 0.3a) and beside it.
        for y in [0.3, 1.0, 1.2, 9.0] {
            let points = space_points(y, 1.0, 4);
            for n in 0..4 {
                let sum: f64 = points.iter().map(|p| p.weights[n]).sum();
                let expected = if n == 0 { 1.0 } else { 0.0 };
                assert!((sum - expected).abs() < 1e-9, "y {y}, n {n}: {sum}");
            }
        }
    }
}
