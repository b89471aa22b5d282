//! The decimation stage of the filter bank: a half-band low-pass FIR followed by taking every
//! second sample.
//!
//! A half-band filter is symmetric about a quarter of its input rate, so every second tap but the
//! centre is zero and the output at the decimated rate costs about a quarter of a tap per input
//! sample. It is designed as a Kaiser-windowed sinc (Kaiser's formulas for β and the length, as in
//! Oppenheim & Schafer, *Discrete-Time Signal Processing*, 3rd ed., §7.6.1) and applied centred,
//! so the decimated signal keeps the time axis of its input: output m is at input sample 2m.

/// The half-band low-pass of one decimation stage.
#[derive(Clone, Debug, PartialEq)]
pub struct Halfband {
    /// Taps at the odd offsets ±1, ±3, …, ±(2K − 1) from the centre (whose tap is ½).
    odd_taps: Vec<f64>,
}

/// Modified Bessel function I0 by its power series (converges for every argument used here).
fn bessel_i0(x: f64) -> f64 {
    let quarter_x2 = x * x / 4.0;
    let mut term = 1.0;
    let mut sum = 1.0;
    for k in 1..200 {
        term *= quarter_x2 / (k * k) as f64;
        sum += term;
        if term < sum * 1e-17 {
            break;
        }
    }
    sum
}

impl Halfband {
    /// The shortest Kaiser half-band whose pass band reaches `passband_fraction` of the output
    /// rate (so its stop band starts at `1 − passband_fraction` of it) with ripples of
    /// `attenuation_db` below unity in both bands.
    pub fn design(passband_fraction: f64, attenuation_db: f64) -> Halfband {
        assert!((0.0..0.5).contains(&passband_fraction) && attenuation_db > 21.0);
        let pi = std::f64::consts::PI;
        // In radians per input sample the pass band ends at ρπ and the stop band starts at
        // (1 − ρ)π (ρ of the output rate is ρ/2 of the input rate).
        let transition = pi * (1.0 - 2.0 * passband_fraction);
        let beta = if attenuation_db > 50.0 {
            0.1102 * (attenuation_db - 8.7)
        } else {
            0.5842 * (attenuation_db - 21.0).powf(0.4) + 0.07886 * (attenuation_db - 21.0)
        };
        let min_length = (attenuation_db - 7.95) / (2.285 * transition) + 1.0;
        // A half-band's outermost taps sit at odd offsets: length 4K − 1. Kaiser's length is an
        // estimate: lengthen until the stop band, checked on a grid, meets the specification.
        let mut k = ((min_length + 1.0) / 4.0).ceil().max(1.0) as usize;
        let ripple = 10f64.powf(-attenuation_db / 20.0);
        loop {
            let stage = Halfband::kaiser(k, beta);
            let meets = (0..=512).all(|i| {
                let f = (1.0 - passband_fraction) + passband_fraction * f64::from(i) / 512.0;
                stage.power_gain(f, 2.0).sqrt() <= ripple
            });
            if meets || k > 1000 {
                return stage;
            }
            k += 1;
        }
    }

    /// The Kaiser-windowed half-band with 2K nonzero taps beside the centre.
    fn kaiser(k: usize, beta: f64) -> Halfband {
        let pi = std::f64::consts::PI;
        let half_length = (2 * k - 1) as f64;
        let i0_beta = bessel_i0(beta);
        let mut odd_taps: Vec<f64> = (0..k)
            .map(|j| {
                let n = (2 * j + 1) as f64;
                let sinc = (pi * n / 2.0).sin() / (pi * n);
                let window =
                    bessel_i0(beta * (1.0 - (n / half_length).powi(2)).max(0.0).sqrt()) / i0_beta;
                sinc * window
            })
            .collect();
        // Unit gain at 0 Hz: ½ + 2·Σ taps = 1 exactly.
        let sum: f64 = odd_taps.iter().sum();
        for tap in &mut odd_taps {
            *tap *= 0.25 / sum;
        }
        Halfband { odd_taps }
    }

    /// Number of taps that are not zero, the centre's included.
    pub fn nonzero_taps(&self) -> usize {
        2 * self.odd_taps.len() + 1
    }

    /// Number of taps, zeros included.
    pub fn length(&self) -> usize {
        4 * self.odd_taps.len() - 1
    }

    /// |H(f)|² at `frequency_hz` for the input rate `input_rate_hz`.
    pub fn power_gain(&self, frequency_hz: f64, input_rate_hz: f64) -> f64 {
        let omega = 2.0 * std::f64::consts::PI * frequency_hz / input_rate_hz;
        let amplitude: f64 = 0.5
            + self
                .odd_taps
                .iter()
                .enumerate()
                .map(|(j, tap)| 2.0 * tap * (omega * (2 * j + 1) as f64).cos())
                .sum::<f64>();
        amplitude * amplitude
    }

