//! Narrowband spectra to one-third-octave band levels (IEC 61260-1 band edges, method §3).
//!
//! - A velocity PSD in (m/s)²/Hz is integrated over the exact band edges; between lines it is
//!   taken as linear, so lines cut by an edge contribute the interpolated part.
//! - A velocity RMS spectrum in m/s holds one value per line; each line stands for the bin from
//!   the midpoint to its lower neighbour to the midpoint to its upper one, and a bin cut by a band
//!   edge contributes its power in proportion to the overlap.
//! - A transfer-function magnitude |H| gives the band mean of |H|² (linear between lines).
//!
//! A band is returned only when the data covers both its edges and the line spacing across it is
//! at most half its bandwidth (at least two lines per band); otherwise it is dropped, with why.

use crate::domain::readable::readable;

use super::bands::Band;

/// What the narrowband values are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NarrowbandKind {
    /// Power spectral density of velocity, (m/s)²/Hz.
    VelocityPsd,
    /// RMS velocity amplitude per line, m/s.
    VelocityRms,
    /// Magnitude of a transfer function; the band value is the band mean of |H|².
    TransferFunction,
}

/// Lines per band needed at the least: the spacing across a band must not exceed its bandwidth
/// divided by this.
pub const MIN_LINES_PER_BAND: f64 = 2.0;

/// Highest line frequency accepted, in Hz.
pub const MAX_FREQUENCY_HZ: f64 = 1e6;
/// Largest value accepted, in SI units: squares and band integrals of it stay finite (1e100 is
/// beyond any physical velocity, PSD or mobility by a hundred orders of magnitude).
pub const MAX_VALUE: f64 = 1e100;

/// Why a band was not returned.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DropReason {
    /// The data does not reach the band's lower or upper edge.
    NotCovered {
        lower_edge_hz: f64,
        upper_edge_hz: f64,
    },
    /// Lines too far apart to resolve the band.
    TooCoarse { spacing_hz: f64, bandwidth_hz: f64 },
}

/// Why narrowband data cannot be converted at all; `index` is into the caller's arrays.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum NarrowbandError {
    #[error("needs at least two lines")]
    TooFewLines,
    #[error("{values} values for {frequencies} frequencies")]
    LengthMismatch { frequencies: usize, values: usize },
    #[error("frequency {} Hz is not a positive number up to 1 MHz", readable(.frequency_hz))]
    BadFrequency { index: usize, frequency_hz: f64 },
    #[error(
        "frequencies must increase strictly: {} Hz follows {} Hz",
        readable(.frequency_hz),
        readable(.previous_hz)
    )]
    NotIncreasing {
        index: usize,
        frequency_hz: f64,
        previous_hz: f64,
    },
    #[error("value {} is not a non-negative number up to 1e100", readable(.value))]
    BadValue { index: usize, value: f64 },
}

/// Band results: the power-like band value (mean square velocity in (m/s)², or band mean |H|²),
/// and the dropped bands.
#[derive(Clone, Debug, PartialEq)]
pub struct BandValues {
    pub bands: Vec<(Band, f64)>,
    pub dropped: Vec<(Band, DropReason)>,
}

/// Checks the lines: at least two, strictly increasing positive frequencies, finite non-negative
/// values. Reports every problem.
pub fn validate(frequencies_hz: &[f64], values: &[f64]) -> Vec<NarrowbandError> {
    let mut errors = Vec::new();
    if frequencies_hz.len() != values.len() {
        errors.push(NarrowbandError::LengthMismatch {
            frequencies: frequencies_hz.len(),
            values: values.len(),
        });
    }
    if frequencies_hz.len() < 2 {
        errors.push(NarrowbandError::TooFewLines);
    }
    for (index, &f) in frequencies_hz.iter().enumerate() {
        if !(f.is_finite() && f > 0.0 && f <= MAX_FREQUENCY_HZ) {
            errors.push(NarrowbandError::BadFrequency {
                index,
                frequency_hz: f,
            });
        } else if index > 0
            && frequencies_hz[index - 1].is_finite()
            && f <= frequencies_hz[index - 1]
        {
            errors.push(NarrowbandError::NotIncreasing {
                index,
                frequency_hz: f,
                previous_hz: frequencies_hz[index - 1],
            });
        }
    }
    for (index, &v) in values.iter().enumerate() {
        if !(v.is_finite() && (0.0..=MAX_VALUE).contains(&v)) {
            errors.push(NarrowbandError::BadValue { index, value: v });
        }
    }
    errors
}

