//! Composite Gauss–Legendre quadrature on panels.

/// Nodes and weights of the 8-point Gauss–Legendre rule on [−1, 1]
/// (Abramowitz & Stegun, Handbook of Mathematical Functions, Table 25.4). Exact for polynomials up
/// to degree 15.
const GAUSS_LEGENDRE_8: [(f64, f64); 4] = [
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_5),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_3),
];

/// Nodes per panel of [`Rule::add_interval`].
pub const NODES_PER_PANEL: usize = 8;

/// Quadrature nodes with their weights.
#[derive(Clone, Debug, Default)]
pub struct Rule {
    pub nodes: Vec<f64>,
    pub weights: Vec<f64>,
    /// The intervals the nodes were laid out in, in order.
    pub intervals: Vec<UniformPanels>,
}

/// Equal panels over one interval: node `k` of panel `p` is `nodes[first_node + p·8 + k]`, and
/// the same node of consecutive panels is `width` apart (which lets a caller step sines and
/// cosines of the nodes by rotation instead of evaluating each).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UniformPanels {
    pub first_node: usize,
    pub panels: usize,
    pub width: f64,
}

impl Rule {
    /// Appends 8-point Gauss–Legendre panels of width at most `max_width` covering [a, b].
    pub fn add_interval(&mut self, a: f64, b: f64, max_width: f64) {
        if b <= a {
            return;
        }
        let panels = ((b - a) / max_width).ceil().max(1.0) as usize;
        let width = (b - a) / panels as f64;
        self.intervals.push(UniformPanels {
            first_node: self.nodes.len(),
            panels,
            width,
        });
        for p in 0..panels {
            let mid = a + (p as f64 + 0.5) * width;
            let half = 0.5 * width;
            for &(x, w) in &GAUSS_LEGENDRE_8 {
                for sign in [-1.0, 1.0] {
                    self.nodes.push(mid + sign * x * half);
                    self.weights.push(w * half);
                }
            }
        }
    }

    /// Σ w_i f(x_i).
    pub fn integrate(&self, mut f: impl FnMut(f64) -> f64) -> f64 {
        self.nodes
            .iter()
            .zip(&self.weights)
            .map(|(&x, &w)| w * f(x))
            .sum()
    }
}

/// Abscissae and weights of the 15-point Kronrod rule on [−1, 1] and of the 7-point Gauss rule it
/// extends (Piessens et al., QUADPACK, 1983, routine QK15). Odd entries of the Kronrod abscissae
/// (1, 3, 5, 7) are the Gauss nodes.
const KRONROD_15_NODES: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
const KRONROD_15_WEIGHTS: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
const GAUSS_7_WEIGHTS: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// What an adaptive integration returned.
#[derive(Clone, Debug, PartialEq)]
pub struct Adaptive {
    /// One integral per component of the integrand.
    pub values: Vec<f64>,
    /// Kronrod–Gauss error estimate per component.
    pub errors: Vec<f64>,
    pub evaluations: usize,
    /// Whether every component met the tolerance within the interval budget.
    pub converged: bool,
    /// The final intervals, ascending: where the integrand was resolved, for callers that reuse
    /// the samples at their [`kronrod_nodes`].
    pub intervals: Vec<(f64, f64)>,
}

struct Interval {
    a: f64,
    b: f64,
    values: Vec<f64>,
    errors: Vec<f64>,
}

/// The 15 Kronrod nodes of [a, b] with their weights (including the half-width), with whether
/// the node is also one of the 7 Gauss nodes and its Gauss weight; exactly the points
/// [`integrate_adaptive`] samples an interval at.
pub fn kronrod_nodes(a: f64, b: f64) -> impl Iterator<Item = (f64, f64, Option<f64>)> {
    let mid = 0.5 * (a + b);
    let half = 0.5 * (b - a);
    KRONROD_15_NODES
        .iter()
        .zip(&KRONROD_15_WEIGHTS)
        .enumerate()
        .flat_map(move |(i, (&x, &wk))| {
            let gauss_weight = (i % 2 == 1).then(|| GAUSS_7_WEIGHTS[i / 2] * half);
            let sides: &'static [f64] = if x == 0.0 { &[0.0] } else { &[-1.0, 1.0] };
            sides
                .iter()
                .map(move |&side| (mid + side * x * half, wk * half, gauss_weight))
        })
}

fn kronrod_interval(
    a: f64,
    b: f64,
    components: usize,
    f: &mut impl FnMut(f64, &mut [f64]),
) -> Interval {
    let mut kronrod = vec![0.0; components];
    let mut gauss = vec![0.0; components];
    let mut sample = vec![0.0; components];
    for (x, wk, gauss_weight) in kronrod_nodes(a, b) {
        f(x, &mut sample);
        for c in 0..components {
            kronrod[c] += wk * sample[c];
            if let Some(wg) = gauss_weight {
                gauss[c] += wg * sample[c];
            }
        }
    }
    let values: Vec<f64> = kronrod.clone();
    let errors = kronrod
        .iter()
        .zip(&gauss)
        .map(|(k, g)| (k - g).abs())
        .collect();
    Interval {
        a,
        b,
        values,
        errors,
    }
}

