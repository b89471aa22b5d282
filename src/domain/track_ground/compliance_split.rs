//! The split H = A + R of the ground's compliance that the cross-track integrals of
//! [`super::cross_track`] (a uniform stress) and [`super::rigid_strip`] share (docs/ground-model.md
//! §D): the two-term large-wavenumber asymptote A with its cosine transforms (Bessel K
//! functions), the remainder R tabulated once per frequency on a fine and a coarse uniform grid
//! and interpolated (4-point Lagrange), and the quadrature weights both integrals are built from.

use num_complex::Complex64;

use crate::domain::quadrature::Rule;

use super::bessel_k;

/// H(k) − A(k) on two uniform grids: fine up to just beyond the slowest surface wave, coarse to
/// the largest wavenumber any integral reaches; zero beyond.
pub(super) struct RemainderTable {
    pub(super) fine_step: f64,
    pub(super) fine: Vec<Complex64>,
    pub(super) coarse_start: f64,
    pub(super) coarse_step: f64,
    pub(super) coarse: Vec<Complex64>,
}

/// The 4-point Lagrange stencil at `position` on a uniform grid of `points` (at least 4) values:
/// the index of its first point and the four weights, the positions clamped to the grid.
#[inline(always)]
pub(super) fn lagrange4_stencil(position: f64, points: usize) -> (usize, [f64; 4]) {
    // `as usize` truncates, which for the non-negative positions here is the floor, without a
    // call to libm's `floor` (the baseline x86-64 target has no rounding instruction).
    let i = (position.max(0.0) as usize).clamp(1, points - 3);
    (i - 1, stencil_weights(position - i as f64))
}

/// The 4-point Lagrange weights at t of the nodes at −1, 0, 1, 2.
#[inline(always)]
fn stencil_weights(t: f64) -> [f64; 4] {
    let (tm1, tm2, tp1) = (t - 1.0, t - 2.0, t + 1.0);
    [
        -t * tm1 * tm2 * (1.0 / 6.0),
        tp1 * tm1 * tm2 * 0.5,
        -tp1 * t * tm2 * 0.5,
        tp1 * t * tm1 * (1.0 / 6.0),
    ]
}

/// Nodes whose stencils [`RemainderTable::eval_at_nodes`] forms in one pass.
const STENCIL_CHUNK: usize = 32;

// Inlined into the k_y sums, which call it once per node per along-track evaluation: nearly all
// of the model's time (`perf` on `cargo bench --bench track_ground`).
#[inline(always)]
fn lagrange4(values: &[Complex64], position: f64) -> Complex64 {
    if values.len() < 4 {
        return values[(position.round() as usize).min(values.len() - 1)];
    }
    let (first, [w0, w1, w2, w3]) = lagrange4_stencil(position, values.len());
    let [p0, p1, p2, p3]: [Complex64; 4] =
        values[first..first + 4].try_into().expect("four values");
    p0 * w0 + p1 * w1 + p2 * w2 + p3 * w3
}

impl RemainderTable {
    /// R(√(k_x² + k_y²)) at every node of `nodes_squared` (k_y² each), split into `re` and
    /// `im`: the same numbers as [`RemainderTable::eval`], the nodes' stencils formed a chunk at
    /// a time in a pass the vector unit serves (4 nodes per AVX2 instruction), the table read in
    /// a second.
    #[inline(always)]
    pub(super) fn eval_at_nodes(
        &self,
        kx2: f64,
        nodes_squared: &[f64],
        re: &mut [f64],
        im: &mut [f64],
    ) {
        if self.fine.len() < 4 || self.coarse.len() < 4 {
            for ((&k_y2, re), im) in nodes_squared.iter().zip(re.iter_mut()).zip(im.iter_mut()) {
                let value = self.eval((kx2 + k_y2).sqrt());
                (*re, *im) = (value.re, value.im);
            }
            return;
        }
        let fine_last = (self.fine.len() - 3) as f64;
        let coarse_last = (self.coarse.len() - 3) as f64;
        let coarse_end = (self.coarse.len() - 1) as f64;
        let chunks = nodes_squared
            .chunks(STENCIL_CHUNK)
            .zip(re.chunks_mut(STENCIL_CHUNK))
            .zip(im.chunks_mut(STENCIL_CHUNK));
        for ((k_y2, re), im) in chunks {
            let mut first = [0i32; STENCIL_CHUNK];
            let mut in_fine = [false; STENCIL_CHUNK];
            let mut beyond = [false; STENCIL_CHUNK];
            let mut weights = [[0.0; STENCIL_CHUNK]; 4];
            for (l, &k_y2) in k_y2.iter().enumerate() {
                let k = (kx2 + k_y2).sqrt();
                let fine = k < self.coarse_start;
                let position = if fine {
                    k / self.fine_step
                } else {
                    (k - self.coarse_start) / self.coarse_step
                };
                // As `lagrange4_stencil`: the truncation of a position clamped to the grid.
                let last = if fine { fine_last } else { coarse_last };
                let i = (position.max(0.0).min(last) as i32).max(1);
                let w = stencil_weights(position - i as f64);
                first[l] = i - 1;
                in_fine[l] = fine;
                beyond[l] = !fine && position > coarse_end;
                for (weights, w) in weights.iter_mut().zip(w) {
                    weights[l] = w;
                }
            }
            for (l, (re, im)) in re.iter_mut().zip(im.iter_mut()).enumerate() {
                let value = if beyond[l] {
                    Complex64::ZERO
                } else {
                    let values = if in_fine[l] { &self.fine } else { &self.coarse };
                    let start = first[l] as usize;
                    let [p0, p1, p2, p3]: [Complex64; 4] =
                        values[start..start + 4].try_into().expect("four values");
                    p0 * weights[0][l]
                        + p1 * weights[1][l]
                        + p2 * weights[2][l]
                        + p3 * weights[3][l]
                };
                (*re, *im) = (value.re, value.im);
            }
        }
    }