/// ∫_a^b of the piecewise-linear interpolant through (f_i, y_i); [a, b] within [f_0, f_n].
fn integrate_linear(f: &[f64], y: &[f64], a: f64, b: f64) -> f64 {
    let value_at = |i: usize, x: f64| y[i] + (y[i + 1] - y[i]) * (x - f[i]) / (f[i + 1] - f[i]);
    (0..f.len() - 1)
        .filter_map(|i| {
            let (lo, hi) = (f[i].max(a), f[i + 1].min(b));
            (hi > lo).then(|| 0.5 * (value_at(i, lo) + value_at(i, hi)) * (hi - lo))
        })
        .sum()
}

/// Σ of per-line powers weighted by the fraction of each line's bin inside [a, b].
fn sum_bins(f: &[f64], power: &[f64], a: f64, b: f64) -> f64 {
    let n = f.len();
    (0..n)
        .map(|i| {
            let lower = if i == 0 {
                f[0] - 0.5 * (f[1] - f[0])
            } else {
                0.5 * (f[i - 1] + f[i])
            };
            let upper = if i == n - 1 {
                f[n - 1] + 0.5 * (f[n - 1] - f[n - 2])
            } else {
                0.5 * (f[i] + f[i + 1])
            };
            let overlap = (upper.min(b) - lower.max(a)).max(0.0);
            power[i] * overlap / (upper - lower)
        })
        .sum()
}

