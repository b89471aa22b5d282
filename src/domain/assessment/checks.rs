//! Checks on the measurements themselves: what a careful engineer would flag. They only ever
//! add warnings; nothing is dropped or changed because of them.

use super::{Measurement, Warning};
use crate::domain::reference::ForceDensity;
use crate::domain::spectrum::BandSpectrum;
use crate::domain::statistics::summarise;

/// A force density this many standard deviations from the others' mean is flagged.
pub const OUTLIER_STANDARD_DEVIATIONS: f64 = 3.0;

/// Velocity and transfer-mobility distances differing by more than this fraction are flagged.
pub const DISTANCE_TOLERANCE: f64 = 0.01;

/// Outliers, distance mismatches and bands below the noise floor, per measurement.
///
/// The outlier test compares each measurement with the mean and sample standard deviation of the
/// vehicle's *other* measurements (leave-one-out): including the value itself bounds its z-score
/// by (n − 1)/√n, which cannot exceed 3 for fewer than 11 measurements. It needs at least three
/// measurements, so that the others have a spread.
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
                if (level - summary.mean).abs() > OUTLIER_STANDARD_DEVIATIONS * std && std > 0.0 {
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
