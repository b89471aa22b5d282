//! J₀(x) for the near-field sum of Lamb's problem, where nearly all the time of profile
//! `nominal` v1 goes (BENCHMARKS.md): libm's J₀ below [`ASYMPTOTIC_FROM`], and above it the
//! Hankel asymptotic expansion (Abramowitz & Stegun 9.2.5, with P(0, x) and Q(0, x) of 9.2.9 and
//! 9.2.10), whose terms have fallen below 1e-17 of the first by then. One `sin_cos` of x
//! replaces libm's separate argument reductions for sine and cosine.

/// Lower end of the asymptotic branch. At x = 25 the kept terms reach 8e-17 (see the test).
pub const ASYMPTOTIC_FROM: f64 = 25.0;

/// Terms of P and Q kept: t_m = d_m/(8x)^m for m < TERMS, d_m = Π_{j≤m} (2j−1)² / m!.
const TERMS: usize = 18;

/// d_m of the expansion (A&S 9.2.9/9.2.10 with μ = 4ν² = 0), m = 0…TERMS−1.
const EXPANSION: [f64; TERMS] = {
    let mut d = [0.0; TERMS];
    d[0] = 1.0;
    let mut m = 1;
    while m < TERMS {
        let odd = (2 * m - 1) as f64;
        d[m] = d[m - 1] * odd * odd / m as f64;
        m += 1;
    }
    d
};

/// Bessel function of the first kind of order zero.
pub fn j0(x: f64) -> f64 {
    let x = x.abs();
    if !(x >= ASYMPTOTIC_FROM && x.is_finite()) {
        return libm::j0(x);
    }
    let (sin, cos) = x.sin_cos();
    j0_asymptotic(x, sin, cos)
}

/// J₀(x) for x ≥ [`ASYMPTOTIC_FROM`], given sin x and cos x (which a caller stepping through
/// equally spaced arguments can have by rotation).
pub fn j0_asymptotic(x: f64, sin: f64, cos: f64) -> f64 {
    debug_assert!(x >= ASYMPTOTIC_FROM);
    let u = 1.0 / (8.0 * x);
    let u2 = u * u;
    // P = Σ (−1)^k d_2k u^2k, Q = −u Σ (−1)^k d_2k+1 u^2k, by Horner in −u².
    let (mut p, mut q) = (0.0, 0.0);
    let mut k = TERMS / 2;
    while k > 0 {
        k -= 1;
        p = EXPANSION[2 * k] - u2 * p;
        q = EXPANSION[2 * k + 1] - u2 * q;
    }
    let q = -u * q;
    // cos(x − π/4) = (cos x + sin x)/√2, sin(x − π/4) = (sin x − cos x)/√2: no rounding of x − π/4.
    (p * (cos + sin) - q * (sin - cos)) / (std::f64::consts::PI * x).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_expansion_starts_as_abramowitz_and_stegun_writes_it() {
        // P = 1 − 9/(128x²) + …, Q = −1/(8x) + 75/(1024x³) − … (A&S 9.2.9, 9.2.10, μ = 0).
        assert_eq!(EXPANSION[1], 1.0);
        assert_eq!(EXPANSION[2] / 64.0, 9.0 / 128.0);
        assert_eq!(EXPANSION[3] / 512.0, 75.0 / 1024.0);
        // The last term kept is below 1e-16 of the first at the branch's lower end.
        let last = EXPANSION[TERMS - 1] / (8.0 * ASYMPTOTIC_FROM).powi(TERMS as i32 - 1);
        assert!(last < 1e-16, "{last:e}");
    }

    #[test]
    fn agrees_with_libm_to_rounding_over_the_range_of_lambs_problem() {
        // Lamb's near-field sum takes s·ρ up to 6 × 150 (twice that refined).
        let mut worst: f64 = 0.0;
        let mut x: f64 = 0.0;
        while x < 2000.0 {
            let envelope = (2.0 / (std::f64::consts::PI * x.max(1.0))).sqrt();
            worst = worst.max((j0(x) - libm::j0(x)).abs() / envelope);
            x += 0.0137;
        }
        assert!(worst < 2e-15, "worst error {worst:e} of the envelope");
    }

    #[test]
    fn known_values() {
        // J₀(30) = −0.086367983581040…, J₀(100) = 0.019985850304223… (A&S Table 9.1 extended;
        // also mpmath besselj(0, x)).
        assert!((j0(30.0) + 0.086_367_983_581_040_2).abs() < 1e-15);
        assert!((j0(100.0) - 0.019_985_850_304_223_1).abs() < 1e-15);
        assert_eq!(j0(-40.0), j0(40.0));
    }
}