/// Converts validated lines (see [`validate`]) into band values for every band of the service.
pub fn to_bands(kind: NarrowbandKind, frequencies_hz: &[f64], values: &[f64]) -> BandValues {
    let f = frequencies_hz;
    let n = f.len();
    // Extent of the data: the line range for interpolated kinds, the bins for RMS lines.
    let (first, last) = match kind {
        NarrowbandKind::VelocityRms => (
            f[0] - 0.5 * (f[1] - f[0]),
            f[n - 1] + 0.5 * (f[n - 1] - f[n - 2]),
        ),
        _ => (f[0], f[n - 1]),
    };
    let squared: Vec<f64> = values.iter().map(|v| v * v).collect();
    let mut result = BandValues {
        bands: Vec::new(),
        dropped: Vec::new(),
    };
    for band in Band::all() {
        let (a, b) = (band.lower_edge_hz(), band.upper_edge_hz());
        let bandwidth = b - a;
        if first > a || last < b {
            result.dropped.push((
                band,
                DropReason::NotCovered {
                    lower_edge_hz: a,
                    upper_edge_hz: b,
                },
            ));
            continue;
        }
        // Widest gap between consecutive lines that reaches into the band.
        let spacing = (0..n - 1)
            .filter(|&i| f[i + 1] > a && f[i] < b)
            .map(|i| f[i + 1] - f[i])
            .fold(0.0, f64::max);
        if spacing > bandwidth / MIN_LINES_PER_BAND {
            result.dropped.push((
                band,
                DropReason::TooCoarse {
                    spacing_hz: spacing,
                    bandwidth_hz: bandwidth,
                },
            ));
            continue;
        }
        let value = match kind {
            NarrowbandKind::VelocityPsd => integrate_linear(f, values, a, b),
            NarrowbandKind::VelocityRms => sum_bins(f, &squared, a, b),
            NarrowbandKind::TransferFunction => integrate_linear(f, &squared, a, b) / bandwidth,
        };
        result.bands.push((band, value));
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    fn uniform(from: f64, to: f64, step: f64) -> Vec<f64> {
        let count = ((to - from) / step).round() as usize;
        (0..=count).map(|i| from + i as f64 * step).collect()
    }

    fn band(hz: f64) -> Band {
        Band::from_frequency(hz).unwrap()
    }

    // A flat PSD gives band power = PSD × bandwidth, bandwidth = f_m (10^0.05 − 10^−0.05):
    // 1 dB more per band (the band-width law).
    #[test]
    fn flat_psd_follows_the_bandwidth_law() {
        let f = uniform(0.5, 400.0, 0.01);
        let psd = vec![2e-12; f.len()];
        let result = to_bands(NarrowbandKind::VelocityPsd, &f, &psd);
        assert_eq!(result.bands.len(), 26);
        for &(b, power) in &result.bands {
            let expected = 2e-12 * (b.upper_edge_hz() - b.lower_edge_hz());
            assert!((power / expected - 1.0).abs() < 1e-9, "{b}");
        }
        let levels: Vec<f64> = result.bands.iter().map(|(_, p)| 10.0 * p.log10()).collect();
        for pair in levels.windows(2) {
            assert!((pair[1] - pair[0] - 1.0).abs() < 1e-9);
        }
    }

    // A pure tone on one line lands in its band with all its power, for PSD and RMS data alike.
    #[test]
    fn a_pure_tone_lands_in_one_band_with_its_full_power() {
        let step = 0.05;
        let f = uniform(0.5, 400.0, step);
        let tone = f.iter().position(|&x| (x - 31.6).abs() < 1e-9).unwrap();
        let rms = 1e-4; // m/s
        let mut psd = vec![0.0; f.len()];
        psd[tone] = rms * rms / step;
        let mut amplitudes = vec![0.0; f.len()];
        amplitudes[tone] = rms;
        for (kind, values) in [
            (NarrowbandKind::VelocityPsd, &psd),
            (NarrowbandKind::VelocityRms, &amplitudes),
        ] {
            let result = to_bands(kind, &f, values);
            for &(b, power) in &result.bands {
                if b == band(31.5) {
                    assert!((power / (rms * rms) - 1.0).abs() < 1e-9, "{kind:?}");
                } else {
                    assert_eq!(power, 0.0, "{kind:?} {b}");
                }
            }
        }
    }

    // White noise over exactly the bands' span sums back to its total power, with lines cut by
    // band edges shared out correctly.
    #[test]
    fn white_noise_sums_back_to_its_total_power() {
        let low = band(1.0).lower_edge_hz();
        let high = band(315.0).upper_edge_hz();
        // Bins that tile [low, high] exactly, their edges not commensurate with the band edges.
        let lines = 27_001;
        let step = (high - low) / lines as f64;
        let f: Vec<f64> = (0..lines).map(|i| low + (i as f64 + 0.5) * step).collect();
        let line_power: f64 = 3e-10; // (m/s)² per line
        let rms = vec![line_power.sqrt(); f.len()];
        let result = to_bands(NarrowbandKind::VelocityRms, &f, &rms);
        assert_eq!(result.bands.len(), 26, "{:?}", result.dropped);
        let total: f64 = result.bands.iter().map(|(_, p)| p).sum();
        assert!((total / (line_power * f.len() as f64) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn transfer_function_gives_the_band_mean_of_the_squared_magnitude() {
        let f = uniform(0.5, 400.0, 0.01);
        let h = vec![1e-7; f.len()];
        let result = to_bands(NarrowbandKind::TransferFunction, &f, &h);
        for &(_, mean_square) in &result.bands {
            assert!((mean_square / 1e-14 - 1.0).abs() < 1e-9);
        }
    }

    #[test]
    fn bands_beyond_the_data_or_its_resolution_are_dropped_with_a_reason() {
        let f = uniform(5.0, 100.0, 0.5);
        let result = to_bands(NarrowbandKind::VelocityPsd, &f, &vec![1.0; f.len()]);
        let dropped = |hz: f64| {
            result
                .dropped
                .iter()
                .find(|(b, _)| *b == band(hz))
                .map(|(_, r)| *r)
        };
        assert!(matches!(dropped(1.0), Some(DropReason::NotCovered { .. })));
        assert!(matches!(
            dropped(125.0),
            Some(DropReason::NotCovered { .. })
        ));
        // The 5 Hz band starts at 4.47 Hz, below the first line; the 6.3 Hz band (1.46 Hz wide)
        // is resolved by 0.5 Hz lines.
        assert!(matches!(dropped(5.0), Some(DropReason::NotCovered { .. })));
        assert_eq!(dropped(6.3), None);
        let coarse = uniform(0.5, 400.0, 1.0);
        let result = to_bands(
            NarrowbandKind::VelocityPsd,
            &coarse,
            &vec![1.0; coarse.len()],
        );
        assert!(
            result
                .dropped
                .iter()
                .any(|(b, r)| *b == band(2.0) && matches!(r, DropReason::TooCoarse { .. }))
        );
        assert!(result.bands.iter().any(|(b, _)| *b == band(10.0)));
    }

    #[test]
    fn bad_lines_are_reported_each() {
        let errors = validate(&[1.0, 2.0, 2.0, -1.0], &[1.0, f64::NAN, -2.0]);
        assert!(errors.contains(&NarrowbandError::LengthMismatch {
            frequencies: 4,
            values: 3
        }));
        assert!(
            errors
                .iter()
                .any(|e| matches!(e, NarrowbandError::NotIncreasing { index: 2, .. }))
        );
        assert!(
            errors
                .iter()
                .any(|e| matches!(e, NarrowbandError::BadFrequency { index: 3, .. }))
        );
        assert!(
            errors
                .iter()
                .any(|e| matches!(e, NarrowbandError::BadValue { index: 1, .. }))
        );
        assert!(
            errors
                .iter()
                .any(|e| matches!(e, NarrowbandError::BadValue { index: 2, .. }))
        );
        assert_eq!(validate(&[1.0], &[1.0]), vec![NarrowbandError::TooFewLines]);
    }
}
