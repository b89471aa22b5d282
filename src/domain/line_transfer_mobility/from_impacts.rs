//! TM_L as the incoherent sum over impacts along the line:
//! TM_L = 10·lg(Σ_i w_i·10^(TM_P,i/10)), w_i the trapezoidal weights of the impact positions
//! (method §6.3; FTA 2018 §6.6, line source from point sources).

use crate::domain::readable::readable;

use crate::domain::bands::{BAND_COUNT, Band};
use crate::domain::level::energetic_sum;
use crate::domain::reference::{LineTransferMobility, PointTransferMobility};
use crate::domain::spectrum::BandSpectrum;

/// Positions along the track are accepted up to 100 km from the origin.
pub const MAX_POSITION_M: f64 = 100_000.0;
/// Impacts closer than this are the same position.
pub const MIN_SPACING_M: f64 = 1e-3;

/// One hammer impact: its position along the track and TM_P from it to the receiver.
#[derive(Clone, Debug, PartialEq)]
pub struct Impact {
    pub position_m: f64,
    pub point_transfer_mobility: BandSpectrum<PointTransferMobility>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct LineFromImpacts {
    pub line_transfer_mobility: BandSpectrum<LineTransferMobility>,
    /// Length of line the impacts represent: from the first to the last position.
    pub line_length_m: f64,
    /// Trapezoidal weight of each impact, in the caller's order, in metres.
    pub weights_m: Vec<f64>,
    /// Bands some impacts lack: left out of TM_L.
    pub partial_bands: Vec<Band>,
}

/// Why impacts do not make a line; indices are the caller's.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ImpactError {
    #[error("needs impacts at two or more positions along the line")]
    TooFewImpacts,
    #[error("position {} m is not a finite number within 100 km", readable(.position_m))]
    NonFinitePosition { index: usize, position_m: f64 },
    #[error("position {} m is given twice (within 1 mm of index {first})", readable(.position_m))]
    DuplicatePosition {
        index: usize,
        first: usize,
        position_m: f64,
    },
    #[error("no band is common to all impacts")]
    NoCommonBand,
}

/// Trapezoidal weights for positions (any order, distinct): half the distance between each
/// position's neighbours, a half interval at either end.
fn trapezoidal_weights(positions: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..positions.len()).collect();
    order.sort_by(|&a, &b| positions[a].total_cmp(&positions[b]));
    let mut weights = vec![0.0; positions.len()];
    for (rank, &index) in order.iter().enumerate() {
        let left = if rank == 0 {
            positions[index]
        } else {
            positions[order[rank - 1]]
        };
        let right = if rank + 1 == order.len() {
            positions[index]
        } else {
            positions[order[rank + 1]]
        };
        weights[index] = 0.5 * (right - left);
    }
    weights
}

