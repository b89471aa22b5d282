//! The regression route of the FTA/FRA detailed procedure (FTA 2018 §6.6; FRA 2012 §8): where
//! impacts were made at several distances, fit each band's TM_P against lg(distance) by least
//! squares (polynomial of degree 1 or 2), then integrate the fitted point mobility over a line of
//! given length at the receiver distance:
//! TM_L² = ∫_{−L/2}^{L/2} 10^(TM_P,fit(√(d² + x²))/10) dx.

use crate::domain::readable::readable;

use nalgebra::{DMatrix, DVector};

use crate::domain::bands::Band;
use crate::domain::quadrature::Rule;
use crate::domain::reference::{LineTransferMobility, PointTransferMobility};
use crate::domain::spectrum::BandSpectrum;

/// Longest line or distance accepted, in metres: far beyond any hammer test.
pub const MAX_LENGTH_M: f64 = 100_000.0;

/// TM_P measured at one distance.
#[derive(Clone, Debug, PartialEq)]
pub struct RegressionPoint {
    pub distance_m: f64,
    pub point_transfer_mobility: BandSpectrum<PointTransferMobility>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct RegressionRequest {
    pub points: Vec<RegressionPoint>,
    /// 1 or 2.
    pub degree: usize,
    pub line_length_m: f64,
    pub receiver_distance_m: f64,
}

/// The fit of one band: TM_P(r) = Σ_j c_j·(lg r)^j dB re 1 (m/s)/N.
#[derive(Clone, Debug, PartialEq)]
pub struct BandFit {
    pub band: Band,
    /// c_0, c_1[, c_2].
    pub coefficients_db: Vec<f64>,
    /// √(Σ residual² / (n − p)).
    pub residual_std_db: f64,
    pub points: usize,
}

#[derive(Clone, Debug, PartialEq)]
pub struct RegressionLine {
    pub line_transfer_mobility: BandSpectrum<LineTransferMobility>,
    pub fits: Vec<BandFit>,
    /// Bands with too few points (or distances) for the degree, with how many they had.
    pub dropped: Vec<(Band, usize)>,
    /// The measured distance range, and the range of distances the line integral reaches.
    pub measured_range_m: [f64; 2],
    pub integrated_range_m: [f64; 2],
}

impl RegressionLine {
    /// Whether the line integral uses the fit beyond the distances it was fitted on.
    pub fn extrapolates(&self) -> bool {
        self.integrated_range_m[0] < self.measured_range_m[0] * (1.0 - 1e-9)
            || self.integrated_range_m[1] > self.measured_range_m[1] * (1.0 + 1e-9)
    }
}

#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RegressionError {
    #[error("degree must be 1 or 2, got {0}")]
    Degree(usize),
    #[error(
        "a fit of degree {degree} needs at least {needed} points at {distinct} or more distinct distances; {given} given"
    )]
    TooFewPoints {
        degree: usize,
        needed: usize,
        distinct: usize,
        given: usize,
    },
    #[error("distance {} m is not a finite positive number", readable(.distance_m))]
    Distance { index: usize, distance_m: f64 },
    #[error("{name} must be a positive number of metres up to 100 km, got {}", readable(.value))]
    Length { name: &'static str, value: f64 },
    #[error("no band has enough points for a fit of degree {0}")]
    NoBandFits(usize),
    #[error("the fitted mobility at {0} is not finite over the line")]
    NonFinite(Band),
}

/// Least-squares polynomial in x = lg r; returns coefficients and residual standard deviation.
fn fit(xs: &[f64], ys: &[f64], degree: usize) -> Option<(Vec<f64>, f64)> {
    let p = degree + 1;
    let design = DMatrix::from_fn(xs.len(), p, |i, j| xs[i].powi(j as i32));
    let observed = DVector::from_column_slice(ys);
    let svd = design.clone().svd(true, true);
    // Rank-deficient (too few distinct distances): no fit.
    let largest = svd.singular_values.max();
    if svd.singular_values.iter().any(|&s| s <= largest * 1e-10) {
        return None;
    }
    let coefficients = svd.solve(&observed, 1e-12).ok()?;
    let residuals = &observed - &design * &coefficients;
    let dof = xs.len() - p;
    let residual_std = (residuals.norm_squared() / dof as f64).sqrt();
    Some((coefficients.iter().copied().collect(), residual_std))
}

