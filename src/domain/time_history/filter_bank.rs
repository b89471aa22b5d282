//! The one-third-octave filter bank: order-6 Butterworth band-passes (6 second-order sections,
//! f64) at the exact base-10 band edges, each run at the lowest rate of a half-band decimation
//! cascade that still holds its band.
//!
//! Level 0 is the record's rate; level k is 2^k times slower. A band runs on the deepest level
//! whose half-band pass band (35 % of the level's rate) reaches its upper edge, but never below
//! 64 Hz, so that time weightings still see several samples per time constant; on level 0, which
//! the recorder's own anti-alias filter bounds, up to 45 % of the rate. The cascade cuts the
//! filtering work for 26 bands at 4096 Hz to about 6 % of a full-rate bank. Whether the whole
//! chain (half-bands, aliasing, band filter) meets the IEC 61260-1 class-1 mask is tested band by
//! band on its frequency response.

// The bank's order, here with its other constants; defined beside the design it parameterises.
pub use super::butterworth::BUTTERWORTH_ORDER;
use super::butterworth::{BandpassSection, bandpass, power_gain};
use super::cascade::{run_bands, run_sections};
use std::sync::{Arc, Mutex};

use super::halfband::Halfband;
use crate::domain::bands::Band;

/// On a decimated level, bands reach at most this fraction of its rate.
pub const DECIMATED_PASSBAND: f64 = 0.35;
/// On the record's own rate, bands reach at most this fraction of it.
pub const RECORD_PASSBAND: f64 = 0.45;
/// Ripple of the half-band stages, in pass and stop band: what aliases into a band is at least
/// this far down, beyond the 70 dB the class-1 mask asks for far from the band.
pub const HALFBAND_ATTENUATION_DB: f64 = 80.0;
/// No band is filtered at a lower rate than this (unless the record's rate is lower).
pub const MIN_LEVEL_RATE_HZ: f64 = 64.0;

/// One band's filter and where in the cascade it runs.
#[derive(Clone, Debug, PartialEq)]
pub struct BandFilter {
    pub band: Band,
    /// Decimation level: the filter runs at the record's rate / 2^level.
    pub level: usize,
    pub rate_hz: f64,
    pub sections: [BandpassSection; BUTTERWORTH_ORDER],
    /// Time after which 99 % of the filter's impulse-response energy has arrived: before it, the
    /// band's output still carries the start from rest.
    pub settling_time_s: f64,
    /// The normalised cumulative energy of the impulse response, sample by sample.
    settling_curve: Vec<f64>,
}

/// The bank for one sampling rate.
#[derive(Clone, Debug)]
pub struct FilterBank {
    rate_hz: f64,
    halfband: Halfband,
    filters: Vec<BandFilter>,
    /// Bands whose upper edge the sampling rate cannot hold.
    beyond_rate: Vec<Band>,
}

/// `frequency_hz` as it appears after sampling at `rate_hz`, in 0…rate/2.
fn alias(frequency_hz: f64, rate_hz: f64) -> f64 {
    let folded = frequency_hz.rem_euclid(rate_hz);
    if folded > rate_hz / 2.0 {
        rate_hz - folded
    } else {
        folded
    }
}

/// The normalised cumulative energy C[n] of the impulse response at the filter's rate, up to
/// where 1 − C is below 1e-7, and the 99 % energy time.
fn settling(
    sections: &[BandpassSection; BUTTERWORTH_ORDER],
    rate_hz: f64,
    bandwidth_hz: f64,
) -> (Vec<f64>, f64) {
    // 60 bandwidth-times hold all but a negligible tail of an order-6 band-pass.
    let samples = ((60.0 / bandwidth_hz) * rate_hz).ceil() as usize + 16;
    let mut impulse = vec![0.0; samples];
    impulse[0] = 1.0;
    let response = run_sections(sections, &impulse);
    let total: f64 = response.iter().map(|y| y * y).sum();
    let mut cumulative = 0.0;
    let mut curve: Vec<f64> = response
        .iter()
        .map(|y| {
            cumulative += y * y / total;
            cumulative
        })
        .collect();
    let settled = curve.iter().position(|&c| c >= 0.99).unwrap_or(samples - 1);
    let negligible = curve
        .iter()
        .position(|&c| 1.0 - c < 1e-7)
        .unwrap_or(samples - 1);
    curve.truncate(negligible + 1);
    (curve, (settled + 1) as f64 / rate_hz)
}