/// Adaptive Gauss–Kronrod (7, 15) integration of a vector-valued integrand over the intervals
/// between consecutive `breakpoints`, bisecting the interval with the largest relative error until
/// every component's summed error is below `relative_tolerance` times its integral's magnitude
/// plus `absolute_tolerance[c]`, or `max_intervals` is reached. The breakpoints are where the
/// caller knows the integrand changes scale.
pub fn integrate_adaptive(
    f: impl FnMut(f64, &mut [f64]),
    components: usize,
    breakpoints: &[f64],
    relative_tolerance: f64,
    absolute_tolerance: &[f64],
    max_intervals: usize,
) -> Adaptive {
    integrate_adaptive_until(
        f,
        components,
        breakpoints,
        relative_tolerance,
        absolute_tolerance,
        max_intervals,
        None,
    )
    .expect("no deadline")
}

/// Bisections between two looks at the clock: a bisection costs 30 evaluations.
const BISECTIONS_PER_DEADLINE_CHECK: usize = 8;

/// [`integrate_adaptive`] that gives up (`None`) once `deadline` has passed, looking at the
/// clock every few bisections: one integral of a costly site can take seconds.
pub fn integrate_adaptive_until(
    mut f: impl FnMut(f64, &mut [f64]),
    components: usize,
    breakpoints: &[f64],
    relative_tolerance: f64,
    absolute_tolerance: &[f64],
    max_intervals: usize,
    deadline: Option<std::time::Instant>,
) -> Option<Adaptive> {
    let mut bisections = 0usize;
    let mut intervals: Vec<Interval> = breakpoints
        .windows(2)
        .filter(|w| w[1] > w[0])
        .map(|w| kronrod_interval(w[0], w[1], components, &mut f))
        .collect();
    let mut evaluations = 15 * intervals.len();
    loop {
        let totals = |pick: fn(&Interval) -> &Vec<f64>| {
            (0..components)
                .map(|c| intervals.iter().map(|i| pick(i)[c]).sum::<f64>())
                .collect::<Vec<f64>>()
        };
        let values = totals(|i| &i.values);
        let errors = totals(|i| &i.errors);
        let allowed: Vec<f64> = (0..components)
            .map(|c| relative_tolerance * values[c].abs() + absolute_tolerance[c])
            .collect();
        let converged = (0..components).all(|c| errors[c] <= allowed[c]);
        if converged || intervals.len() >= max_intervals || intervals.is_empty() {
            let mut bounds: Vec<(f64, f64)> = intervals.iter().map(|i| (i.a, i.b)).collect();
            bounds.sort_by(|x, y| x.0.total_cmp(&y.0));
            return Some(Adaptive {
                values,
                errors,
                evaluations,
                converged,
                intervals: bounds,
            });
        }
        bisections += 1;
        if bisections % BISECTIONS_PER_DEADLINE_CHECK == 0
            && deadline.is_some_and(|d| std::time::Instant::now() > d)
        {
            return None;
        }
        // The interval contributing most to the worst-off component's excess.
        let worst = (0..intervals.len())
            .max_by(|&i, &j| {
                let score = |n: usize| {
                    (0..components)
                        .map(|c| intervals[n].errors[c] / allowed[c].max(f64::MIN_POSITIVE))
                        .fold(0.0, f64::max)
                };
                score(i).total_cmp(&score(j))
            })
            .expect("at least one interval");
        let Interval { a, b, .. } = intervals.swap_remove(worst);
        let mid = 0.5 * (a + b);
        intervals.push(kronrod_interval(a, mid, components, &mut f));
        intervals.push(kronrod_interval(mid, b, components, &mut f));
        evaluations += 30;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eight_point_rule_is_exact_to_degree_15() {
        let mut rule = Rule::default();
        rule.add_interval(0.0, 2.0, 10.0);
        assert_eq!(rule.nodes.len(), 8);
        let exact = 2f64.powi(16) / 16.0;
        assert!((rule.integrate(|x| x.powi(15)) - exact).abs() < 1e-10 * exact);
        assert!((rule.integrate(|_| 1.0) - 2.0).abs() < 1e-14);
    }

    #[test]
    fn kronrod_rule_is_exact_to_degree_22_and_gauss_to_13() {
        // One interval: the Kronrod value is exact for x²², the Gauss–Kronrod difference for x¹²
        // vanishes, so the error estimate is zero there.
        let result = integrate_adaptive(
            |x, out| {
                out[0] = x.powi(22);
                out[1] = x.powi(12);
            },
            2,
            &[0.0, 1.0],
            1e-15,
            &[0.0, 0.0],
            1,
        );
        assert!((result.values[0] - 1.0 / 23.0).abs() < 1e-15);
        assert!(result.errors[1] < 1e-15);
        assert_eq!(result.evaluations, 15);
    }

    #[test]
    fn adaptive_rule_resolves_a_narrow_peak() {
        // A Lorentzian of half-width 1e-4: ∫ over [−1, 1] = 2·atan(1e4).
        let width = 1e-4;
        let result = integrate_adaptive(
            |x, out| out[0] = width / (x * x + width * width),
            1,
            &[-1.0, 0.3, 1.0],
            1e-8,
            &[0.0],
            500,
        );
        let exact = 2.0 * (1.0 / width).atan();
        assert!(result.converged);
        assert!((result.values[0] - exact).abs() < 1e-7 * exact);
    }

    #[test]
    fn composite_rule_converges_on_an_oscillating_integrand() {
        let mut rule = Rule::default();
        rule.add_interval(0.0, 100.0, 1.0);
        let exact = (1.0 - 100f64.cos()) / 1.0;
        assert!((rule.integrate(f64::sin) - exact).abs() < 1e-12);
    }
}