    /// Low-pass filters `input` (zero beyond its ends) and keeps every second sample: output m
    /// is the filtered input at sample 2m.
    ///
    /// With e[m] = x[2m] and o[i] = x[2i + 1], y[m] = ½·e[m] + Σ_j c_j·(o[m + j] + o[m − 1 − j]):
    /// one pass per tap over contiguous slices, in blocks that stay in the first-level cache.
    pub fn decimate(&self, input: &[f64]) -> Vec<f64> {
        let outputs = input.len().div_ceil(2);
        let k = self.odd_taps.len();
        // The odd samples with k zeros before and after: odd[k + i] = o[i].
        let mut odd = vec![0.0; input.len() / 2 + 2 * k + 1];
        for (slot, x) in odd[k..].iter_mut().zip(input.iter().skip(1).step_by(2)) {
            *slot = *x;
        }
        let mut output: Vec<f64> = input.iter().step_by(2).map(|x| 0.5 * x).collect();
        const BLOCK: usize = 1024;
        for start in (0..outputs).step_by(BLOCK) {
            let block = &mut output[start..(start + BLOCK).min(outputs)];
            for (j, &tap) in self.odd_taps.iter().enumerate() {
                // o[m + j] = odd[k + m + j], o[m − 1 − j] = odd[k + m − 1 − j].
                let ahead = &odd[k + start + j..k + start + j + block.len()];
                let behind = &odd[k + start - 1 - j..k + start - 1 - j + block.len()];
                for ((y, a), b) in block.iter_mut().zip(ahead).zip(behind) {
                    *y += tap * (a + b);
                }
            }
        }
        output
    }
}

/// A half-band decimation stage over a signal that arrives block by block. The filter is
/// centred, so output m needs the input up to sample 2m + 2K − 1: the stage holds back what later
/// outputs still need and, when the signal ends, pads it with zeros as
/// [`Halfband::decimate`] does. Its outputs are those of one call on the whole signal, bit for
/// bit (each output sums the same products in the same order).
#[derive(Clone, Debug)]
pub struct Decimator {
    odd_taps: Vec<f64>,
    /// Odd samples o[i] = x[2i + 1] from padded index `odd_base` on: padded index K + i holds
    /// o[i], and K zeros stand before o[0].
    odd: Vec<f64>,
    odd_base: usize,
    /// Even samples e[m] = x[2m] from e[next] on.
    even: Vec<f64>,
    /// Index of the next output.
    next: usize,
    /// Input samples taken so far.
    received: usize,
}

impl Decimator {
    pub fn new(stage: &Halfband) -> Self {
        let k = stage.odd_taps.len();
        Self {
            odd_taps: stage.odd_taps.clone(),
            odd: vec![0.0; k],
            odd_base: 0,
            even: Vec::new(),
            next: 0,
            received: 0,
        }
    }

    /// Takes `input`, the next samples of the signal, and appends to `output` the outputs that
    /// they complete.
    pub fn push(&mut self, input: &[f64], output: &mut Vec<f64>) {
        // The first sample of `input` is even if an even number came before it.
        let (even, odd) = if self.received % 2 == 0 {
            (&mut self.even, &mut self.odd)
        } else {
            (&mut self.odd, &mut self.even)
        };
        even.extend(input.iter().step_by(2));
        odd.extend(input.iter().skip(1).step_by(2));
        self.received += input.len();
        let k = self.odd_taps.len();
        // Output m needs o[m + K − 1]: the odd samples received are o[0..received / 2].
        let complete = (self.received / 2 + 1).saturating_sub(k);
        self.emit(complete.min(self.received.div_ceil(2)), output);
    }

    /// Appends to `output` the outputs still held back, the signal having ended.
    pub fn finish(&mut self, output: &mut Vec<f64>) {
        let k = self.odd_taps.len();
        self.odd.extend(std::iter::repeat_n(0.0, k + 1));
        self.emit(self.received.div_ceil(2), output);
    }

