//! Sample statistics of repeated measurements and Welch's t interval for a difference of means.

use statrs::distribution::{ContinuousCDF, StudentsT};

/// Mean, sample standard deviation (n − 1) and count of a sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    pub mean: f64,
    /// `None` for fewer than two values.
    pub std_dev: Option<f64>,
    pub count: usize,
}

/// Summary of a non-empty sample; `None` when empty.
pub fn summarise(values: &[f64]) -> Option<Summary> {
    let count = values.len();
    if count == 0 {
        return None;
    }
    let mean = values.iter().sum::<f64>() / count as f64;
    let std_dev = (count >= 2).then(|| {
        let squares: f64 = values.iter().map(|v| (v - mean).powi(2)).sum();
        (squares / (count - 1) as f64).sqrt()
    });
    Some(Summary {
        mean,
        std_dev,
        count,
    })
}

/// The `p` quantile of Student's t distribution with `dof` degrees of freedom; `None` unless
/// `dof` is positive and `p` in (0, 1).
pub fn student_t_quantile(p: f64, dof: f64) -> Option<f64> {
    if !(dof > 0.0 && p > 0.0 && p < 1.0) {
        return None;
    }
    let t = StudentsT::new(0.0, 1.0, dof).ok()?.inverse_cdf(p);
    t.is_finite().then_some(t)
}

/// Why no interval can be given.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum IntervalUnavailable {
    #[error("needs at least two measurements of each vehicle")]
    TooFewMeasurements,
    #[error("both samples have zero spread, so the interval is not defined")]
    NoSpread,
    #[error("the spread of the measurements is beyond the range an interval can be computed in")]
    OutOfRange,
}

/// Welch's two-sided confidence interval for mean(a) − mean(b) at `confidence` (e.g. 0.95),
/// with the Welch–Satterthwaite degrees of freedom.
pub fn welch_interval(
    a: &Summary,
    b: &Summary,
    confidence: f64,
) -> Result<[f64; 2], IntervalUnavailable> {
    let (Some(sa), Some(sb)) = (a.std_dev, b.std_dev) else {
        return Err(IntervalUnavailable::TooFewMeasurements);
    };
    let (va, vb) = (sa * sa / a.count as f64, sb * sb / b.count as f64);
    let variance = va + vb;
    let difference = a.mean - b.mean;
    if variance == 0.0 {
        return Err(IntervalUnavailable::NoSpread);
    }
    let dof =
        variance * variance / (va * va / (a.count - 1) as f64 + vb * vb / (b.count - 1) as f64);
    // Spreads of ±1e300 dB overflow the squares: no interval rather than a NaN or a panic.
    let t =
        student_t_quantile(0.5 + confidence / 2.0, dof).ok_or(IntervalUnavailable::OutOfRange)?;
    let half_width = t * variance.sqrt();
    let interval = [difference - half_width, difference + half_width];
    if interval.iter().all(|v| v.is_finite()) {
        Ok(interval)
    } else {
        Err(IntervalUnavailable::OutOfRange)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_standard_deviation_uses_n_minus_1() {
        let s = summarise(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]).unwrap();
        assert_eq!(s.mean, 5.0);
        // Σ(x − 5)² = 32, over n − 1 = 7.
        assert!((s.std_dev.unwrap() - (32.0f64 / 7.0).sqrt()).abs() < 1e-12);
        assert_eq!(summarise(&[3.0]).unwrap().std_dev, None);
        assert_eq!(summarise(&[]), None);
    }

    // Worked by hand: a = {10, 12, 14} (mean 12, s² = 4), b = {9, 10, 11, 12} (mean 10.5,
    // s² = 5/3). va = 4/3, vb = 5/12, V = 1.75; ν = V² / (va²/2 + vb²/3) = 3.2347; between the
    // tabulated t(0.975; 3) = 3.182 and t(0.975; 4) = 2.776, t(0.975; 3.2347) = 3.0557
    // (scipy.stats.t.ppf), so the interval is 1.5 ± 3.0557·√1.75 = [−2.5423, 5.5423].
    #[test]
    fn welch_interval_matches_a_hand_computation() {
        let a = summarise(&[10.0, 12.0, 14.0]).unwrap();
        let b = summarise(&[9.0, 10.0, 11.0, 12.0]).unwrap();
        let [low, high] = welch_interval(&a, &b, 0.95).unwrap();
        assert!((low - -2.542_33).abs() < 1e-4, "{low}");
        assert!((high - 5.542_33).abs() < 1e-4, "{high}");
    }

    // With many measurements and equal spreads the interval tends to ±1.96·√(2s²/n).
    #[test]
    fn large_samples_tend_to_the_normal_interval() {
        let a = Summary {
            mean: 1.0,
            std_dev: Some(1.0),
            count: 100_000,
        };
        let b = Summary {
            mean: 0.0,
            std_dev: Some(1.0),
            count: 100_000,
        };
        let [low, high] = welch_interval(&a, &b, 0.95).unwrap();
        let expected = 1.959_964 * (2.0f64 / 100_000.0).sqrt();
        assert!(((high - low) / 2.0 - expected).abs() < 1e-5);
    }

    // Found by cargo-fuzz: squares of huge spreads overflow and the degrees of freedom become NaN.
    #[test]
    fn huge_spreads_give_no_interval_instead_of_a_panic() {
        let huge = summarise(&[1e300, -1e300]).unwrap();
        let small = summarise(&[1.0, 2.0]).unwrap();
        assert_eq!(
            welch_interval(&huge, &small, 0.95),
            Err(IntervalUnavailable::OutOfRange)
        );
        assert_eq!(
            welch_interval(&huge, &huge, 0.95),
            Err(IntervalUnavailable::OutOfRange)
        );
        assert_eq!(student_t_quantile(0.975, f64::NAN), None);
    }

    #[test]
    fn no_interval_without_two_measurements_or_spread() {
        let one = summarise(&[1.0]).unwrap();
        let two = summarise(&[1.0, 2.0]).unwrap();
        assert_eq!(
            welch_interval(&one, &two, 0.95),
            Err(IntervalUnavailable::TooFewMeasurements)
        );
        let flat = summarise(&[1.0, 1.0]).unwrap();
        assert_eq!(
            welch_interval(&flat, &flat, 0.95),
            Err(IntervalUnavailable::NoSpread)
        );
    }
}
