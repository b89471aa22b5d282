//! A product (Filon-type) rule for ∫ f(k) cos(k y) dk on one 8-point Gauss–Legendre panel: f's
//! interpolating polynomial through the panel's nodes is integrated against cos(k y) exactly, so
//! the panel need only follow f, not the oscillation of cos(k y) (Iserles & Nørsett, Proc. R.
//! Soc. A 461, 2005, on Filon-type rules). The cross-track integrals of the receivers use it
//! beyond the surface-wave poles, where f is smooth and cos(k_y y) at 32 m would otherwise set
//! panels four times narrower.
//!
//! On the panel k = c + h t, t ∈ [−1, 1], f's interpolant is Σ_i f_i ℓ_i(t) with the Lagrange
//! basis ℓ_i of the Gauss nodes t_i; in Legendre polynomials ℓ_i = Σ_n (2n + 1)/2 · g_i P_n(t_i)
//! P_n (the Gauss rule with weights g_i is exact for ℓ_i P_n, of degree ≤ 14), and
//! ∫ P_n(t) e^{iωt} dt = 2 iⁿ j_n(ω) (DLMF 18.17.19), j_n the spherical Bessel function.

use crate::domain::quadrature::NODES_PER_PANEL;

/// Legendre polynomials P_0…P_7 at t (Bonnet's recurrence).
fn legendre(t: f64) -> [f64; NODES_PER_PANEL] {
    let mut p = [0.0; NODES_PER_PANEL];
    p[0] = 1.0;
    p[1] = t;
    for n in 1..NODES_PER_PANEL - 1 {
        p[n + 1] = ((2 * n + 1) as f64 * t * p[n] - n as f64 * p[n - 1]) / (n + 1) as f64;
    }
    p
}

/// Spherical Bessel functions j_0…j_7 at ω ≥ 0: Miller's backward recurrence
/// j_{n−1} = (2n + 1)/ω · j_n − j_{n+1} from far above both 7 and ω, normalised on whichever of
/// j_0 = sin ω/ω and j_1 = sin ω/ω² − cos ω/ω is the larger (DLMF 10.49.3, 10.51.1); the
/// leading term ωⁿ/(2n + 1)!! where ω is tiny.
fn spherical_bessel(omega: f64) -> [f64; NODES_PER_PANEL] {
    let mut j = [0.0; NODES_PER_PANEL];
    if omega < 1e-6 {
        let mut term = 1.0;
        for (n, value) in j.iter_mut().enumerate() {
            *value = term;
            term *= omega / (2 * n + 3) as f64;
        }
        return j;
    }
    let start = NODES_PER_PANEL + 20 + omega as usize;
    let (mut above, mut current) = (0.0f64, 1e-300f64);
    for n in (1..=start).rev() {
        let below = (2 * n + 1) as f64 / omega * current - above;
        above = current;
        current = below;
        if n - 1 < NODES_PER_PANEL {
            j[n - 1] = current;
        }
        if current.abs() > 1e250 {
            // Rescale to stay in range; the normalisation absorbs it.
            above *= 1e-250;
            current *= 1e-250;
            j.iter_mut().for_each(|v| *v *= 1e-250);
        }
    }
    let (sin, cos) = omega.sin_cos();
    let j0 = sin / omega;
    let j1 = sin / (omega * omega) - cos / omega;
    let scale = if j0.abs() >= j1.abs() {
        j0 / j[0]
    } else {
        j1 / j[1]
    };
    j.iter_mut().for_each(|v| *v *= scale);
    j
}

