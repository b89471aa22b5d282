//! Derivative-free minimisation in the unit box [0, 1]^n, deterministic: a quasi-random design
//! (Halton) for a global look, CMA-ES from its best point (Hansen, "The CMA Evolution Strategy:
//! A Tutorial", arXiv:1604.00772, the (μ/μ_w, λ) strategy with its default constants), then
//! Levenberg–Marquardt on the residuals (finite differences: the search's "derivative-free" is
//! of the model, whose derivatives nobody has) to refine.
//!
//! Written here rather than taken from a crate: the search must spend a budget of evaluations
//! fixed before it starts (the progress a job shows is evaluations done of planned), stop on a
//! cancelled or late evaluation, keep to the box, and give the same answer bit for bit; the
//! Rust CMA-ES crates (`cmaes` 0.2, rarely released) run their own loop with their own
//! parallelism, and argmin has no CMA-ES.

use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// An evaluation was stopped (deadline or cancel): the search ends with it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Stopped;

/// The objective: a finite value to minimise at a point of the unit box.
pub trait Objective {
    fn value(&mut self, x: &[f64]) -> Result<f64, Stopped>;
}

impl<F: FnMut(&[f64]) -> Result<f64, Stopped>> Objective for F {
    fn value(&mut self, x: &[f64]) -> Result<f64, Stopped> {
        self(x)
    }
}

/// The best point found and its value.
#[derive(Clone, Debug, PartialEq)]
pub struct Best {
    pub x: Vec<f64>,
    pub value: f64,
}

/// How many evaluations each stage spends at most, fixed before the search starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SearchPlan {
    pub design_points: usize,
    pub population: usize,
    pub generations: usize,
    pub refinement_evaluations: usize,
}

impl SearchPlan {
    /// The default plan for `dimension` parameters: λ = 4 + ⌊3 ln n⌋ (Hansen's default), a
    /// design of 2λ points, 3n generations, and 8n evaluations per refinement.
    pub fn for_dimension(dimension: usize) -> Self {
        let n = dimension.max(1);
        let population = 4 + (3.0 * (n as f64).ln()).floor() as usize;
        Self {
            design_points: 2 * population,
            population,
            generations: 3 * n,
            refinement_evaluations: 8 * n,
        }
    }

    /// Evaluations of the global stages (design and CMA-ES).
    pub fn global_evaluations(&self) -> usize {
        self.design_points + self.population * self.generations
    }
}

/// The first `count` points of the Halton sequence in `dimension` dimensions (bases the first
/// primes), skipping the origin.
pub fn halton(count: usize, dimension: usize) -> Vec<Vec<f64>> {
    const PRIMES: [u64; 16] = [2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53];
    let radical_inverse = |mut i: u64, base: u64| {
        let (mut value, mut scale) = (0.0, 1.0 / base as f64);
        while i > 0 {
            value += (i % base) as f64 * scale;
            i /= base;
            scale /= base as f64;
        }
        value
    };
    (1..=count as u64)
        .map(|i| {
            (0..dimension)
                .map(|d| radical_inverse(i, PRIMES[d % PRIMES.len()]))
                .collect()
        })
        .collect()
}

/// SplitMix64 (Steele, Lea & Flood 2014) and Box–Muller normals: a fixed seed gives the same
/// search everywhere.
struct Normals {
    state: u64,
    spare: Option<f64>,
}

impl Normals {
    fn new(seed: u64) -> Self {
        Self {
            state: seed,
            spare: None,
        }
    }

    fn uniform(&mut self) -> f64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        // 53 random bits in (0, 1).
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn normal(&mut self) -> f64 {
        if let Some(spare) = self.spare.take() {
            return spare;
        }
        let (u, v) = (self.uniform(), self.uniform());
        let radius = (-2.0 * u.ln()).sqrt();
        let angle = 2.0 * std::f64::consts::PI * v;
        self.spare = Some(radius * angle.sin());
        radius * angle.cos()
    }
}

/// The seed of every search: the same request, the same answer.
const SEED: u64 = 0x7476_692d_6772_6e64;

/// Outside the box a point is evaluated at its projection plus this much per squared distance.
const OUTSIDE_PENALTY: f64 = 100.0;

fn clamp_to_box(x: &[f64]) -> (Vec<f64>, f64) {
    let clamped: Vec<f64> = x.iter().map(|v| v.clamp(0.0, 1.0)).collect();
    let outside: f64 = x.iter().zip(&clamped).map(|(a, b)| (a - b).powi(2)).sum();
    (clamped, outside)
}

/// What the global stages found: the best point, and the design's points best first.
#[derive(Clone, Debug, PartialEq)]
pub struct GlobalResult {
    pub best: Best,
    pub design: Vec<Best>,
}

