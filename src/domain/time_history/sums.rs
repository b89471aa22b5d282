//! What the analysis needs of each band signal, accumulated as its samples stream by
//! ([`super::stream`]): the sum of squares over the window, the maximum of a running mean square
//! inside it, and for the passage window the broadband Fast mean square on a coarse grid.
//!
//! Each sum takes the same products in the same order as the whole-signal functions of
//! [`super::running`] do, so the results are theirs bit for bit.

use std::collections::VecDeque;

use super::running::{Maximum, TimeWeighting, exponential_coefficient, exponential_step};
use super::stream::BandSink;

/// The running maximum a band keeps besides its sum of squares.
#[derive(Clone, Debug)]
enum Running {
    None,
    /// Exponential: the running mean square from the first sample, its largest value in the
    /// window and the sample it was at (the last of equal ones).
    Exponential {
        a: f64,
        m: f64,
        best: Option<(f64, usize)>,
    },
    /// Linear over `ring.len()` samples: the window's last samples, their sum of squares, and
    /// the largest mean square with the sample its interval ended at (the first of equal ones).
    Linear {
        ring: Vec<f64>,
        sum: f64,
        best: Option<(f64, usize)>,
    },
}

/// One band's sums over the window's samples `from..to` (at the band's rate).
#[derive(Clone, Debug)]
pub struct BandSums {
    rate_hz: f64,
    from: usize,
    to: usize,
    sum_squares: f64,
    running: Running,
}

/// Samples after which the linear running sum is summed afresh: the running difference of
/// squares drifts (as in [`super::running::maximum_linear`]).
const LINEAR_RESUM: usize = 4096;

impl BandSums {
    pub fn new(
        rate_hz: f64,
        from: usize,
        to: usize,
        time_weighting: TimeWeighting,
        averaging_s: f64,
    ) -> Self {
        let running = match time_weighting {
            TimeWeighting::Leq => Running::None,
            TimeWeighting::OneSecond => Running::Linear {
                ring: vec![0.0; ((averaging_s * rate_hz).round() as usize).max(1)],
                sum: 0.0,
                best: None,
            },
            _ => Running::Exponential {
                a: exponential_coefficient(rate_hz, averaging_s),
                m: 0.0,
                best: None,
            },
        };
        Self {
            rate_hz,
            from,
            to,
            sum_squares: 0.0,
            running,
        }
    }

    /// The band's samples from sample `first` on; nothing past the window is needed.
    pub fn take(&mut self, first: usize, samples: &[f64]) {
        if first >= self.to {
            return;
        }
        let end = (first + samples.len()).min(self.to);
        let start = first.max(self.from).min(end);
        let in_window = &samples[start - first..end - first];
        for &x in in_window {
            self.sum_squares += x * x;
        }
        match &mut self.running {
            Running::None => {}
            Running::Exponential { a, m, best } => {
                // From the record's first sample on, the maximum only inside the window.
                for (n, &x) in (first..end).zip(samples) {
                    *m = exponential_step(*a, *m, x);
                    if n >= self.from && best.is_none_or(|(b, _)| m.total_cmp(&b).is_ge()) {
                        *best = Some((*m, n));
                    }
                }
            }
            Running::Linear { ring, sum, best } => {
                for (n, &x) in (start..end).zip(in_window) {
                    linear_step(ring, sum, best, n - self.from, n, x);
                }
            }
        }
    }

    /// The mean square over the window (0 for a window without samples).
    pub fn mean_square(&self) -> f64 {
        self.sum_squares / (self.to - self.from).max(1) as f64
    }

    /// The largest running mean square in the window, if the weighting has one there.
    pub fn maximum(&self) -> Option<Maximum> {
        match &self.running {
            Running::None => None,
            Running::Exponential { best, .. } | Running::Linear { best, .. } => {
                best.map(|(mean_square, n)| Maximum {
                    mean_square,
                    time_s: n as f64 / self.rate_hz,
                })
            }
        }
    }
}

/// Sample `x` (sample `n`, the window's `count`-th) into the linear running sum: the first
/// `ring.len()` fill it; each later one replaces the sample that leaves the interval.
fn linear_step(
    ring: &mut [f64],
    sum: &mut f64,
    best: &mut Option<(f64, usize)>,
    count: usize,
    n: usize,
    x: f64,
) {
    let length = ring.len();
    if count < length {
        ring[count] = x;
        *sum += x * x;
        if count + 1 == length {
            *best = Some((*sum / length as f64, n));
        }
        return;
    }
    let slot = count % length;
    let old = ring[slot];
    *sum += x * x - old * old;
    ring[slot] = x;
    if count % LINEAR_RESUM == 0 {
        // Oldest to newest: x[n + 1 − length] is in the slot after the newest.
        *sum = ring[slot + 1..]
            .iter()
            .chain(&ring[..=slot])
            .map(|x| x * x)
            .sum();
    }
    let mean_square = sum.max(0.0) / length as f64;
    if best.is_some_and(|(b, _)| mean_square > b) {
        *best = Some((mean_square, n));
    }
}

/// The sums of every band of a bank over one window.
pub struct WindowSums(pub Vec<BandSums>);

impl BandSink for WindowSums {
    fn take(&mut self, band: usize, first: usize, samples: &[f64]) {
        self.0[band].take(first, samples);
    }
}

/// The broadband Fast running mean square, Σ over the bands of scale × the band's running mean
/// square, on the grid of the slowest band rate (every `step`-th sample of a band), summed in
/// the order of the bands as each grid point becomes known to all of them.
pub struct BroadbandGrid {
    bands: Vec<GridBand>,
    length: usize,
    pub grid: Vec<f64>,
}

struct GridBand {
    a: f64,
    m: f64,
    step: usize,
    scale: f64,
    /// Grid values not yet summed over all bands.
    pending: VecDeque<f64>,
}

impl BroadbandGrid {
    /// Bands as (rate, grid step, scale) in the bank's order, each step a power of two;
    /// `length` grid points.
    pub fn new(bands: impl Iterator<Item = (f64, usize, f64)>, length: usize, tau_s: f64) -> Self {
        let bands: Vec<_> = bands.collect();
        assert!(bands.iter().all(|(_, step, _)| step.is_power_of_two()));
        Self {
            bands: bands
                .into_iter()
                .map(|(rate_hz, step, scale)| GridBand {
                    a: exponential_coefficient(rate_hz, tau_s),
                    m: 0.0,
                    step,
                    scale,
                    pending: VecDeque::new(),
                })
                .collect(),
            length,
            grid: Vec::with_capacity(length),
        }
    }
}

impl BandSink for BroadbandGrid {
    fn take(&mut self, band: usize, first: usize, samples: &[f64]) {
        let this = &mut self.bands[band];
        // Steps are powers of two: a mask, not a division per sample.
        let mask = this.step - 1;
        for (n, &x) in (first..).zip(samples) {
            this.m = exponential_step(this.a, this.m, x);
            if n & mask == 0 {
                this.pending.push_back(this.m);
            }
        }
        let ready = self
            .bands
            .iter()
            .map(|b| b.pending.len())
            .min()
            .unwrap_or(0);
        for _ in 0..ready {
            let mut sum = 0.0;
            for b in &mut self.bands {
                sum += b.scale * b.pending.pop_front().expect("ready in every band");
            }
            if self.grid.len() < self.length {
                self.grid.push(sum);
            }
        }
    }
}
