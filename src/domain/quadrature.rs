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

/// Quadrature nodes with their weights.
#[derive(Clone, Debug, Default)]
pub struct Rule {
    pub nodes: Vec<f64>,
    pub weights: Vec<f64>,
}

impl Rule {
    /// Appends 8-point Gauss–Legendre panels of width at most `max_width` covering [a, b].
    pub fn add_interval(&mut self, a: f64, b: f64, max_width: f64) {
        if b <= a {
            return;
        }
        let panels = ((b - a) / max_width).ceil().max(1.0) as usize;
        let width = (b - a) / panels as f64;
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
    fn composite_rule_converges_on_an_oscillating_integrand() {
        let mut rule = Rule::default();
        rule.add_interval(0.0, 100.0, 1.0);
        let exact = (1.0 - 100f64.cos()) / 1.0;
        assert!((rule.integrate(f64::sin) - exact).abs() < 1e-12);
    }
}