impl GlobalResult {
    /// Up to `count` starts for local refinement: the best point, then the best design points
    /// at least `apart` (in every coordinate's range, the largest difference) from those chosen,
    /// so that a second basin the CMA-ES left is refined too.
    pub fn starts(&self, count: usize, apart: f64) -> Vec<Vec<f64>> {
        let mut chosen = vec![self.best.x.clone()];
        for point in &self.design {
            if chosen.len() >= count {
                break;
            }
            let far = chosen.iter().all(|c| {
                c.iter()
                    .zip(&point.x)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max)
                    >= apart
            });
            if far && point.value.is_finite() {
                chosen.push(point.x.clone());
            }
        }
        chosen
    }
}

/// The design and CMA-ES stages.
pub fn global_search(
    objective: &mut impl Objective,
    dimension: usize,
    plan: &SearchPlan,
) -> Result<GlobalResult, Stopped> {
    let mut design = Vec::with_capacity(plan.design_points);
    for point in halton(plan.design_points, dimension) {
        let value = objective.value(&point)?;
        design.push(Best { x: point, value });
    }
    design.sort_by(|a, b| a.value.total_cmp(&b.value));
    let mut best = design.first().cloned().unwrap_or(Best {
        x: vec![0.5; dimension],
        value: f64::INFINITY,
    });
    let start = best.x.clone();
    cma_es(objective, &start, plan, &mut |x, value| {
        if value < best.value {
            best = Best {
                x: x.to_vec(),
                value,
            };
        }
    })?;
    Ok(GlobalResult { best, design })
}

/// CMA-ES from `start` with step 0.2 of the box, `plan.generations` generations at most (fewer
/// once the step has shrunk below 1e-4 of the box).
fn cma_es(
    objective: &mut impl Objective,
    start: &[f64],
    plan: &SearchPlan,
    seen: &mut impl FnMut(&[f64], f64),
) -> Result<(), Stopped> {
    let n = start.len();
    let nf = n as f64;
    let lambda = plan.population.max(2);
    let mu = lambda / 2;
    let raw: Vec<f64> = (1..=mu)
        .map(|i| (mu as f64 + 0.5).ln() - (i as f64).ln())
        .collect();
    let total: f64 = raw.iter().sum();
    let weights: Vec<f64> = raw.iter().map(|w| w / total).collect();
    let mu_eff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
    let cc = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
    let cs = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
    let c1 = 2.0 / ((nf + 1.3).powi(2) + mu_eff);
    let cmu = (1.0 - c1).min(2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0).powi(2) + mu_eff));
    let damps = 1.0 + 2.0 * (((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + cs;
    let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));

    let mut normals = Normals::new(SEED);
    let mut mean = DVector::from_column_slice(start);
    let mut sigma = 0.2;
    let mut covariance = DMatrix::<f64>::identity(n, n);
    let (mut path_c, mut path_s) = (DVector::zeros(n), DVector::zeros(n));
    for generation in 0..plan.generations {
        let eigen = SymmetricEigen::new(covariance.clone());
        let scales = eigen.eigenvalues.map(|v| v.max(1e-20).sqrt());
        let basis = eigen.eigenvectors;
        let mut offspring: Vec<(f64, DVector<f64>)> = Vec::with_capacity(lambda);
        for _ in 0..lambda {
            let z = DVector::from_fn(n, |_, _| normals.normal());
            let step = &basis * z.component_mul(&scales);
            let x = &mean + sigma * &step;
            let (inside, outside) = clamp_to_box(x.as_slice());
            let value = objective.value(&inside)?;
            seen(&inside, value);
            offspring.push((value + OUTSIDE_PENALTY * outside, step));
        }
        offspring.sort_by(|a, b| a.0.total_cmp(&b.0));
        let step_w: DVector<f64> = offspring[..mu]
            .iter()
            .zip(&weights)
            .fold(DVector::zeros(n), |acc, ((_, y), w)| acc + *w * y);
        mean += sigma * &step_w;
        let inverse_root =
            &basis * DMatrix::from_diagonal(&scales.map(|s| 1.0 / s)) * basis.transpose();
        path_s =
            (1.0 - cs) * &path_s + (cs * (2.0 - cs) * mu_eff).sqrt() * (&inverse_root * &step_w);
        let norm_s = path_s.norm();
        let h_sigma = norm_s / (1.0 - (1.0 - cs).powi(2 * (generation as i32 + 1))).sqrt() / chi_n
            < 1.4 + 2.0 / (nf + 1.0);
        let h = if h_sigma { 1.0 } else { 0.0 };
        path_c = (1.0 - cc) * &path_c + h * (cc * (2.0 - cc) * mu_eff).sqrt() * &step_w;
        let rank_mu = offspring[..mu]
            .iter()
            .zip(&weights)
            .fold(DMatrix::zeros(n, n), |acc, ((_, y), w)| {
                acc + *w * (y * y.transpose())
            });
        covariance = (1.0 - c1 - cmu) * &covariance
            + c1 * (&path_c * path_c.transpose() + (1.0 - h) * cc * (2.0 - cc) * &covariance)
            + cmu * rank_mu;
        // Kept symmetric against rounding.
        covariance = 0.5 * (&covariance + covariance.transpose());
        sigma *= ((cs / damps) * (norm_s / chi_n - 1.0)).exp();
        sigma = sigma.min(1.0);
        if sigma * scales.max() < 1e-4 {
            break;
        }
    }
    Ok(())
}

