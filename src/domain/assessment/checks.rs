//! Checks on the measurements themselves: what a careful engineer would flag. They only ever
//! add warnings; nothing is dropped or changed because of them.

use super::{Measurement, Warning};
use crate::domain::reference::ForceDensity;
use crate::domain::spectrum::BandSpectrum;
use crate::domain::statistics::{student_t_quantile, summarise};

/// Two-sided coverage of "three standard deviations" of a normal distribution (99.73 %).
pub const THREE_SIGMA_COVERAGE: f64 = 0.997_300_203_936_74;

/// Velocity and transfer-mobility distances differing by more than this fraction are flagged.
pub const DISTANCE_TOLERANCE: f64 = 0.01;

/// Outliers, distance mismatches and bands below the noise floor, per measurement.
///
/// The outlier test compares each measurement with the vehicle's *other* measurements
/// (leave-one-out): including the value itself bounds its z-score by (n − 1)/√n, which cannot
/// exceed 3 for fewer than 11 measurements. "More than three standard deviations" is taken as
/// outside the 3σ-equivalent (99.73 %) prediction interval of the others,
/// m ± t(0.99865; k − 1)·s·√(1 + 1/k) for k others with mean m and spread s: with many
/// measurements that is m ± 3s, with few it widens, as a spread estimated from two or three
/// values must (the factor t·√(1 + 1/k) is 289 for k = 2, 7.25 for k = 5, 3.33 for k = 30;
/// scipy.stats.t.ppf). It needs at least three
/// measurements.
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
    if force_densities.len() >= 3 {
        for (index, spectrum) in force_densities.iter().enumerate() {
            for (band, level) in spectrum.iter() {
                let others: Vec<f64> = force_densities
                    .iter()
                    .enumerate()
                    .filter(|&(other, _)| other != index)
                    .filter_map(|(_, s)| s.get(band))
                    .collect();
                let Some(summary) = summarise(&others) else {
                    continue;
                };
                let Some(std) = summary.std_dev else { continue };
                let k = summary.count as f64;
                let Some(t) = student_t_quantile(0.5 + THREE_SIGMA_COVERAGE / 2.0, k - 1.0) else {
                    continue;
                };
                let limit = t * std * (1.0 + 1.0 / k).sqrt();
                if std > 0.0 && (level - summary.mean).abs() > limit {
                    warnings.push(Warning::ForceDensityOutlier {
                        measurement: index,
                        band,
                        level_db: level,
                        others_mean_db: summary.mean,
                        others_std_db: std,
                    });
                }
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

    // Three passages that differ by their usual spread are not outliers.
    #[test]
    fn three_ordinary_measurements_raise_no_flag() {
        let levels = [50.0, 50.9, 49.4];
        let spectra: Vec<BandSpectrum<ForceDensity>> =
            levels.iter().map(|&l| spectrum(l)).collect();
        let measurements: Vec<Measurement> = levels
            .iter()
            .map(|_| Measurement::new(spectrum(0.0), spectrum(0.0)))
            .collect();
        assert!(measurement_checks(&measurements, &spectra).is_empty());
    }

    #[test]
    fn a_measurement_far_from_the_others_is_flagged() {
        let levels = [50.0, 50.5, 49.5, 50.2, 49.8, 58.0];
        let spectra: Vec<BandSpectrum<ForceDensity>> =
            levels.iter().map(|&l| spectrum(l)).collect();
        let measurements: Vec<Measurement> = levels
            .iter()
            .map(|_| Measurement::new(spectrum(0.0), spectrum(0.0)))
            .collect();
        let warnings = measurement_checks(&measurements, &spectra);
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