impl BandFilter {
    /// For a steady input from the first sample on, the band power a window from `start_s` to
    /// `end_s` misses because the filter starts from rest, in seconds of settled power:
    /// ∫ (1 − C(t)) dt over the window.
    pub fn missing_energy_s(&self, start_s: f64, end_s: f64) -> f64 {
        let from = (start_s * self.rate_hz).ceil().max(0.0) as usize;
        let to = ((end_s * self.rate_hz).floor() as usize).min(self.settling_curve.len());
        if from >= to {
            return 0.0;
        }
        self.settling_curve[from..to]
            .iter()
            .map(|c| 1.0 - c)
            .sum::<f64>()
            / self.rate_hz
    }
}

/// Banks designed lately, by rate: designing one takes about 1 ms (mostly the impulse responses
/// behind the settling times), as long as analysing 15 s of a record.
static RECENT_BANKS: Mutex<Vec<Arc<FilterBank>>> = Mutex::new(Vec::new());
/// Rates whose banks are kept.
const RECENT_BANK_COUNT: usize = 8;

impl FilterBank {
    /// The bank for `rate_hz`, designed once and kept for the most recent rates.
    pub fn for_rate(rate_hz: f64) -> Arc<FilterBank> {
        let recent = || {
            RECENT_BANKS
                .lock()
                .unwrap_or_else(|poisoned| poisoned.into_inner())
        };
        if let Some(bank) = recent().iter().find(|b| b.rate_hz == rate_hz) {
            return bank.clone();
        }
        let bank = Arc::new(FilterBank::new(rate_hz));
        let mut banks = recent();
        if banks.len() == RECENT_BANK_COUNT {
            banks.remove(0);
        }
        banks.push(bank.clone());
        bank
    }

    /// The bank for the service's 26 bands (1–315 Hz) at `rate_hz` (finite, positive).
    pub fn new(rate_hz: f64) -> FilterBank {
        assert!(rate_hz.is_finite() && rate_hz > 0.0);
        let mut filters = Vec::new();
        let mut beyond_rate = Vec::new();
        for band in Band::all() {
            let upper = band.upper_edge_hz();
            if upper > RECORD_PASSBAND * rate_hz {
                beyond_rate.push(band);
                continue;
            }
            let mut level = 0;
            loop {
                let next = rate_hz / f64::from(1u32 << (level + 1));
                if next < MIN_LEVEL_RATE_HZ || upper > DECIMATED_PASSBAND * next {
                    break;
                }
                level += 1;
            }
            let level_rate = rate_hz / f64::from(1u32 << level);
            let sections: [BandpassSection; BUTTERWORTH_ORDER] =
                bandpass(BUTTERWORTH_ORDER, band.lower_edge_hz(), upper, level_rate)
                    .try_into()
                    .expect("one section per order");
            let (settling_curve, settling_time_s) =
                settling(&sections, level_rate, upper - band.lower_edge_hz());
            filters.push(BandFilter {
                band,
                level,
                rate_hz: level_rate,
                sections,
                settling_time_s,
                settling_curve,
            });
        }
        FilterBank {
            rate_hz,
            halfband: Halfband::design(DECIMATED_PASSBAND, HALFBAND_ATTENUATION_DB),
            filters,
            beyond_rate,
        }
    }

    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// The bands the bank computes, ascending.
    pub fn filters(&self) -> &[BandFilter] {
        &self.filters
    }

    /// The bands whose upper edge is beyond 45 % of the sampling rate.
    pub fn beyond_rate(&self) -> &[Band] {
        &self.beyond_rate
    }

    /// The half-band stage between levels.
    pub fn halfband(&self) -> &Halfband {
        &self.halfband
    }

    /// The deepest decimation level a band runs on.
    pub fn deepest_level(&self) -> usize {
        self.filters.iter().map(|f| f.level).max().unwrap_or(0)
    }

    /// Taps of each half-band stage.
    pub fn halfband_length(&self) -> usize {
        self.halfband.length()
    }

    /// The power gain of the whole chain of `filter` for a sine of `frequency_hz` in the record:
    /// each half-band at the sine's frequency as its level sees it (aliased), then the band-pass
    /// at the frequency the sine aliases to on the filter's level.
    pub fn power_gain(&self, filter: &BandFilter, frequency_hz: f64) -> f64 {
        let mut gain = 1.0;
        let mut rate = self.rate_hz;
        for _ in 0..filter.level {
            gain *= self.halfband.power_gain(alias(frequency_hz, rate), rate);
            rate /= 2.0;
        }
        gain * power_gain(&filter.sections, alias(frequency_hz, rate), rate)
    }

