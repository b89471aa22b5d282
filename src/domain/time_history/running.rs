//! Time weightings (running r.m.s.) and the windows a record is analysed over.

/// How the band signal is averaged over time besides the window's L_eq.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TimeWeighting {
    /// Only the equivalent level over the window.
    Leq,
    /// Exponential, τ = 0.125 s (IEC 61672-1:2013 §5.8, "F"; DIN 45672-2 and E DIN 45672-3
    /// "Max-Hold Fast").
    Fast,
    /// Exponential, τ = 1 s (IEC 61672-1:2013 §5.8, "S").
    Slow,
    /// Linear over the last 1 s (ISO 2631-1:1997 §6.3.1, Eq. 4, the running r.m.s. of MTVV).
    OneSecond,
}

impl TimeWeighting {
    /// The exponential time constant or the linear averaging time, s.
    pub fn time_s(self) -> Option<f64> {
        match self {
            TimeWeighting::Leq => None,
            TimeWeighting::Fast => Some(0.125),
            TimeWeighting::Slow | TimeWeighting::OneSecond => Some(1.0),
        }
    }
}

/// The part of the record the band levels are the L_eq of.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Window {
    /// The whole record.
    Whole,
    /// From `start_s` to `end_s` after the first sample.
    Interval { start_s: f64, end_s: f64 },
    /// The passage: from the first to the last moment the Fast-weighted velocity level summed
    /// over the bands (1–315 Hz, or as far as the rate allows) is within `threshold_db` of its
    /// maximum (DIN 45672-2:1995's T_2 starts where the amplitude first reaches about a quarter of
    /// its maxima, −12 dB; 10 dB is the default).
    Passage { threshold_db: f64 },
}

/// The default threshold of the passage window, dB below the maximum running level.
pub const DEFAULT_PASSAGE_THRESHOLD_DB: f64 = 10.0;

/// A maximum of a running mean square and when (s after the first sample) it occurred.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Maximum {
    pub mean_square: f64,
    pub time_s: f64,
}

/// The exponentially weighted running mean square of `signal` (at `rate_hz`) with time constant
/// `time_constant_s`, from rest: m[n] = a·m[n−1] + (1 − a)·x[n]², a = exp(−1/(τ·rate)).
pub fn exponential_mean_square(signal: &[f64], rate_hz: f64, time_constant_s: f64) -> Vec<f64> {
    let a = exponential_coefficient(rate_hz, time_constant_s);
    let mut m = 0.0;
    signal
        .iter()
        .map(|&x| {
            m = exponential_step(a, m, x);
            m
        })
        .collect()
}

/// The decay per sample a = exp(−1/(τ·rate)) of an exponential weighting.
pub fn exponential_coefficient(rate_hz: f64, time_constant_s: f64) -> f64 {
    (-1.0 / (time_constant_s * rate_hz)).exp()
}

/// One step of the exponential running mean square: a·m + (1 − a)·x² (one expression, so that
/// every caller rounds alike).
#[inline]
pub fn exponential_step(a: f64, m: f64, x: f64) -> f64 {
    a * m + (1.0 - a) * x * x
}

/// The largest value of `running` (at `rate_hz`) over samples `from..to`.
pub fn maximum(running: &[f64], rate_hz: f64, from: usize, to: usize) -> Option<Maximum> {
    running[from..to]
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(i, &mean_square)| Maximum {
            mean_square,
            time_s: (from + i) as f64 / rate_hz,
        })
}

/// The largest mean square over `averaging_s` ending at a sample of `from..to` with the whole
/// averaging interval inside `from..to`; none when `from..to` is shorter than it.
pub fn maximum_linear(
    signal: &[f64],
    rate_hz: f64,
    averaging_s: f64,
    from: usize,
    to: usize,
) -> Option<Maximum> {
    let length = ((averaging_s * rate_hz).round() as usize).max(1);
    if to - from < length {
        return None;
    }
    let mut sum: f64 = signal[from..from + length].iter().map(|x| x * x).sum();
    let mut best = Maximum {
        mean_square: sum / length as f64,
        time_s: (from + length - 1) as f64 / rate_hz,
    };
    for end in from + length..to {
        sum += signal[end] * signal[end] - signal[end - length] * signal[end - length];
        // Recomputed exactly now and then: the running difference of squares drifts.
        if (end - from) % 4096 == 0 {
            sum = signal[end + 1 - length..=end].iter().map(|x| x * x).sum();
        }
        let mean_square = sum.max(0.0) / length as f64;
        if mean_square > best.mean_square {
            best = Maximum {
                mean_square,
                time_s: end as f64 / rate_hz,
            };
        }
    }
    Some(best)
}

/// The passage: the first and last sample of `broadband` (a running mean square at `rate_hz`)
/// within `threshold_db` of its maximum, as seconds from the first sample (end exclusive).
pub fn passage(broadband: &[f64], rate_hz: f64, threshold_db: f64) -> Option<(f64, f64)> {
    let peak = broadband.iter().copied().fold(0.0, f64::max);
    if peak <= 0.0 {
        return None;
    }
    let floor = peak * 10f64.powf(-threshold_db / 10.0);
    let first = broadband.iter().position(|&m| m >= floor)?;
    let last = broadband.iter().rposition(|&m| m >= floor)?;
    Some((first as f64 / rate_hz, (last + 1) as f64 / rate_hz))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A steady sine's exponential mean square settles to A²/2 and reaches 1 − e^(−1) of it
    /// after one time constant (for a step in x², by the definition of τ).
    #[test]
    fn exponential_weighting_has_its_time_constant() {
        let rate = 8192.0;
        let ones = vec![1.0; 8192];
        let running = exponential_mean_square(&ones, rate, 0.125);
        let at_tau = running[(0.125 * rate) as usize - 1];
        assert!((at_tau - (1.0 - (-1.0f64).exp())).abs() < 1e-3, "{at_tau}");
        assert!((running[8191] - 1.0).abs() < 1e-3);
    }

    #[test]
    fn the_linear_maximum_finds_the_loudest_second() {
        let rate = 100.0;
        let mut signal = vec![1.0; 500];
        for x in &mut signal[200..300] {
            *x = 3.0;
        }
        let max = maximum_linear(&signal, rate, 1.0, 0, 500).unwrap();
        assert!((max.mean_square - 9.0).abs() < 1e-12);
        assert!((max.time_s - 2.99).abs() < 1e-12);
        assert!(maximum_linear(&signal, rate, 1.0, 0, 50).is_none());
    }

    #[test]
    fn the_passage_is_where_the_level_is_within_the_threshold_of_its_maximum() {
        let rate = 10.0;
        let mut level = vec![1e-4; 100];
        for (i, m) in level.iter_mut().enumerate().take(70).skip(20) {
            *m = if (30..60).contains(&i) { 1.0 } else { 0.2 };
        }
        assert_eq!(passage(&level, rate, 10.0), Some((2.0, 7.0)));
        assert_eq!(passage(&level, rate, 5.0), Some((3.0, 6.0)));
        assert_eq!(passage(&[0.0; 10], rate, 10.0), None);
    }
}