/// Weights W_i with Σ_i W_i f(k_i) = ∫ p(k) cos(k y) dk over the panel [c − h, c + h], p the
/// polynomial through f at the panel's eight Gauss nodes `nodes` (with their weights `weights`,
/// as `Rule::add_interval` lays them out). Where h·y is small they are the Gauss weights times
/// cos(k_i y).
pub(super) fn cosine_product_weights(
    nodes: &[f64],
    weights: &[f64],
    centre: f64,
    half_width: f64,
    y: f64,
) -> [f64; NODES_PER_PANEL] {
    debug_assert_eq!(nodes.len(), NODES_PER_PANEL);
    let omega = half_width * y.abs();
    let j = spherical_bessel(omega);
    let (sin_c, cos_c) = (centre * y).sin_cos();
    // M_n = h ∫ P_n(t) cos(c y + ω t) dt = h · Re[e^{icy} 2 iⁿ j_n(ω)].
    let mut moments = [0.0; NODES_PER_PANEL];
    for (n, moment) in moments.iter_mut().enumerate() {
        let sign = if (n / 2) % 2 == 0 { 1.0 } else { -1.0 };
        let phase = if n % 2 == 0 { cos_c } else { -sin_c };
        *moment = half_width * 2.0 * sign * phase * j[n];
    }
    let mut out = [0.0; NODES_PER_PANEL];
    for ((w_out, &k), &w) in out.iter_mut().zip(nodes).zip(weights) {
        let t = (k - centre) / half_width;
        let g = w / half_width;
        let p = legendre(t);
        *w_out = (0..NODES_PER_PANEL)
            .map(|n| (2 * n + 1) as f64 * 0.5 * g * p[n] * moments[n])
            .sum();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::quadrature::Rule;

    #[test]
    fn spherical_bessel_functions_match_reference_values() {
        // scipy.special.spherical_jn, 2026-12-21.
        for (omega, n, expected) in [
            (0.5, 0, 0.958_851_077_208_406),
            (0.5, 3, 0.001_174_035_443_867_557_9),
            (3.0, 1, 0.345_677_499_762_355_96),
            (3.0, 7, 0.000_824_843_253_217_634_9),
            (std::f64::consts::PI, 2, 0.303_963_550_927_013_27),
            (20.0, 5, 0.016_683_908_063_095_696),
            (1e-8, 2, 6.666_666_666_666_662e-18),
        ] {
            let got = spherical_bessel(omega)[n];
            assert!(
                (got - expected).abs() < 1e-12 * expected.abs(),
                "j_{n}({omega}) = {got} vs {expected}"
            );
        }
    }

    /// ∫ f(k) cos(k y) dk over one panel by the product rule and by 4000 Gauss panels.
    fn both(f: impl Fn(f64) -> f64, lo: f64, hi: f64, y: f64) -> (f64, f64) {
        let mut rule = Rule::default();
        rule.add_interval(lo, hi, hi - lo);
        let w = cosine_product_weights(
            &rule.nodes,
            &rule.weights,
            0.5 * (lo + hi),
            0.5 * (hi - lo),
            y,
        );
        let product = rule.nodes.iter().zip(w).map(|(&k, w)| w * f(k)).sum();
        let mut fine = Rule::default();
        fine.add_interval(lo, hi, (hi - lo) / 4000.0);
        (product, fine.integrate(|k| f(k) * (k * y).cos()))
    }

    #[test]
    fn a_polynomial_of_degree_seven_is_integrated_exactly_against_any_cosine() {
        let f = |k: f64| 1.0 - 0.3 * k + 0.7 * k.powi(3) - 0.05 * k.powi(7);
        for y in [0.0, 0.3, 8.0, 32.0, 120.0] {
            let (product, reference) = both(f, 1.2, 2.1, y);
            let scale = both(|k| f(k).abs(), 1.2, 2.1, 0.0).1;
            assert!(
                (product - reference).abs() < 1e-12 * scale,
                "y {y}: {product} vs {reference}"
            );
        }
    }

    #[test]
    fn a_smooth_decaying_function_on_a_panel_of_several_periods() {
        // A remainder-like k⁻⁵ decay over a panel five periods of cos(32 k) wide, as wide as the
        // rigid strip's panels beyond the poles (a quarter of the slowest shear wavenumber, from
        // 1.5 times it on): the rule follows f alone.
        let f = |k: f64| 1.0 / (1.0 + k * k).powf(2.5);
        let (product, reference) = both(f, 11.0, 12.0, 32.0);
        let scale = both(f, 11.0, 12.0, 0.0).1;
        assert!(
            (product - reference).abs() < 1e-9 * scale,
            "{product} vs {reference}"
        );
    }
}
