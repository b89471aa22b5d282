//! Checks on the measurements themselves: what a careful engineer would flag. They only ever
//! add warnings; nothing is dropped or changed because of them.

use super::measurement::{Measurement, Warning};
use crate::domain::bands::BAND_COUNT;
use crate::domain::reference::ForceDensity;
use crate::domain::spectrum::BandSpectrum;
use crate::domain::statistics::student_t_quantile;

/// Two-sided coverage of "three standard deviations" of a normal distribution (99.73 %).
pub const THREE_SIGMA_COVERAGE: f64 = 0.997_300_203_936_74;

/// Velocity and transfer-mobility distances differing by more than this fraction are flagged.
pub const DISTANCE_TOLERANCE: f64 = 0.01;

/// Outliers, distance mismatches and bands below the noise floor, per measurement.
///
/// The outlier test compares each measurement with the vehicle's *other* measurements
/// (leave-one-out: including the value itself bounds its z-score by (n − 1)/√n, which cannot exceed
/// 3 for fewer than 11 measurements), and counts as "more than three standard deviations" a level
/// outside the 3σ-equivalent (99.73 %) prediction interval m ± t(0.99865; ν)·s·√(1 + 1/k) of the k
/// others with mean m. The spread s is pooled over the bands (passage-to-passage scatter in dB is
/// much alike across bands), so that ν = Σ(k − 1) is large and the interval is close to ±3s·√(1+1/k)
/// even for three passages; a spread estimated from two values in one band alone would give
/// t = 236. It needs at least three measurements.
pub fn measurement_checks(
    measurements: &[Measurement],
    force_densities: &[BandSpectrum<ForceDensity>],
) -> Vec<Warning> {
    let mut warnings = Vec::new();
    for (index, measurement) in measurements.iter().enumerate() {
        if let (Some(velocity), Some(mobility)) = (
            measurement.velocity_distance_m,
            measurement.transfer_mobility_distance_m,
        ) && (velocity - mobility).abs() > DISTANCE_TOLERANCE * velocity.max(mobility)
        {
            warnings.push(Warning::DistanceMismatch {
                measurement: index,
                velocity_distance_m: velocity,
                transfer_mobility_distance_m: mobility,
            });
        }
        if let Some(floor) = &measurement.transfer_mobility_noise_floor {
            let below: Vec<_> = measurement
                .transfer_mobility
                .iter()
                .filter(|&(band, level)| floor.get(band).is_some_and(|f| level < f))
                .map(|(band, _)| band)
                .collect();
            if !below.is_empty() {
                warnings.push(Warning::BelowNoiseFloor {
                    measurement: index,
                    bands: below,
                });
            }
        }
    }
    warnings.extend(outliers(force_densities));
    warnings
}