    /// The band signals of `samples` (at the bank's rate), in the order of [`Self::filters`],
    /// each at its filter's rate.
    pub fn filter(&self, samples: &[f64]) -> Vec<Vec<f64>> {
        let deepest = self.filters.iter().map(|f| f.level).max().unwrap_or(0);
        let mut outputs: Vec<Option<Vec<f64>>> = vec![None; self.filters.len()];
        let mut decimated: Vec<f64>;
        let mut level_signal = samples;
        for level in 0..=deepest {
            let on_level: Vec<usize> = (0..self.filters.len())
                .filter(|&i| self.filters[i].level == level)
                .collect();
            let sections: Vec<&[BandpassSection; BUTTERWORTH_ORDER]> = on_level
                .iter()
                .map(|&i| &self.filters[i].sections)
                .collect();
            for (i, output) in on_level.iter().zip(run_bands(&sections, level_signal)) {
                outputs[*i] = Some(output);
            }
            if level < deepest {
                decimated = self.halfband.decimate(level_signal);
                level_signal = &decimated;
            }
        }
        outputs
            .into_iter()
            .map(|o| o.expect("every band is on a level"))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::super::iec_61260::class_1_limits;
    use super::*;

    /// IEC 61260-1:2014 class 1, every band at several sampling rates: the relative attenuation
    /// of the whole chain (half-band stages, aliasing, band-pass) against the mask, on a grid of
    /// 4000 frequencies per band from 0.5 Hz... to the record's Nyquist frequency.
    #[test]
    fn every_band_meets_the_class_1_mask() {
        for rate in [4096.0, 51_200.0, 1000.0, 2048.0, 800.0, 300.0, 100.0] {
            let bank = FilterBank::new(rate);
            for filter in bank.filters() {
                let centre = filter.band.centre_hz();
                let at_centre = -10.0 * bank.power_gain(filter, centre).log10();
                let mut worst = f64::INFINITY;
                let steps = 4000;
                let (low, high) = (0.01f64.max(centre / 100.0), rate / 2.0);
                for i in 0..=steps {
                    let f = low * (high / low).powf(i as f64 / steps as f64);
                    let attenuation = -10.0 * bank.power_gain(filter, f).log10() - at_centre;
                    let (min, max) = class_1_limits(f / centre);
                    worst = worst.min(attenuation - min).min(max - attenuation);
                }
                assert!(
                    worst >= 0.0,
                    "{} Hz band at {rate} Hz (level {}): mask margin {worst:.3} dB",
                    filter.band.nominal_hz(),
                    filter.level
                );
                assert!(
                    at_centre.abs() < 0.01,
                    "{} Hz: {at_centre}",
                    filter.band.nominal_hz()
                );
            }
        }
    }

    #[test]
    fn bands_beyond_the_rate_are_left_out_and_the_rest_decimated() {
        let bank = FilterBank::new(4096.0);
        assert_eq!(bank.filters().len(), 26);
        assert!(bank.beyond_rate().is_empty());
        let levels: Vec<usize> = bank.filters().iter().map(|f| f.level).collect();
        // 1 Hz at 64 Hz (level 6); 315 Hz (upper edge 354.8 Hz ≤ 0.35 · 1024) at level 2.
        assert_eq!(levels[0], 6);
        assert_eq!(levels[25], 2);
        let bank = FilterBank::new(500.0);
        // 225 Hz = 0.45 · 500: 200 Hz (upper edge 223.9 Hz) is the last band.
        assert_eq!(bank.filters().last().unwrap().band.nominal_hz(), 200.0);
        assert_eq!(bank.beyond_rate().len(), 2);
    }

    /// The 1 Hz band needs about 15 s to settle (shared/research/building-and-signals.md §B2:
    /// 14.8 s), 100 Hz about 0.15 s.
    #[test]
    fn settling_times_scale_with_the_inverse_bandwidth() {
        let bank = FilterBank::new(4096.0);
        let one = &bank.filters()[0];
        let hundred = &bank.filters()[20];
        assert!(
            (one.settling_time_s - 14.8).abs() < 0.5,
            "{}",
            one.settling_time_s
        );
        assert!(
            (hundred.settling_time_s - 0.148).abs() < 0.01,
            "{}",
            hundred.settling_time_s
        );
    }
}
