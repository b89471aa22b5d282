//! A whole assessment: force densities of several vehicles, both indicators, their differences
//! to a reference vehicle, classes and rankings (method §4, §5, §7).

use super::bands::Band;
use super::classification::{Class, Threshold, classify, rank_ascending};
use super::force_density::{MeanKind, force_density, mean_force_density};
use super::indicator::{Indicator, PerIndicator, track_independent_vehicle_indicator};
use super::profile::WeightingSet;
use super::reference::ForceDensity;
use super::spectrum::BandSpectrum;

pub mod checks;
mod measurement;
pub mod uncertainty;

pub use measurement::{Measurement, Warning};
pub use uncertainty::{Confidence, VehicleUncertainty};

/// Where a vehicle's force density comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum ForceDensitySource {
    /// One or more measurements (non-empty).
    Measurements(Vec<Measurement>),
    /// A force density given directly (measured elsewhere, or predicted by the caller).
    Given(BandSpectrum<ForceDensity>),
    /// A force density predicted by this service from the vehicle's parameters.
    Predicted(BandSpectrum<ForceDensity>),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Vehicle {
    pub source: ForceDensitySource,
}

/// A force density plus a correction per band, over the bands both have.
fn transposed(
    spectrum: &BandSpectrum<ForceDensity>,
    correction: &[(Band, f64)],
) -> BandSpectrum<ForceDensity> {
    BandSpectrum::from_canonical(spectrum.iter().filter_map(|(band, level)| {
        let (_, delta) = correction.iter().find(|(b, _)| *b == band)?;
        Some((band, level + delta))
    }))
}

/// How an assessment treats bands some vehicle lacks (method §5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum BandPolicy {
    /// Every band of the weighting's range must be present.
    #[default]
    Strict,
    /// Sum every vehicle over the bands all of them share within the range.
    Common,
}

/// A validated assessment.
#[derive(Clone, Debug)]
pub struct Assessment<'a> {
    pub vehicles: &'a [Vehicle],
    /// Index into `vehicles`.
    pub reference_vehicle: usize,
    pub weighting: &'a WeightingSet,
    pub band_policy: BandPolicy,
    pub mean: MeanKind,
    pub thresholds: PerIndicator<Threshold>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct VehicleResult {
    pub force_density: BandSpectrum<ForceDensity>,
    /// TVI_1 in dB re 5e-8 m/s (W_m), TVI_2 in dB(A) re 2e-5 Pa.
    pub tvi_db: PerIndicator<f64>,
    pub delta_tvi_db: PerIndicator<f64>,
    pub class: PerIndicator<Class>,
    pub rank: PerIndicator<usize>,
    pub warnings: Vec<Warning>,
    /// Statistics over the vehicle's measurements (see [`uncertainty`]).
    pub uncertainty: VehicleUncertainty,
}

#[derive(Clone, Debug, PartialEq)]
pub struct AssessmentResult {
    pub vehicles: Vec<VehicleResult>,
    /// Vehicle indices by ascending TVI.
    pub ranking: PerIndicator<Vec<usize>>,
    /// Bands each indicator was summed over (the same for every vehicle).
    pub bands_used: PerIndicator<Vec<Band>>,
    /// Bands of the weighting's range left out under the `common` policy.
    pub bands_left_out: PerIndicator<Vec<Band>>,
    /// For each vehicle in `ranking` but the last, whether it is distinguishable from the next
    /// one: the 95 % interval of their difference excludes 0 (`None`: no interval).
    pub distinguishable_from_next: PerIndicator<Vec<Option<bool>>>,
}

/// Why an assessment cannot be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum AssessmentError {
    #[error("bands of the weighting range are missing from some force densities")]
    MissingBands(Vec<MissingBands>),
    #[error("the vehicles share no band of the {} weighting range", .0.name())]
    NoCommonBands(Indicator),
    #[error("a result is not a finite number")]
    NonFinite(Vec<NonFinite>),
}

#[derive(Clone, Debug, PartialEq)]
pub struct MissingBands {
    pub vehicle: usize,
    pub indicator: Indicator,
    pub bands: Vec<Band>,
}

/// Where a non-finite number arose.
#[derive(Clone, Debug, PartialEq)]
pub enum NonFinite {
    ForceDensity {
        vehicle: usize,
        measurement: Option<usize>,
        band: Band,
    },
    Indicator {
        vehicle: usize,
        indicator: Indicator,
    },
}