pub fn line_from_impacts(impacts: &[Impact]) -> Result<LineFromImpacts, Vec<ImpactError>> {
    let mut errors = Vec::new();
    for (index, impact) in impacts.iter().enumerate() {
        if !(impact.position_m.is_finite() && impact.position_m.abs() <= MAX_POSITION_M) {
            errors.push(ImpactError::NonFinitePosition {
                index,
                position_m: impact.position_m,
            });
        }
    }
    // Duplicates by sorting, linear after the sort: positions closer than a millimetre are one.
    let mut order: Vec<usize> = (0..impacts.len())
        .filter(|&i| impacts[i].position_m.is_finite())
        .collect();
    order.sort_by(|&a, &b| {
        impacts[a]
            .position_m
            .total_cmp(&impacts[b].position_m)
            .then(a.cmp(&b))
    });
    for pair in order.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        if impacts[b].position_m - impacts[a].position_m < MIN_SPACING_M {
            let (first, index) = (a.min(b), a.max(b));
            errors.push(ImpactError::DuplicatePosition {
                index,
                first,
                position_m: impacts[index].position_m,
            });
        }
    }
    errors.sort_by_key(|e| match e {
        ImpactError::NonFinitePosition { index, .. }
        | ImpactError::DuplicatePosition { index, .. } => *index,
        _ => usize::MAX,
    });
    if impacts.len() < 2 {
        errors.push(ImpactError::TooFewImpacts);
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    let positions: Vec<f64> = impacts.iter().map(|i| i.position_m).collect();
    let weights_m = trapezoidal_weights(&positions);
    let mut occurrences = [0usize; BAND_COUNT];
    for impact in impacts {
        for band in impact.point_transfer_mobility.bands() {
            occurrences[band.position()] += 1;
        }
    }
    let common: Vec<Band> = Band::all()
        .filter(|b| occurrences[b.position()] == impacts.len())
        .collect();
    let partial_bands = Band::all()
        .filter(|b| (1..impacts.len()).contains(&occurrences[b.position()]))
        .collect();
    if common.is_empty() {
        return Err(vec![ImpactError::NoCommonBand]);
    }
    let line = BandSpectrum::from_canonical(common.into_iter().map(|band| {
        // 10·lg(w·10^(TM/10)) = TM + 10·lg w: summed in log form, safe for any level.
        let terms = impacts.iter().zip(&weights_m).map(move |(impact, &w)| {
            impact
                .point_transfer_mobility
                .get(band)
                .expect("common band")
                + 10.0 * w.log10()
        });
        (band, energetic_sum(terms).expect("two or more impacts"))
    }));
    let line_length_m = positions.iter().copied().fold(f64::MIN, f64::max)
        - positions.iter().copied().fold(f64::MAX, f64::min);
    Ok(LineFromImpacts {
        line_transfer_mobility: line,
        line_length_m,
        weights_m,
        partial_bands,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn impact(position_m: f64, levels: &[(f64, f64)]) -> Impact {
        Impact {
            position_m,
            point_transfer_mobility: BandSpectrum::from_canonical(
                levels
                    .iter()
                    .map(|&(hz, l)| (Band::from_frequency(hz).unwrap(), l)),
            ),
        }
    }

    #[test]
    fn trapezoidal_weights_follow_uneven_spacing_in_any_order() {
        assert_eq!(
            trapezoidal_weights(&[0.0, 10.0, 30.0]),
            vec![5.0, 15.0, 10.0]
        );
        assert_eq!(
            trapezoidal_weights(&[30.0, 0.0, 10.0]),
            vec![10.0, 5.0, 15.0]
        );
        let w = trapezoidal_weights(&[-12.0, -4.0, 0.0, 5.0, 13.0]);
        assert!(
            (w.iter().sum::<f64>() - 25.0).abs() < 1e-12,
            "weights sum to the line length"
        );
    }

    // An FTA-style worked example by hand: five impacts at −20, −10, 0, 10, 20 m with TM_P
    // −100, −95, −90, −95, −100 dB re 1 (m/s)/N at 10 Hz. Weights 5, 10, 10, 10, 5 m:
    // Σ w·10^(TM/10) = 2·5e-10 + 2·10·3.16228e-10 + 10·1e-9 = 1.0e-9 + 6.32456e-9 + 1.0e-8
    // = 1.732456e-8, so TM_L = 10·lg(1.732456e-8) = −77.6134 dB re 1 (m/s)/(N/√m).
    #[test]
    fn fta_style_worked_example() {
        let levels = [-100.0, -95.0, -90.0, -95.0, -100.0];
        let impacts: Vec<Impact> = [-20.0, -10.0, 0.0, 10.0, 20.0]
            .iter()
            .zip(levels)
            .map(|(&x, l)| impact(x, &[(10.0, l)]))
            .collect();
        let line = line_from_impacts(&impacts).unwrap();
        let tm_l = line
            .line_transfer_mobility
            .get(Band::from_frequency(10.0).unwrap())
            .unwrap();
        assert!((tm_l - -77.6134).abs() < 1e-4, "{tm_l}");
        assert_eq!(line.line_length_m, 40.0);
        assert_eq!(line.weights_m, vec![5.0, 10.0, 10.0, 10.0, 5.0]);
    }

    // Equal TM_P everywhere: TM_L = TM_P + 10·lg(line length).
    #[test]
    fn uniform_mobility_adds_ten_lg_of_the_length() {
        let impacts: Vec<Impact> = [0.0, 3.0, 10.0, 12.0]
            .iter()
            .map(|&x| impact(x, &[(31.5, -110.0)]))
            .collect();
        let line = line_from_impacts(&impacts).unwrap();
        let tm_l = line.line_transfer_mobility.iter().next().unwrap().1;
        assert!((tm_l - (-110.0 + 10.0 * 12f64.log10())).abs() < 1e-12);
    }

    #[test]
    fn bad_impact_sets_are_refused() {
        assert_eq!(
            line_from_impacts(&[impact(0.0, &[(10.0, -90.0)])]),
            Err(vec![ImpactError::TooFewImpacts])
        );
        let duplicate = [impact(0.0, &[(10.0, -90.0)]), impact(0.0, &[(10.0, -91.0)])];
        assert!(matches!(
            line_from_impacts(&duplicate).unwrap_err()[0],
            ImpactError::DuplicatePosition {
                index: 1,
                first: 0,
                ..
            }
        ));
        let disjoint = [impact(0.0, &[(10.0, -90.0)]), impact(5.0, &[(12.5, -91.0)])];
        assert_eq!(
            line_from_impacts(&disjoint),
            Err(vec![ImpactError::NoCommonBand])
        );
    }

    #[test]
    fn bands_some_impacts_lack_are_left_out_and_named() {
        let impacts = [
            impact(0.0, &[(10.0, -90.0), (12.5, -91.0)]),
            impact(5.0, &[(10.0, -90.0)]),
        ];
        let line = line_from_impacts(&impacts).unwrap();
        assert_eq!(line.line_transfer_mobility.len(), 1);
        assert_eq!(
            line.partial_bands,
            vec![Band::from_frequency(12.5).unwrap()]
        );
    }
}