/// Weighted residuals at a point of the box; none where the model is unusable there.
pub trait Residuals {
    fn residuals(&mut self, x: &[f64]) -> Result<Option<Vec<f64>>, Stopped>;
}

fn sum_of_squares(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// Forward differences of the residuals at `x` (whose residuals are `base`), a step of `step`
/// of the box into it; a column whose moved point is unusable is zero.
pub fn jacobian(
    model: &mut impl Residuals,
    x: &[f64],
    base: &[f64],
    step: f64,
) -> Result<DMatrix<f64>, Stopped> {
    let mut jacobian = DMatrix::zeros(base.len(), x.len());
    for j in 0..x.len() {
        let h = if x[j] + step <= 1.0 { step } else { -step };
        let mut moved = x.to_vec();
        moved[j] += h;
        if let Some(shifted) = model.residuals(&moved)? {
            for (i, (a, b)) in shifted.iter().zip(base).enumerate() {
                jacobian[(i, j)] = (a - b) / h;
            }
        }
    }
    Ok(jacobian)
}

/// Levenberg–Marquardt (Marquardt, J. SIAM 11, 1963, with Fletcher's scaling by diag JᵀJ) from
/// `start`, kept in the box by projection, for `evaluations` at most: least squares converge
/// in a few steps where a simplex would crawl along the valleys of a speed traded for damping.
pub fn refine(
    model: &mut impl Residuals,
    start: &[f64],
    evaluations: usize,
) -> Result<Best, Stopped> {
    const STEP: f64 = 0.02;
    let p = start.len();
    let mut used = 1;
    let Some(mut r) = model.residuals(start)? else {
        return Ok(Best {
            x: start.to_vec(),
            value: f64::INFINITY,
        });
    };
    let mean = |r: &[f64]| sum_of_squares(r) / r.len().max(1) as f64;
    let mut x = start.to_vec();
    let mut damping = 1e-2;
    'outer: while used + p < evaluations {
        let jac = jacobian(model, &x, &r, STEP)?;
        used += p;
        let normal = jac.transpose() * &jac;
        let gradient = jac.transpose() * DVector::from_column_slice(&r);
        loop {
            if used >= evaluations {
                break 'outer;
            }
            let mut system = normal.clone();
            for j in 0..p {
                system[(j, j)] += damping * normal[(j, j)].max(1e-12);
            }
            let Some(delta) = system.lu().solve(&(-&gradient)) else {
                break 'outer;
            };
            let (trial, _) = clamp_to_box(&(0..p).map(|j| x[j] + delta[j]).collect::<Vec<_>>());
            let moved = trial
                .iter()
                .zip(&x)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            if moved < 1e-6 {
                break 'outer;
            }
            used += 1;
            match model.residuals(&trial)? {
                Some(trial_r) if sum_of_squares(&trial_r) < sum_of_squares(&r) => {
                    let gain = 1.0 - sum_of_squares(&trial_r) / sum_of_squares(&r);
                    x = trial;
                    r = trial_r;
                    damping = (damping / 3.0).max(1e-7);
                    if gain < 1e-7 {
                        break 'outer;
                    }
                    continue 'outer;
                }
                _ => {
                    damping *= 4.0;
                    if damping > 1e7 {
                        break 'outer;
                    }
                }
            }
        }
    }
    Ok(Best { value: mean(&r), x })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rotated, badly scaled quadratic bowl with its minimum inside the box, and Rosenbrock's
    /// valley (a curved, narrow minimum at (0.7, 0.49) here): the search finds both.
    #[test]
    fn finds_the_minimum_of_smooth_valleys_in_the_box() {
        let bowl = |x: &[f64]| -> Result<f64, Stopped> {
            let (u, v, w) = (x[0] - 0.3, x[1] - 0.8, x[2] - 0.55);
            Ok((u + v).powi(2) + 30.0 * (u - v).powi(2) + 5.0 * w * w)
        };
        let rosenbrock = |x: &[f64]| -> Result<f64, Stopped> {
            Ok((0.7 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2))
        };
        let mut bowl_counted = counted(bowl);
        let plan = SearchPlan::for_dimension(3);
        let global = global_search(&mut bowl_counted, 3, &plan).unwrap();
        assert!(bowl_counted.1 <= plan.global_evaluations());
        assert!(global.best.value <= global.design[0].value);
        let mut bowl_residuals = |x: &[f64]| -> Result<Option<Vec<f64>>, Stopped> {
            let (u, v, w) = (x[0] - 0.3, x[1] - 0.8, x[2] - 0.55);
            Ok(Some(vec![u + v, 30f64.sqrt() * (u - v), 5f64.sqrt() * w]))
        };
        let best = refine(
            &mut bowl_residuals,
            &global.best.x,
            plan.refinement_evaluations,
        )
        .unwrap();
        for (got, expected) in best.x.iter().zip([0.3, 0.8, 0.55]) {
            assert!((got - expected).abs() < 1e-3, "{:?}", best.x);
        }

        let mut rosenbrock = counted(rosenbrock);
        let plan = SearchPlan::for_dimension(2);
        let best = global_search(&mut rosenbrock, 2, &plan).unwrap().best;
        // Rosenbrock as residuals (0.7 − x, 10 (y − x²)): refined to its minimum.
        let mut valley = |x: &[f64]| -> Result<Option<Vec<f64>>, Stopped> {
            Ok(Some(vec![0.7 - x[0], 10.0 * (x[1] - x[0] * x[0])]))
        };
        let best = refine(&mut valley, &best.x, 60).unwrap();
        assert!(
            (best.x[0] - 0.7).abs() < 1e-3 && (best.x[1] - 0.49).abs() < 2e-3,
            "{:?}",
            best.x
        );
    }

    /// A minimum outside the box ends at the bound; the search never evaluates outside it.
    #[test]
    fn a_minimum_beyond_a_bound_ends_on_it() {
        let mut outside_seen = false;
        let mut objective = |x: &[f64]| -> Result<f64, Stopped> {
            outside_seen |= x.iter().any(|v| !(0.0..=1.0).contains(v));
            Ok((x[0] - 1.4).powi(2) + (x[1] - 0.5).powi(2))
        };
        let plan = SearchPlan::for_dimension(2);
        let best = global_search(&mut objective, 2, &plan).unwrap().best;
        let mut residuals = |x: &[f64]| -> Result<Option<Vec<f64>>, Stopped> {
            outside_seen |= x.iter().any(|v| !(0.0..=1.0).contains(v));
            Ok(Some(vec![x[0] - 1.4, x[1] - 0.5]))
        };
        let best = refine(&mut residuals, &best.x, 40).unwrap();
        assert!(
            best.x[0] > 0.999 && (best.x[1] - 0.5).abs() < 0.01,
            "{:?}",
            best.x
        );
        assert!(!outside_seen);
    }

    /// The same search twice: the same points in the same order, and the same answer.
    #[test]
    fn the_search_is_deterministic() {
        let run = || {
            let mut trace = Vec::new();
            let mut objective = |x: &[f64]| -> Result<f64, Stopped> {
                trace.push(x.to_vec());
                Ok(x.iter().map(|v| (v - 0.37).powi(2)).sum::<f64>() + (7.0 * x[0]).sin() * 0.01)
            };
            let plan = SearchPlan::for_dimension(4);
            let best = global_search(&mut objective, 4, &plan).unwrap().best;
            (best, trace)
        };
        assert_eq!(run(), run());
    }

    /// A stopped evaluation ends the search at once.
    #[test]
    fn a_stopped_evaluation_ends_the_search() {
        let mut calls = 0;
        let mut objective = |_: &[f64]| -> Result<f64, Stopped> {
            calls += 1;
            if calls > 5 { Err(Stopped) } else { Ok(1.0) }
        };
        let plan = SearchPlan::for_dimension(3);
        assert_eq!(global_search(&mut objective, 3, &plan).err(), Some(Stopped));
        assert_eq!(calls, 6);
    }

    struct Counted<F>(F, usize);

    impl<F: FnMut(&[f64]) -> Result<f64, Stopped>> Objective for Counted<F> {
        fn value(&mut self, x: &[f64]) -> Result<f64, Stopped> {
            self.1 += 1;
            (self.0)(x)
        }
    }

    impl<F: FnMut(&[f64]) -> Result<Option<Vec<f64>>, Stopped>> Residuals for F {
        fn residuals(&mut self, x: &[f64]) -> Result<Option<Vec<f64>>, Stopped> {
            self(x)
        }
    }

    fn counted<F: FnMut(&[f64]) -> Result<f64, Stopped>>(f: F) -> Counted<F> {
        Counted(f, 0)
    }
}