/// Leave-one-out outliers per measurement and band, in O(measurements × bands).
fn outliers(force_densities: &[BandSpectrum<ForceDensity>]) -> Vec<Warning> {
    let n = force_densities.len();
    if n < 3 {
        return Vec::new();
    }
    // Per band: count, mean and sum of squared deviations over all measurements that have it.
    let mut count = [0usize; BAND_COUNT];
    let mut sum = [0.0f64; BAND_COUNT];
    for spectrum in force_densities {
        for (band, level) in spectrum.iter() {
            count[band.position()] += 1;
            sum[band.position()] += level;
        }
    }
    let mean: Vec<f64> = (0..BAND_COUNT)
        .map(|b| {
            if count[b] > 0 {
                sum[b] / count[b] as f64
            } else {
                0.0
            }
        })
        .collect();
    let mut squares = [0.0f64; BAND_COUNT];
    for spectrum in force_densities {
        for (band, level) in spectrum.iter() {
            squares[band.position()] += (level - mean[band.position()]).powi(2);
        }
    }
    let mut warnings = Vec::new();
    let mut quantiles = std::collections::HashMap::new();
    for (index, spectrum) in force_densities.iter().enumerate() {
        // Without measurement `index`, band b has k = count − 1 values, mean μ − d/k and
        // squared deviations S − d²·count/k, with d its deviation from the full mean μ.
        let mut pooled_squares = 0.0;
        let mut dof = 0usize;
        for (band, level) in spectrum.iter() {
            let b = band.position();
            if count[b] >= 3 {
                let d = level - mean[b];
                let k = (count[b] - 1) as f64;
                pooled_squares += (squares[b] - d * d * count[b] as f64 / k).max(0.0);
                dof += count[b] - 2;
            }
        }
        if dof == 0 || !pooled_squares.is_finite() {
            continue;
        }
        let std = (pooled_squares / dof as f64).sqrt();
        let t = *quantiles
            .entry(dof)
            .or_insert_with(|| student_t_quantile(0.5 + THREE_SIGMA_COVERAGE / 2.0, dof as f64));
        let Some(t) = t else { continue };
        for (band, level) in spectrum.iter() {
            let b = band.position();
            if count[b] < 3 {
                continue;
            }
            let d = level - mean[b];
            let k = (count[b] - 1) as f64;
            let others_mean = mean[b] - d / k;
            // With no spread at all, any difference beyond rounding stands out.
            let limit = (t * std * (1.0 + 1.0 / k).sqrt()).max(1e-6);
            if (level - others_mean).abs() > limit {
                warnings.push(Warning::ForceDensityOutlier {
                    measurement: index,
                    band,
                    level_db: level,
                    others_mean_db: others_mean,
                    others_std_db: std,
                });
            }
        }
    }
    warnings
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::bands::Band;

    fn spectrum<Q: crate::domain::reference::Quantity>(level: f64) -> BandSpectrum<Q> {
        BandSpectrum::from_canonical([(Band::from_frequency(10.0).unwrap(), level)])
    }

    #[test]
    fn the_prediction_factor_tends_to_three_standard_deviations() {
        let factor = |k: f64| {
            student_t_quantile(0.5 + THREE_SIGMA_COVERAGE / 2.0, k - 1.0).unwrap()
                * (1.0 + 1.0 / k).sqrt()
        };
        assert!((factor(1e6) - 3.0).abs() < 1e-3);
        assert!(
            (factor(2.0) / 288.775 - 1.0).abs() < 1e-3,
            "{}",
            factor(2.0)
        );
        assert!((factor(5.0) - 7.2519).abs() < 1e-3);
        assert!((factor(30.0) - 3.3346).abs() < 1e-3);
    }

    fn spread(levels: &[[f64; 5]]) -> Vec<BandSpectrum<ForceDensity>> {
        levels
            .iter()
            .map(|l| BandSpectrum::from_canonical(Band::all().zip(l.iter().copied())))
            .collect()
    }

    // Three passages with 0.5 dB scatter in five bands, one band of one passage 20 dB off: flagged,
    // thanks to the spread pooled over bands; nothing else is.
    #[test]
    fn a_band_far_off_among_three_passages_is_flagged() {
        let spectra = spread(&[
            [50.0, 51.0, 52.0, 53.0, 54.0],
            [50.5, 50.6, 52.4, 52.7, 54.5],
            [49.6, 51.3, 72.0, 53.4, 53.6],
        ]);
        let measurements: Vec<Measurement> = spectra
            .iter()
            .map(|_| Measurement::new(spectrum(0.0), spectrum(0.0)))
            .collect();
        let warnings = measurement_checks(&measurements, &spectra);
        assert!(!warnings.is_empty());
        assert!(
            warnings
                .iter()
                .all(|w| matches!(w, Warning::ForceDensityOutlier { measurement: 2, .. })),
            "{warnings:?}"
        );
    }

    /// The checks of measurements whose force densities are `levels` in one band.
    fn outlier_checks(levels: &[f64]) -> Vec<Warning> {
        let spectra: Vec<BandSpectrum<ForceDensity>> =
            levels.iter().map(|&l| spectrum(l)).collect();
        let measurements: Vec<Measurement> = levels
            .iter()
            .map(|_| Measurement::new(spectrum(0.0), spectrum(0.0)))
            .collect();
        measurement_checks(&measurements, &spectra)
    }

    // Three passages that differ by their usual spread are not outliers.
    #[test]
    fn three_ordinary_measurements_raise_no_flag() {
        assert!(outlier_checks(&[50.0, 50.9, 49.4]).is_empty());
    }

    #[test]
    fn a_measurement_far_from_the_others_is_flagged() {
        let warnings = outlier_checks(&[50.0, 50.5, 49.5, 50.2, 49.8, 58.0]);
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        assert!(matches!(
            warnings[0],
            Warning::ForceDensityOutlier { measurement: 5, .. }
        ));
    }

    #[test]
    fn distance_mismatch_and_noise_floor_are_flagged() {
        let mut m = Measurement::new(spectrum(60.0), spectrum(-140.0));
        m.velocity_distance_m = Some(16.0);
        m.transfer_mobility_distance_m = Some(16.5);
        m.transfer_mobility_noise_floor = Some(spectrum(-130.0));
        let warnings = measurement_checks(&[m], &[spectrum(0.0)]);
        assert!(matches!(warnings[0], Warning::DistanceMismatch { .. }));
        assert!(
            matches!(warnings[1], Warning::BelowNoiseFloor { ref bands, .. } if bands.len() == 1)
        );
        let mut same = Measurement::new(spectrum(60.0), spectrum(-140.0));
        same.velocity_distance_m = Some(16.0);
        same.transfer_mobility_distance_m = Some(16.1);
        assert!(measurement_checks(&[same], &[spectrum(0.0)]).is_empty());
    }
}
