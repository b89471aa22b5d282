//! How sure a classification is: statistics over a vehicle's measurements, Welch intervals of
//! ΔTVI, and the confidence of each class against its threshold.

use crate::domain::bands::Band;
use crate::domain::classification::{TIE_TOLERANCE_DB, Threshold};
use crate::domain::indicator::{Indicator, PerIndicator, track_independent_vehicle_indicator};
use crate::domain::profile::WeightingSet;
use crate::domain::reference::ForceDensity;
use crate::domain::spectrum::BandSpectrum;
use crate::domain::statistics::{IntervalUnavailable, Summary, summarise, welch_interval};

/// Confidence level of the intervals.
pub const CONFIDENCE_LEVEL: f64 = 0.95;

/// Where the 95 % interval of ΔTVI lies relative to the class thresholds ±t.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Confidence {
    /// The reference vehicle itself.
    Reference,
    /// The whole interval is at or beyond −t or +t: the vehicle is surely lower or higher.
    BeyondThreshold,
    /// The whole interval lies inside (−t, +t): surely comparable.
    WithinComparable,
    /// The interval crosses −t or +t: the class could be another.
    StraddlesBoundary,
    /// No interval could be given.
    Undetermined,
}

/// Why there is no interval, or the interval.
pub type Interval = Result<[f64; 2], IntervalUnavailable>;

#[derive(Clone, Debug, PartialEq)]
pub struct VehicleUncertainty {
    /// Per band: mean, sample standard deviation and count of the measurements' force densities
    /// (empty for a force density given directly).
    pub force_density: Vec<(Band, Summary)>,
    /// TVI of each measurement over the bands the assessment used (empty when given directly).
    pub measurement_tvi_db: Vec<PerIndicator<f64>>,
    /// Mean, standard deviation and count of the per-measurement TVIs; a given force density
    /// counts as one observation.
    pub tvi: PerIndicator<Summary>,
    /// 95 % interval of mean TVI − mean TVI of the reference (`None` for the reference itself).
    pub delta_ci95_db: PerIndicator<Option<Interval>>,
    pub confidence: PerIndicator<Confidence>,
}

/// Where an interval lies relative to ±t (tolerant of rounding at the boundaries).
pub fn confidence(interval: [f64; 2], threshold: Threshold) -> Confidence {
    let t = threshold.db();
    let [low, high] = interval;
    if high <= -t + TIE_TOLERANCE_DB || low >= t - TIE_TOLERANCE_DB {
        Confidence::BeyondThreshold
    } else if low > -t + TIE_TOLERANCE_DB && high < t - TIE_TOLERANCE_DB {
        Confidence::WithinComparable
    } else {
        Confidence::StraddlesBoundary
    }
}

/// What the measurements of one vehicle show, before comparing with the reference.
struct Observed {
    force_density: Vec<(Band, Summary)>,
    measurement_tvi_db: Vec<PerIndicator<f64>>,
    tvi: PerIndicator<Summary>,
}

#[allow(clippy::too_many_arguments)]
pub fn vehicle_uncertainties(
    force_densities: &[BandSpectrum<ForceDensity>],
    per_measurement: &[Vec<BandSpectrum<ForceDensity>>],
    tvi: &[PerIndicator<f64>],
    weighting: &WeightingSet,
    bands_used: &PerIndicator<Vec<Band>>,
    reference: usize,
    thresholds: &PerIndicator<Threshold>,
) -> Vec<VehicleUncertainty> {
    // One band's levels over a vehicle's measurements, the buffer used for every band.
    let mut levels: Vec<f64> = Vec::new();
    let partial: Vec<Observed> = force_densities
        .iter()
        .zip(per_measurement)
        .zip(tvi)
        .map(|((mean, measured), tvi)| {
            let band_stats = mean
                .bands()
                .filter_map(|band| {
                    levels.clear();
                    levels.extend(measured.iter().filter_map(|s| s.get(band)));
                    summarise(&levels).map(|summary| (band, summary))
                })
                .collect();
            let measurement_tvi: Vec<PerIndicator<f64>> = measured
                .iter()
                .map(|lf| PerIndicator {
                    vibration: track_independent_vehicle_indicator(
                        lf,
                        &weighting.vibration,
                        &bands_used.vibration,
                    )
                    .expect("bands used are in every measurement"),
                    noise: track_independent_vehicle_indicator(
                        lf,
                        &weighting.noise,
                        &bands_used.noise,
                    )
                    .expect("bands used are in every measurement"),
                })
                .collect();
            let summary = PerIndicator::from_fn(|indicator| {
                let values: Vec<f64> = if measurement_tvi.is_empty() {
                    vec![*tvi.get(indicator)]
                } else {
                    measurement_tvi.iter().map(|t| *t.get(indicator)).collect()
                };
                summarise(&values).expect("at least one value")
            });
            Observed {
                force_density: band_stats,
                measurement_tvi_db: measurement_tvi,
                tvi: summary,
            }
        })
        .collect();

    let reference_summary = partial[reference].tvi.clone();
    partial
        .into_iter()
        .enumerate()
        .map(
            |(
                index,
                Observed {
                    force_density,
                    measurement_tvi_db,
                    tvi,
                },
            )| {
                let delta_ci95_db = PerIndicator::from_fn(|indicator| {
                    (index != reference).then(|| {
                        welch_interval(
                            tvi.get(indicator),
                            reference_summary.get(indicator),
                            CONFIDENCE_LEVEL,
                        )
                    })
                });
                let confidence =
                    PerIndicator::from_fn(|indicator| match delta_ci95_db.get(indicator) {
                        None => Confidence::Reference,
                        Some(Ok(interval)) => confidence(*interval, *thresholds.get(indicator)),
                        Some(Err(_)) => Confidence::Undetermined,
                    });
                VehicleUncertainty {
                    force_density,
                    measurement_tvi_db,
                    tvi,
                    delta_ci95_db,
                    confidence,
                }
            },
        )
        .collect()
}

/// For consecutive vehicles of a ranking: whether the 95 % interval of their difference in mean
/// per-measurement TVI excludes zero.
pub fn distinguishable_neighbours(
    uncertainties: &[VehicleUncertainty],
    order: &[usize],
    indicator: Indicator,
) -> Vec<Option<bool>> {
    order
        .windows(2)
        .map(|pair| {
            let (a, b) = (&uncertainties[pair[0]].tvi, &uncertainties[pair[1]].tvi);
            welch_interval(b.get(indicator), a.get(indicator), CONFIDENCE_LEVEL)
                .ok()
                .map(|[low, high]| low > 0.0 || high < 0.0)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn confidence_places_the_interval_against_the_thresholds() {
        let t = Threshold::VIBRATION_DEFAULT;
        assert_eq!(confidence([1.2, 2.0], t), Confidence::BeyondThreshold);
        assert_eq!(confidence([-3.0, -1.0], t), Confidence::BeyondThreshold);
        assert_eq!(confidence([-0.5, 0.9], t), Confidence::WithinComparable);
        assert_eq!(confidence([0.5, 1.5], t), Confidence::StraddlesBoundary);
        assert_eq!(confidence([-2.0, 2.0], t), Confidence::StraddlesBoundary);
    }
}
