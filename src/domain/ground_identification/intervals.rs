//! How well the data pin each parameter: the linearised 95 % confidence interval of nonlinear
//! least squares (Bates & Watts, "Nonlinear Regression Analysis", 1988, §2.3) from a
//! finite-difference Jacobian of the weighted residuals at the fit, in the search's coordinates.
//! A direction the residuals do not change along has no finite interval: that parameter is not
//! identified by the data.

use nalgebra::DMatrix;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// A singular value below this fraction of the largest is a direction the data do not see.
const RELATIVE_SINGULAR_FLOOR: f64 = 1e-6;

/// Per parameter: the half-width of its 95 % interval in unit-box coordinates (infinite when
/// the data do not constrain it). `jacobian` is N×p, `residual_variance` the s² of the fit.
pub fn half_widths(jacobian: &DMatrix<f64>, residual_variance: f64) -> Vec<f64> {
    let (rows, p) = jacobian.shape();
    if rows <= p {
        return vec![f64::INFINITY; p];
    }
    let t = StudentsT::new(0.0, 1.0, (rows - p) as f64)
        .map(|d| d.inverse_cdf(0.975))
        .unwrap_or(1.96);
    let svd = jacobian.clone().svd(false, true);
    let Some(v_t) = svd.v_t else {
        return vec![f64::INFINITY; p];
    };
    let largest = svd.singular_values.max();
    (0..p)
        .map(|j| {
            let mut variance = 0.0;
            for (k, &singular) in svd.singular_values.iter().enumerate() {
                let loading = v_t[(k, j)];
                if singular <= RELATIVE_SINGULAR_FLOOR * largest || singular == 0.0 {
                    if loading.abs() > 1e-6 {
                        return f64::INFINITY;
                    }
                    continue;
                }
                variance += (loading / singular).powi(2);
            }
            t * (residual_variance * variance).sqrt()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A straight line y = a + b t fitted to ten points: the interval of each coefficient is the
    /// textbook t·s·√((XᵀX)⁻¹)_jj; a column that is zero has none.
    #[test]
    fn matches_the_linear_regression_interval_and_sees_an_unidentified_column() {
        let t: Vec<f64> = (0..10).map(f64::from).collect();
        let jacobian = DMatrix::from_fn(10, 2, |i, j| if j == 0 { 1.0 } else { t[i] });
        let widths = half_widths(&jacobian, 0.25);
        // (XᵀX)⁻¹ for t = 0..9: n = 10, Σt = 45, Σt² = 285, det = 825.
        let t975_8 = 2.306_004_135;
        let expected_a = t975_8 * (0.25 * 285.0 / 825.0_f64).sqrt();
        let expected_b = t975_8 * (0.25 * 10.0 / 825.0_f64).sqrt();
        assert!((widths[0] - expected_a).abs() < 1e-6, "{widths:?}");
        assert!((widths[1] - expected_b).abs() < 1e-6, "{widths:?}");

        let blind = DMatrix::from_fn(10, 2, |i, j| if j == 0 { 1.0 } else { 0.0 * t[i] });
        let widths = half_widths(&blind, 0.25);
        assert!(
            widths[0].is_finite() && widths[1].is_infinite(),
            "{widths:?}"
        );
    }
}