    #[inline(always)]
    pub(super) fn eval(&self, k: f64) -> Complex64 {
        if k < self.coarse_start {
            lagrange4(&self.fine, k / self.fine_step)
        } else {
            let position = (k - self.coarse_start) / self.coarse_step;
            if position > (self.coarse.len() - 1) as f64 {
                Complex64::ZERO
            } else {
                lagrange4(&self.coarse, position)
            }
        }
    }
}

/// The two-term large-wavenumber asymptote of the compliance,
/// A(k) = a1/√(k² + κ²) + a3/(k² + κ²)^{3/2}, and its cosine transforms.
pub(super) struct Asymptote {
    /// κ = ω/c_s of the surface material (real), the scale of the asymptote.
    pub(super) kappa: f64,
    /// In m³/N·(rad/m) and m³/N·(rad/m)³.
    pub(super) a1: Complex64,
    pub(super) a3: Complex64,
}

impl Asymptote {
    /// A at k² + κ² = q.
    pub(super) fn at_squared(&self, q: f64) -> Complex64 {
        (self.a1 + self.a3 / q) / q.sqrt()
    }

    /// Cosine transform of the asymptote at |t| > 0:
    /// (1/π)[a1·K₀(a|t|) + a3·(|t|/a)·K₁(a|t|)], a = √(k_x² + κ²).
    pub(super) fn line(&self, a: f64, t: f64) -> Complex64 {
        let x = a * t.abs();
        if x > 700.0 {
            return Complex64::ZERO;
        }
        (self.a1 * bessel_k::k0(x) + self.a3 * (t.abs() / a) * bessel_k::k1(x))
            / std::f64::consts::PI
    }

    /// ∫ weight(|t|)·(`line` at t) dt over [t1, t2]. K₀ is log-singular at t = 0: a
    /// piece starting at 0 is integrated in u with t = T u³, which makes the integrand smooth.
    pub(super) fn over(&self, a: f64, t1: f64, t2: f64, weight: impl Fn(f64) -> f64) -> Complex64 {
        // Beyond a·t = 40 the K functions are below e^{−40}: nothing to integrate.
        let reach = 40.0 / a;
        let from_zero = |end: f64| -> Complex64 {
            let end = end.min(reach);
            if end <= 0.0 {
                return Complex64::ZERO;
            }
            let rule = unit_rule(4);
            rule.nodes
                .iter()
                .zip(&rule.weights)
                .map(|(&u, &w)| {
                    let t = end * u * u * u;
                    self.line(a, t) * (weight(t) * w * 3.0 * end * u * u)
                })
                .sum()
        };
        if t1 < 0.0 {
            // Both sides of the singularity, by symmetry of the weight in |t|.
            return from_zero(-t1) + from_zero(t2);
        }
        if t1 >= reach {
            return Complex64::ZERO;
        }
        let t2 = t2.min(reach.max(t1));
        if t1 == 0.0 {
            return from_zero(t2);
        }
        let direct = |lo: f64, hi: f64| -> Complex64 {
            let panels = ((hi - lo) * a / 2.0).ceil().clamp(1.0, 16.0) as usize;
            let rule = unit_rule(panels);
            rule.nodes
                .iter()
                .zip(&rule.weights)
                .map(|(&u, &w)| {
                    let t = lo + u * (hi - lo);
                    self.line(a, t) * (weight(t) * w * (hi - lo))
                })
                .sum()
        };
        if t1 < t2 - t1 {
            // Near the singularity relative to the interval: panels [t1·2^k, t1·2^{k+1}], each as
            // wide as its distance from t = 0, where K₀ is smooth enough for 8 Gauss points.
            let mut sum = Complex64::ZERO;
            let mut lo = t1;
            while lo < t2 {
                let hi = (2.0 * lo).min(t2);
                sum += direct(lo, hi);
                lo = hi;
            }
            return sum;
        }
        direct(t1, t2)
    }
}

/// Per receiver at `distances_m`, per node of `rule`: w·taper·shape(k_y)·cos(k_y y)/π, the
/// weights of the receivers' cross-track integral of the remainder for a load of that shape.
pub(super) fn receiver_weights(
    rule: &Rule,
    tapers: &[f64],
    distances_m: &[f64],
    shape: impl Fn(f64) -> f64,
) -> Vec<Vec<f64>> {
    distances_m
        .iter()
        .map(|&y| {
            rule.nodes
                .iter()
                .zip(&rule.weights)
                .zip(tapers)
                .map(|((&k, &w), &tapered)| {
                    w * tapered * shape(k) * (k * y).cos() / std::f64::consts::PI
                })
                .collect()
        })
        .collect()
}

/// Gauss–Legendre nodes and weights on [0, 1] (8 points), reused for the strip integrals.
pub(super) fn unit_rule(panels: usize) -> Rule {
    let mut rule = Rule::default();
    rule.add_interval(0.0, 1.0, 1.0 / panels as f64);
    rule
}