    /// Outputs `next..end`, in blocks that stay in the first-level cache, one pass per tap.
    fn emit(&mut self, end: usize, output: &mut Vec<f64>) {
        if end <= self.next {
            return;
        }
        let count = end - self.next;
        let k = self.odd_taps.len();
        let first = output.len();
        output.extend(self.even[..count].iter().map(|x| 0.5 * x));
        const BLOCK: usize = 1024;
        for start in (0..count).step_by(BLOCK) {
            let block = &mut output[first + start..first + (start + BLOCK).min(count)];
            // Buffer index of o[m] for the block's first m, as a padded index K + m.
            let at = k + self.next + start - self.odd_base;
            for (j, &tap) in self.odd_taps.iter().enumerate() {
                let ahead = &self.odd[at + j..at + j + block.len()];
                let behind = &self.odd[at - 1 - j..at - 1 - j + block.len()];
                for ((y, a), b) in block.iter_mut().zip(ahead).zip(behind) {
                    *y += tap * (a + b);
                }
            }
        }
        self.next = end;
        self.even.drain(..count);
        // Output m reaches back to o[m − K], at padded index m.
        self.odd.drain(..self.next - self.odd_base);
        self.odd_base = self.next;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bessel_i0_matches_known_values() {
        // Abramowitz & Stegun Table 9.8: I0(1) = 1.266065878, I0(5) = 27.23987182.
        assert!((bessel_i0(1.0) - 1.266_065_878).abs() < 1e-9);
        assert!((bessel_i0(5.0) - 27.239_871_82).abs() < 1e-7);
        assert_eq!(bessel_i0(0.0), 1.0);
    }

    /// The designed stage meets its own specification: pass band flat to `attenuation` and stop
    /// band at least `attenuation` down, checked on a dense grid.
    #[test]
    fn the_halfband_meets_its_pass_and_stop_band() {
        for (fraction, attenuation) in [(0.35, 80.0), (0.3, 80.0), (0.4, 90.0)] {
            let stage = Halfband::design(fraction, attenuation);
            let rate = 2.0; // output rate 1
            let ripple = 10f64.powf(-attenuation / 20.0);
            for i in 0..=2000 {
                let f = fraction * i as f64 / 2000.0;
                let amplitude = stage.power_gain(f, rate).sqrt();
                assert!(
                    (amplitude - 1.0).abs() <= 1.2 * ripple,
                    "{fraction}: pass {f}: {amplitude}"
                );
                let stop = (1.0 - fraction) + (1.0 - (1.0 - fraction)) * i as f64 / 2000.0;
                let amplitude = stage.power_gain(stop, rate).sqrt();
                assert!(amplitude <= ripple, "{fraction}: stop {stop}: {amplitude}");
            }
        }
    }

    /// A sine in the pass band comes out at the same amplitude and phase (the stage is centred),
    /// and one in the stop band is gone.
    #[test]
    fn decimation_keeps_pass_band_sines_in_place() {
        let stage = Halfband::design(0.35, 80.0);
        let rate = 1000.0;
        let sine = |f: f64| -> Vec<f64> {
            (0..4000)
                .map(|n| (2.0 * std::f64::consts::PI * f * n as f64 / rate).sin())
                .collect()
        };
        let kept = stage.decimate(&sine(100.0));
        assert_eq!(kept.len(), 2000);
        for (m, y) in kept.iter().enumerate().skip(100).take(1800) {
            let expected = (2.0 * std::f64::consts::PI * 100.0 * (2 * m) as f64 / rate).sin();
            assert!((y - expected).abs() < 2e-4, "{m}: {y} vs {expected}");
        }
        let removed = stage.decimate(&sine(400.0));
        assert!(removed[100..1900].iter().all(|y| y.abs() < 2e-4));
    }

    /// The stage fed block by block gives the outputs of one call on the whole signal, bit for
    /// bit, whatever the blocks' sizes (down to single samples, far below the filter's length)
    /// and the signal's length (odd or even).
    #[test]
    fn a_decimator_fed_in_blocks_equals_decimating_the_whole_signal() {
        let stage = Halfband::design(0.35, 80.0);
        let mut state: u64 = 7;
        let signal: Vec<f64> = (0..5001)
            .map(|_| {
                state = state
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1);
                (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect();
        for length in [5001, 5000, 3, 40] {
            let whole = stage.decimate(&signal[..length]);
            for block in [1, 2, 7, 13, 64, 1000, 4096, 8000] {
                let mut decimator = Decimator::new(&stage);
                let mut streamed = Vec::new();
                for chunk in signal[..length].chunks(block) {
                    decimator.push(chunk, &mut streamed);
                }
                decimator.finish(&mut streamed);
                assert_eq!(streamed.len(), whole.len(), "{length} in blocks of {block}");
                let same = streamed
                    .iter()
                    .zip(&whole)
                    .all(|(a, b)| a.to_bits() == b.to_bits());
                assert!(same, "{length} in blocks of {block}");
            }
        }
    }
}
