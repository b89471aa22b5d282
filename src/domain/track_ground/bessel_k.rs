//! K₀ and K₁ for the cosine transform of the remainder's asymptote, which takes a fifth of a
//! track–ground prediction: the polynomial approximations of Abramowitz & Stegun 9.8.1–9.8.8
//! (relative error below 3e-7, see the tests), several times cheaper than the correctly rounded
//! `pxfm` functions and far below what TM_L resolves (3e-7 of an amplitude is 3e-6 dB).

/// Horner evaluation of Σ c_i t^i.
fn poly(coefficients: &[f64], t: f64) -> f64 {
    coefficients.iter().rev().fold(0.0, |sum, &c| sum * t + c)
}

/// I₀(x), |x| ≤ 3.75 (A&S 9.8.1), in (x/3.75)².
const I0_SMALL: [f64; 7] = [
    1.0,
    3.515_622_9,
    3.089_942_4,
    1.206_749_2,
    0.265_973_2,
    0.036_076_8,
    0.004_581_3,
];
/// I₁(x)/x, |x| ≤ 3.75 (A&S 9.8.3), in (x/3.75)².
const I1_SMALL: [f64; 7] = [
    0.5,
    0.878_905_94,
    0.514_988_69,
    0.150_849_34,
    0.026_587_33,
    0.003_015_32,
    0.000_324_11,
];
/// K₀(x) + ln(x/2)·I₀(x), 0 < x ≤ 2 (A&S 9.8.5), in (x/2)².
const K0_SMALL: [f64; 7] = [
    -0.577_215_66,
    0.422_784_20,
    0.230_697_56,
    0.034_885_90,
    0.002_626_98,
    0.000_107_50,
    0.000_007_40,
];
/// √x·eˣ·K₀(x), x ≥ 2 (A&S 9.8.6), in 2/x.
const K0_LARGE: [f64; 7] = [
    1.253_314_14,
    -0.078_323_58,
    0.021_895_68,
    -0.010_624_46,
    0.005_878_72,
    -0.002_515_40,
    0.000_532_08,
];
/// x·K₁(x) − x·ln(x/2)·I₁(x), 0 < x ≤ 2 (A&S 9.8.7), in (x/2)².
const K1_SMALL: [f64; 7] = [
    1.0,
    0.154_431_44,
    -0.672_785_79,
    -0.181_568_97,
    -0.019_194_02,
    -0.001_104_04,
    -0.000_046_86,
];
/// √x·eˣ·K₁(x), x ≥ 2 (A&S 9.8.8), in 2/x.
const K1_LARGE: [f64; 7] = [
    1.253_314_14,
    0.234_986_19,
    -0.036_556_20,
    0.015_042_68,
    -0.007_803_53,
    0.003_256_14,
    -0.000_682_45,
];

/// Modified Bessel function K₀(x), x > 0.
pub fn k0(x: f64) -> f64 {
    if x <= 2.0 {
        let i0 = poly(&I0_SMALL, (x / 3.75) * (x / 3.75));
        -(0.5 * x).ln() * i0 + poly(&K0_SMALL, 0.25 * x * x)
    } else {
        poly(&K0_LARGE, 2.0 / x) * (-x).exp() / x.sqrt()
    }
}

/// Modified Bessel function K₁(x), x > 0.
pub fn k1(x: f64) -> f64 {
    if x <= 2.0 {
        let i1 = x * poly(&I1_SMALL, (x / 3.75) * (x / 3.75));
        (0.5 * x).ln() * i1 + poly(&K1_SMALL, 0.25 * x * x) / x
    } else {
        poly(&K1_LARGE, 2.0 / x) * (-x).exp() / x.sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agree_with_correctly_rounded_values_within_3e_7() {
        let mut x: f64 = 1e-4;
        while x < 700.0 {
            for (ours, exact) in [(k0(x), pxfm::f_k0(x)), (k1(x), pxfm::f_k1(x))] {
                assert!(
                    ((ours - exact) / exact).abs() < 3e-7,
                    "x = {x}: {ours} against {exact}"
                );
            }
            x *= 1.01;
        }
    }

    #[test]
    fn small_argument_limits() {
        // K₀(x) → −ln(x/2) − γ and x·K₁(x) → 1 as x → 0 (A&S 9.6.8, 9.6.9).
        let x = 1e-6;
        assert!((k0(x) - (-(x / 2.0).ln() - 0.577_215_664_901_532_9)).abs() < 1e-7);
        assert!((x * k1(x) - 1.0).abs() < 1e-7);
    }
}