impl Assessment<'_> {
    pub fn evaluate(&self) -> Result<AssessmentResult, AssessmentError> {
        let (force_densities, per_measurement, mut warnings) = self.force_densities()?;
        let bands_used = self.bands_to_sum(&force_densities)?;
        let ranges = PerIndicator {
            vibration: self.weighting.vibration.bands().collect::<Vec<_>>(),
            noise: self.weighting.noise.bands().collect::<Vec<_>>(),
        };
        let bands_left_out = ranges.map(|indicator, range| {
            let used = bands_used.get(indicator);
            range
                .iter()
                .copied()
                .filter(|b| !used.contains(b))
                .collect()
        });

        let tvi: Vec<PerIndicator<f64>> = force_densities
            .iter()
            .map(|lf| PerIndicator {
                vibration: track_independent_vehicle_indicator(
                    lf,
                    &self.weighting.vibration,
                    &bands_used.vibration,
                )
                .expect("bands_to_sum never returns an empty set"),
                noise: track_independent_vehicle_indicator(
                    lf,
                    &self.weighting.noise,
                    &bands_used.noise,
                )
                .expect("bands_to_sum never returns an empty set"),
            })
            .collect();
        let reference = &tvi[self.reference_vehicle];
        let delta: Vec<PerIndicator<f64>> = tvi
            .iter()
            .map(|t| PerIndicator {
                vibration: t.vibration - reference.vibration,
                noise: t.noise - reference.noise,
            })
            .collect();

        let non_finite: Vec<NonFinite> = tvi
            .iter()
            .zip(&delta)
            .enumerate()
            .flat_map(|(vehicle, (t, d))| {
                Indicator::BOTH.into_iter().filter_map(move |indicator| {
                    (!(t.get(indicator).is_finite() && d.get(indicator).is_finite()))
                        .then_some(NonFinite::Indicator { vehicle, indicator })
                })
            })
            .collect();
        if !non_finite.is_empty() {
            return Err(AssessmentError::NonFinite(non_finite));
        }

        let ranked = PerIndicator::from_fn(|indicator| {
            let values: Vec<f64> = tvi.iter().map(|t| *t.get(indicator)).collect();
            rank_ascending(&values)
        });

        let uncertainties = uncertainty::vehicle_uncertainties(
            &force_densities,
            &per_measurement,
            &tvi,
            self.weighting,
            &bands_used,
            self.reference_vehicle,
            &self.thresholds,
        );
        let distinguishable_from_next = ranked.map(|indicator, (_, order)| {
            uncertainty::distinguishable_neighbours(&uncertainties, order, indicator)
        });
        for (vehicle, warnings) in warnings.iter_mut().enumerate() {
            if let ForceDensitySource::Measurements(measurements) = &self.vehicles[vehicle].source {
                warnings.extend(checks::measurement_checks(
                    measurements,
                    &per_measurement[vehicle],
                ));
            }
        }

        let vehicles = force_densities
            .into_iter()
            .zip(warnings)
            .zip(uncertainties)
            .enumerate()
            .map(
                |(index, ((force_density, warnings), uncertainty))| VehicleResult {
                    force_density,
                    tvi_db: tvi[index].clone(),
                    delta_tvi_db: delta[index].clone(),
                    class: PerIndicator::from_fn(|indicator| {
                        if index == self.reference_vehicle {
                            Class::Reference
                        } else {
                            classify(
                                *delta[index].get(indicator),
                                *self.thresholds.get(indicator),
                            )
                        }
                    }),
                    rank: ranked.map(|_, (ranks, _)| ranks[index]),
                    warnings,
                    uncertainty,
                },
            )
            .collect();

        Ok(AssessmentResult {
            vehicles,
            ranking: ranked.map(|_, (_, order)| order.clone()),
            bands_used,
            bands_left_out,
            distinguishable_from_next,
        })
    }

    /// Each vehicle's force density (method §4), the force densities of its measurements (none
    /// for a given force density), and the warnings its measurements raise.
    #[allow(clippy::type_complexity)]
    fn force_densities(
        &self,
    ) -> Result<
        (
            Vec<BandSpectrum<ForceDensity>>,
            Vec<Vec<BandSpectrum<ForceDensity>>>,
            Vec<Vec<Warning>>,
        ),
        AssessmentError,
    > {
        let mut spectra = Vec::with_capacity(self.vehicles.len());
        let mut all_measured = Vec::with_capacity(self.vehicles.len());
        let mut all_warnings = Vec::with_capacity(self.vehicles.len());
        let mut non_finite = Vec::new();
        for (vehicle_index, vehicle) in self.vehicles.iter().enumerate() {
            let mut warnings = Vec::new();
            let mut measured_spectra = Vec::new();
            let spectrum = match &vehicle.source {
                ForceDensitySource::Given(spectrum) | ForceDensitySource::Predicted(spectrum) => {
                    spectrum.clone()
                }
                ForceDensitySource::Measurements(measurements) => {
                    let mut per_measurement = Vec::with_capacity(measurements.len());
                    for (measurement_index, measurement) in measurements.iter().enumerate() {
                        let mut measured =
                            force_density(&measurement.velocity, &measurement.transfer_mobility);
                        if let Some(correction) = &measurement.force_density_correction_db {
                            measured.force_density =
                                transposed(&measured.force_density, correction);
                        }
                        if !(measured.velocity_only.is_empty()
                            && measured.transfer_mobility_only.is_empty())
                        {
                            warnings.push(Warning::UnpairedBands {
                                measurement: measurement_index,
                                velocity_only: measured.velocity_only,
                                transfer_mobility_only: measured.transfer_mobility_only,
                            });
                        }
                        non_finite.extend(
                            measured
                                .force_density
                                .iter()
                                .filter(|(_, l)| !l.is_finite())
                                .map(|(band, _)| NonFinite::ForceDensity {
                                    vehicle: vehicle_index,
                                    measurement: Some(measurement_index),
                                    band,
                                }),
                        );
                        per_measurement.push(measured.force_density);
                    }
                    let (mean, partial) = mean_force_density(&per_measurement, self.mean);
                    measured_spectra = per_measurement;
                    if !partial.is_empty() {
                        warnings.push(Warning::BandsNotInEveryMeasurement { bands: partial });
                    }
                    non_finite.extend(mean.iter().filter(|(_, l)| !l.is_finite()).map(
                        |(band, _)| NonFinite::ForceDensity {
                            vehicle: vehicle_index,
                            measurement: None,
                            band,
                        },
                    ));
                    mean
                }
            };
            spectra.push(spectrum);
            all_measured.push(measured_spectra);
            all_warnings.push(warnings);
        }
        if !non_finite.is_empty() {
            // A measurement-level overflow also makes the mean non-finite; report the cause once.
            non_finite.dedup_by(|later, earlier| match (later, earlier) {
                (
                    NonFinite::ForceDensity {
                        vehicle: v1,
                        measurement: None,
                        band: b1,
                    },
                    NonFinite::ForceDensity {
                        vehicle: v2,
                        band: b2,
                        ..
                    },
                ) => v1 == v2 && b1 == b2,
                _ => false,
            });
            return Err(AssessmentError::NonFinite(non_finite));
        }
        Ok((spectra, all_measured, all_warnings))
    }

    /// The bands each indicator is summed over, by the band policy (method §5).
    fn bands_to_sum(
        &self,
        force_densities: &[BandSpectrum<ForceDensity>],
    ) -> Result<PerIndicator<Vec<Band>>, AssessmentError> {
        let range = |indicator: Indicator| -> Vec<Band> {
            match indicator {
                Indicator::Vibration => self.weighting.vibration.bands().collect(),
                Indicator::Noise => self.weighting.noise.bands().collect(),
            }
        };
        match self.band_policy {
            BandPolicy::Strict => {
                let missing: Vec<MissingBands> = force_densities
                    .iter()
                    .enumerate()
                    .flat_map(|(vehicle, lf)| {
                        Indicator::BOTH.into_iter().filter_map(move |indicator| {
                            let bands: Vec<Band> = range(indicator)
                                .into_iter()
                                .filter(|&b| !lf.contains(b))
                                .collect();
                            (!bands.is_empty()).then_some(MissingBands {
                                vehicle,
                                indicator,
                                bands,
                            })
                        })
                    })
                    .collect();
                if missing.is_empty() {
                    Ok(PerIndicator::from_fn(range))
                } else {
                    Err(AssessmentError::MissingBands(missing))
                }
            }
            BandPolicy::Common => {
                let shared = |indicator: Indicator| -> Result<Vec<Band>, AssessmentError> {
                    let bands: Vec<Band> = range(indicator)
                        .into_iter()
                        .filter(|&b| force_densities.iter().all(|lf| lf.contains(b)))
                        .collect();
                    if bands.is_empty() {
                        Err(AssessmentError::NoCommonBands(indicator))
                    } else {
                        Ok(bands)
                    }
                };
                Ok(PerIndicator {
                    vibration: shared(Indicator::Vibration)?,
                    noise: shared(Indicator::Noise)?,
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::reference::{NoiseWeighting, VibrationWeighting};

    fn weighting(range: usize) -> WeightingSet {
        WeightingSet {
            vibration: BandSpectrum::<VibrationWeighting>::from_canonical(
                Band::all().take(range).map(|b| (b, 0.0)),
            ),
            noise: BandSpectrum::<NoiseWeighting>::from_canonical(
                Band::all().take(range).map(|b| (b, -10.0)),
            ),
        }
    }

    fn given(levels: &[f64]) -> Vehicle {
        Vehicle {
            source: ForceDensitySource::Given(BandSpectrum::from_canonical(
                Band::all().zip(levels.iter().copied()),
            )),
        }
    }

    fn assessment<'a>(
        weighting: &'a WeightingSet,
        vehicles: &'a [Vehicle],
        policy: BandPolicy,
    ) -> Assessment<'a> {
        Assessment {
            vehicles,
            reference_vehicle: 0,
            weighting,
            band_policy: policy,
            mean: MeanKind::Arithmetic,
            thresholds: PerIndicator {
                vibration: Threshold::VIBRATION_DEFAULT,
                noise: Threshold::NOISE_DEFAULT,
            },
        }
    }

    #[test]
    fn vehicles_are_classified_and_ranked_against_the_reference() {
        let w = weighting(2);
        let result = assessment(
            &w,
            &[
                given(&[50.0, 50.0]),
                given(&[48.0, 48.0]),
                given(&[50.5, 50.5]),
            ],
            BandPolicy::Strict,
        )
        .evaluate()
        .unwrap();
        let v = &result.vehicles;
        assert_eq!(v[0].class.vibration, Class::Reference);
        assert_eq!(v[1].class.vibration, Class::Lower);
        assert_eq!(v[2].class.vibration, Class::Comparable);
        assert!((v[1].delta_tvi_db.vibration + 2.0).abs() < 1e-12);
        assert_eq!(result.ranking.vibration, vec![1, 0, 2]);
        assert_eq!(v[0].rank.noise, 2);
        assert!((v[0].tvi_db.noise - (40.0 + 3.0103)).abs() < 1e-4);
    }

    #[test]
    fn strict_policy_lists_missing_bands_per_vehicle() {
        let w = weighting(3);
        let err = assessment(
            &w,
            &[given(&[50.0, 50.0, 50.0]), given(&[50.0])],
            BandPolicy::Strict,
        )
        .evaluate()
        .unwrap_err();
        let AssessmentError::MissingBands(missing) = err else {
            panic!("{err:?}")
        };
        assert_eq!(missing.len(), 2);
        assert_eq!(missing[0].vehicle, 1);
        assert_eq!(missing[0].bands.len(), 2);
    }

    #[test]
    fn common_policy_sums_every_vehicle_over_shared_bands() {
        let w = weighting(3);
        let result = assessment(
            &w,
            &[given(&[50.0, 50.0, 50.0]), given(&[50.0, 50.0])],
            BandPolicy::Common,
        )
        .evaluate()
        .unwrap();
        assert_eq!(result.bands_used.vibration.len(), 2);
        assert_eq!(result.bands_left_out.vibration.len(), 1);
        assert_eq!(result.vehicles[1].delta_tvi_db.vibration, 0.0);
    }

    #[test]
    fn common_policy_without_shared_bands_is_an_error() {
        let w = weighting(3);
        let only_third = Vehicle {
            source: ForceDensitySource::Given(BandSpectrum::from_canonical([(
                Band::from_index(2).unwrap(),
                50.0,
            )])),
        };
        let err = assessment(&w, &[given(&[50.0]), only_third], BandPolicy::Common)
            .evaluate()
            .unwrap_err();
        assert_eq!(err, AssessmentError::NoCommonBands(Indicator::Vibration));
    }

    #[test]
    fn overflowing_force_density_is_reported_not_returned() {
        let w = weighting(1);
        let band = Band::from_index(0).unwrap();
        let measurement = Measurement::new(
            BandSpectrum::from_canonical([(band, 1e308)]),
            BandSpectrum::from_canonical([(band, -1e308)]),
        );
        let vehicle = Vehicle {
            source: ForceDensitySource::Measurements(vec![measurement]),
        };
        let err = assessment(&w, &[vehicle], BandPolicy::Strict)
            .evaluate()
            .unwrap_err();
        assert!(
            matches!(err, AssessmentError::NonFinite(ref v) if v.len() == 1),
            "{err:?}"
        );
    }
}