fn evaluate(coefficients: &[f64], r: f64) -> f64 {
    let x = r.log10();
    coefficients.iter().rev().fold(0.0, |acc, c| acc * x + c)
}

pub fn line_from_regression(
    request: &RegressionRequest,
) -> Result<RegressionLine, Vec<RegressionError>> {
    let mut errors = Vec::new();
    let degree = request.degree;
    if !(1..=2).contains(&degree) {
        errors.push(RegressionError::Degree(degree));
    }
    for (name, value) in [
        ("line_length_m", request.line_length_m),
        ("receiver_distance_m", request.receiver_distance_m),
    ] {
        if !(value.is_finite() && value > 0.0 && value <= MAX_LENGTH_M) {
            errors.push(RegressionError::Length { name, value });
        }
    }
    for (index, point) in request.points.iter().enumerate() {
        if !(point.distance_m.is_finite()
            && point.distance_m > 0.0
            && point.distance_m <= MAX_LENGTH_M)
        {
            errors.push(RegressionError::Distance {
                index,
                distance_m: point.distance_m,
            });
        }
    }
    // Residual spread needs one point more than coefficients; the fit needs p distinct distances.
    let (needed, distinct) = (degree.saturating_add(2), degree.saturating_add(1));
    if errors.is_empty() {
        let mut distances: Vec<f64> = request.points.iter().map(|p| p.distance_m).collect();
        distances.sort_by(f64::total_cmp);
        distances.dedup();
        if request.points.len() < needed || distances.len() < distinct {
            errors.push(RegressionError::TooFewPoints {
                degree,
                needed,
                distinct,
                given: request.points.len(),
            });
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }

    let d = request.receiver_distance_m;
    let half = 0.5 * request.line_length_m;
    // x = d·tan θ: the integrand 10^(TM_P/10)·d·sec²θ is smooth in θ for any L/d, so a fixed
    // number of nodes (64 panels of 8) serves every line length and distance.
    let theta_end = (half / d).atan();
    let mut rule = Rule::default();
    rule.add_interval(0.0, theta_end, theta_end / 64.0);

    let mut fits = Vec::new();
    let mut dropped = Vec::new();
    let mut levels = Vec::new();
    for band in Band::all() {
        let (xs, ys): (Vec<f64>, Vec<f64>) = request
            .points
            .iter()
            .filter_map(|p| {
                p.point_transfer_mobility
                    .get(band)
                    .map(|tm| (p.distance_m.log10(), tm))
            })
            .unzip();
        if xs.is_empty() {
            continue;
        }
        let fitted = (xs.len() >= needed)
            .then(|| fit(&xs, &ys, degree))
            .flatten();
        let Some((coefficients, residual_std_db)) = fitted else {
            dropped.push((band, xs.len()));
            continue;
        };
        let power = 2.0
            * rule.integrate(|theta| {
                let secant = 1.0 / theta.cos();
                10f64.powf(evaluate(&coefficients, d * secant) / 10.0) * d * secant * secant
            });
        let level = 10.0 * power.log10();
        if !level.is_finite() {
            return Err(vec![RegressionError::NonFinite(band)]);
        }
        levels.push((band, level));
        fits.push(BandFit {
            band,
            coefficients_db: coefficients,
            residual_std_db,
            points: xs.len(),
        });
    }
    if fits.is_empty() {
        return Err(vec![RegressionError::NoBandFits(degree)]);
    }
    let measured = request.points.iter().map(|p| p.distance_m);
    Ok(RegressionLine {
        line_transfer_mobility: BandSpectrum::from_canonical(levels),
        fits,
        dropped,
        measured_range_m: [
            measured.clone().fold(f64::MAX, f64::min),
            measured.fold(f64::MIN, f64::max),
        ],
        integrated_range_m: [d, (d * d + half * half).sqrt()],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(distance_m: f64, level: f64) -> RegressionPoint {
        RegressionPoint {
            distance_m,
            point_transfer_mobility: BandSpectrum::from_canonical([(
                Band::from_frequency(10.0).unwrap(),
                level,
            )]),
        }
    }

    // Points exactly on TM_P = −80 − 20·lg r (spherical spreading of the amplitude): the fit
    // recovers the line with zero residual, and the line integral of 10^(TM_P/10) = 1e-8/r² over
    // an infinite-ish line is 1e-8·π/d, so TM_L = 10·lg(1e-8·(2/d)·atan(L/2d)).
    #[test]
    fn exact_power_law_is_recovered_and_integrated() {
        let points: Vec<RegressionPoint> = [4.0, 8.0, 16.0, 32.0, 64.0]
            .iter()
            .map(|&r: &f64| point(r, -80.0 - 20.0 * r.log10()))
            .collect();
        for degree in [1, 2] {
            let line = line_from_regression(&RegressionRequest {
                points: points.clone(),
                degree,
                line_length_m: 100.0,
                receiver_distance_m: 16.0,
            })
            .unwrap();
            let fit = &line.fits[0];
            assert!(
                (fit.coefficients_db[0] + 80.0).abs() < 1e-9
                    && (fit.coefficients_db[1] + 20.0).abs() < 1e-9
            );
            assert!(fit.residual_std_db < 1e-9);
            let expected = 10.0 * (1e-8 * 2.0 / 16.0 * (50.0f64 / 16.0).atan()).log10();
            let tm_l = line.line_transfer_mobility.iter().next().unwrap().1;
            assert!(
                (tm_l - expected).abs() < 1e-6,
                "degree {degree}: {tm_l} vs {expected}"
            );
            assert!(!line.extrapolates());
        }
    }

    // Residual standard deviation by hand: points at lg r = 0, 1, 2, 3 with TM = 0, 1, 1, 3
    // (r = 1, 10, 100, 1000). Least squares line: slope 0.9, intercept −0.1; residuals 0.1, 0.2,
    // −0.7, 0.4; Σ² = 0.7; s = √(0.7/2) = 0.5916.
    #[test]
    fn residual_spread_matches_a_hand_computation() {
        let points = vec![
            point(1.0, 0.0),
            point(10.0, 1.0),
            point(100.0, 1.0),
            point(1000.0, 3.0),
        ];
        let line = line_from_regression(&RegressionRequest {
            points,
            degree: 1,
            line_length_m: 10.0,
            receiver_distance_m: 10.0,
        })
        .unwrap();
        let fit = &line.fits[0];
        assert!((fit.coefficients_db[0] + 0.1).abs() < 1e-9);
        assert!((fit.coefficients_db[1] - 0.9).abs() < 1e-9);
        assert!((fit.residual_std_db - (0.35f64).sqrt()).abs() < 1e-9);
        assert_eq!(fit.points, 4);
    }

    #[test]
    fn too_few_points_for_the_degree_are_refused() {
        let three = vec![point(4.0, -90.0), point(8.0, -95.0), point(16.0, -100.0)];
        let request = |points: Vec<RegressionPoint>, degree| RegressionRequest {
            points,
            degree,
            line_length_m: 50.0,
            receiver_distance_m: 16.0,
        };
        assert!(line_from_regression(&request(three.clone(), 1)).is_ok());
        assert!(matches!(
            line_from_regression(&request(three, 2)).unwrap_err()[0],
            RegressionError::TooFewPoints { needed: 4, .. }
        ));
        let same_distance = vec![point(8.0, -90.0), point(8.0, -91.0), point(8.0, -92.0)];
        assert!(matches!(
            line_from_regression(&request(same_distance, 1)).unwrap_err()[0],
            RegressionError::TooFewPoints { .. }
        ));
        assert!(matches!(
            line_from_regression(&request(vec![point(-1.0, 0.0)], 3)).unwrap_err()[..],
            [RegressionError::Degree(3), RegressionError::Distance { .. }]
        ));
    }

    #[test]
    fn integrating_beyond_the_measured_distances_is_flagged() {
        let points = vec![point(8.0, -90.0), point(16.0, -96.0), point(24.0, -99.0)];
        let line = line_from_regression(&RegressionRequest {
            points,
            degree: 1,
            line_length_m: 100.0,
            receiver_distance_m: 16.0,
        })
        .unwrap();
        assert!(line.extrapolates());
        assert!((line.integrated_range_m[1] - (16.0f64 * 16.0 + 2500.0).sqrt()).abs() < 1e-12);
    }
}
