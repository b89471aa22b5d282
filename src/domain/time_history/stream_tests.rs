//! The streamed analysis against the whole-signal one it replaces: every band signal of
//! [`FilterBank::filter`] held whole, the running functions of [`super::running`] over it. Block
//! by block, with the filter states carried over, the band samples and every sum are the same
//! operations in the same order, so the analyses agree bit for bit (compared by their `Debug`
//! text, which spells every f64 exactly), whatever the block size.

use std::time::Instant;

use super::analysis::{analyse_in_blocks, assemble, sample_range, velocity_mean_square};
use super::filter_bank::FilterBank;
use super::running::{exponential_mean_square, maximum, maximum_linear, passage};
use super::*;

/// The analysis as it was before streaming: every band signal whole.
fn whole_signal_analysis(bank: &FilterBank, record: &Record, options: Options) -> Analysis {
    let signals = bank.filter(record.samples());
    let duration_s = record.duration_s();
    let (start_s, end_s) = match options.window {
        Window::Whole => (0.0, duration_s),
        Window::Interval { start_s, end_s } => (start_s, end_s.min(duration_s)),
        Window::Passage { threshold_db } => {
            whole_signal_passage(bank, &signals, record.quantity(), threshold_db).unwrap()
        }
    };
    let results: Vec<_> = bank
        .filters()
        .iter()
        .zip(&signals)
        .map(|(filter, signal)| {
            let rate = filter.rate_hz;
            let (from, to) = sample_range(rate, signal.len(), start_s, end_s);
            let mean_square =
                signal[from..to].iter().map(|x| x * x).sum::<f64>() / (to - from).max(1) as f64;
            let max = match options.time_weighting {
                TimeWeighting::Leq => None,
                TimeWeighting::OneSecond => maximum_linear(signal, rate, 1.0, from, to),
                weighting => {
                    let tau = weighting.time_s().unwrap();
                    maximum(&exponential_mean_square(signal, rate, tau), rate, from, to)
                }
            };
            (mean_square, max)
        })
        .collect();
    assemble(bank, record, start_s, end_s, &results)
}

fn whole_signal_passage(
    bank: &FilterBank,
    signals: &[Vec<f64>],
    quantity: Quantity,
    threshold_db: f64,
) -> Option<(f64, f64)> {
    let filters = bank.filters();
    let deepest = filters.iter().map(|f| f.level).max()?;
    let grid_rate = bank.rate_hz() / f64::from(1u32 << deepest);
    let grid_length = signals
        .iter()
        .zip(filters)
        .map(|(s, f)| s.len().div_ceil(1 << (deepest - f.level)))
        .min()?;
    let mut broadband = vec![0.0; grid_length];
    for (filter, signal) in filters.iter().zip(signals) {
        let running = exponential_mean_square(signal, filter.rate_hz, 0.125);
        let step = 1 << (deepest - filter.level);
        let scale = velocity_mean_square(1.0, quantity, filter.band);
        for (g, sum) in broadband.iter_mut().enumerate() {
            *sum += scale * running[g * step];
        }
    }
    passage(&broadband, grid_rate, threshold_db)
}

/// Weak noise with a louder burst of two sines over the middle third: a passage to find.
fn passage_record(rate_hz: f64, seconds: f64, quantity: Quantity) -> Record {
    let n = (seconds * rate_hz) as usize;
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let samples = (0..n)
        .map(|i| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let noise = ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 1e-6;
            let t = i as f64 / rate_hz;
            let burst = if (seconds / 3.0..2.0 * seconds / 3.0).contains(&t) {
                let w = 2.0 * std::f64::consts::PI * t;
                1e-3 * (w * 0.11 * rate_hz).sin() + 3e-4 * (w * 2.3).sin()
            } else {
                0.0
            };
            noise + burst
        })
        .collect();
    Record::new(rate_hz, samples, quantity).unwrap()
}

const WEIGHTINGS: [TimeWeighting; 4] = [
    TimeWeighting::Leq,
    TimeWeighting::Fast,
    TimeWeighting::Slow,
    TimeWeighting::OneSecond,
];

fn assert_streamed_equals_whole(record: &Record, blocks: &[usize]) {
    let bank = FilterBank::new(record.rate_hz());
    let duration_s = record.duration_s();
    let windows = [
        Window::Whole,
        Window::Interval {
            start_s: 0.3 * duration_s,
            end_s: 0.9 * duration_s,
        },
        Window::Passage { threshold_db: 10.0 },
    ];
    for window in windows {
        for time_weighting in WEIGHTINGS {
            let options = Options {
                window,
                time_weighting,
            };
            let whole = format!("{:?}", whole_signal_analysis(&bank, record, options));
            for &block in blocks {
                let streamed = analyse_in_blocks(&bank, record, options, None, block).unwrap();
                assert_eq!(
                    format!("{streamed:?}"),
                    whole,
                    "{} Hz, {options:?}, blocks of {block}",
                    record.rate_hz()
                );
            }
        }
    }
}

/// At rates whose banks have one level (127 Hz) up to eight (51.2 kHz), in blocks of one
/// sample, of fewer samples than the half-band's 35 taps, of sizes that are not powers of two,
/// of the default and of more than the whole record: the same analysis, bit for bit.
#[test]
fn the_streamed_analysis_equals_the_whole_signal_one_bit_for_bit() {
    let cases = [
        (4096.0, 24.0, Quantity::Velocity),
        (127.0, 120.0, Quantity::Velocity),
        (1000.0, 30.0, Quantity::Acceleration),
        (300.0, 40.0, Quantity::Velocity),
        (51_200.0, 4.0, Quantity::Velocity),
    ];
    for (rate, seconds, quantity) in cases {
        let record = passage_record(rate, seconds, quantity);
        let n = record.samples().len();
        assert_streamed_equals_whole(&record, &[7, 33, 1000, 4097, stream::BLOCK_SAMPLES, n + 5]);
    }
    let short = passage_record(4096.0, 3.0, Quantity::Velocity);
    assert_streamed_equals_whole(&short, &[1, 2]);
}

/// A deadline that has passed stops the analysis before its first block, for every window.
#[test]
fn an_analysis_past_its_deadline_stops() {
    let record = passage_record(1000.0, 10.0, Quantity::Velocity);
    for window in [Window::Whole, Window::Passage { threshold_db: 10.0 }] {
        let options = Options {
            window,
            time_weighting: TimeWeighting::Fast,
        };
        let bank = FilterBank::new(1000.0);
        let deadline = Some(Instant::now());
        assert_eq!(
            analyse_until(&bank, &record, options, deadline),
            Err(AnalysisError::DeadlinePassed)
        );
        assert!(analyse_until(&bank, &record, options, None).is_ok());
    }
}
