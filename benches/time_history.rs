//! The time-history analysis of `POST /spectra/time-history`: 26 bands (1–315 Hz) of white noise
//! at 4096 Hz, for records of 15 to 240 s. Prints one line per record length with the best and
//! median of the runs; `scripts/time-history-bench.sh` runs it beside scipy's decimated `sosfilt`
//! bank on the same machine. Then the "cost" lines: per rate, weighting and window, the measured
//! analysis time over the work [`cost::work`] counts, the figure
//! [`cost::SECONDS_PER_SECTION_SAMPLE`] is fitted to. Run: `cargo bench --bench time_history`
//! (`-- cost` for the cost lines only).

use std::hint::black_box;
use std::time::Instant;

use tvi_service::domain::time_history::cost;
use tvi_service::domain::time_history::filter_bank::FilterBank;
use tvi_service::domain::time_history::{
    Options, Quantity, Record, TimeWeighting, Window, analyse,
};

const RATE_HZ: f64 = 4096.0;

/// Uniform white noise from a fixed-seed xorshift generator.
fn noise(samples: usize) -> Vec<f64> {
    let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
    (0..samples)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect()
}

/// Best and median of `runs` timings of `work`, in milliseconds.
fn time(runs: usize, mut work: impl FnMut()) -> (f64, f64) {
    let mut times: Vec<f64> = (0..runs)
        .map(|_| {
            let start = Instant::now();
            work();
            start.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    (times[0], times[runs / 2])
}

fn main() {
    // `cargo bench` passes `--bench`; a filter argument `cost` runs the cost lines only.
    if !std::env::args().any(|a| a == "cost") {
        speed();
    }
    costs();
}

/// Per rate (about 2.5 M samples each), weighting and window: the measured time of the analysis
/// against the estimate, and the seconds per section-sample of work.
fn costs() {
    for (rate_hz, seconds) in [(127.0, 20_000.0), (4096.0, 600.0), (51_200.0, 50.0)] {
        let samples = noise((rate_hz * seconds) as usize);
        let bank = FilterBank::new(rate_hz);
        let work = cost::work(&bank, samples.len());
        let record = Record::new(rate_hz, samples, Quantity::Velocity).unwrap();
        for (window, passes) in [
            (Window::Whole, 1.0),
            (Window::Passage { threshold_db: 10.0 }, 2.0),
        ] {
            for time_weighting in [
                TimeWeighting::Leq,
                TimeWeighting::Fast,
                TimeWeighting::OneSecond,
            ] {
                let options = Options {
                    window,
                    time_weighting,
                };
                let (best, _) = time(3, || {
                    black_box(analyse(black_box(&record), options).unwrap());
                });
                let estimate = cost::estimated_seconds(&bank, record.samples().len(), options);
                println!(
                    "cost {rate_hz:>7} Hz {time_weighting:?}/{window:?}: {:.3} s, estimate {estimate:.3} s, \
                     {:.3e} s per section-sample",
                    best / 1e3,
                    best / 1e3 / (passes * work)
                );
            }
        }
    }
}

fn speed() {
    let bank = FilterBank::new(RATE_HZ);
    let (design_best, _) = time(20, || {
        black_box(FilterBank::new(RATE_HZ));
    });
    println!("bank design at {RATE_HZ} Hz: best {design_best:.3} ms");
    for seconds in [15.0, 30.0, 60.0, 120.0, 240.0] {
        let samples = noise((seconds * RATE_HZ) as usize);
        let (filter_best, filter_median) = time(15, || {
            black_box(bank.filter(black_box(&samples)));
        });
        let record = Record::new(RATE_HZ, samples.clone(), Quantity::Velocity).unwrap();
        let options = Options {
            window: Window::Whole,
            time_weighting: TimeWeighting::Leq,
        };
        let (analysis_best, analysis_median) = time(15, || {
            black_box(analyse(black_box(&record), options).unwrap());
        });
        let fast = Options {
            window: Window::Passage { threshold_db: 10.0 },
            time_weighting: TimeWeighting::Fast,
        };
        let (fast_best, _) = time(15, || {
            black_box(analyse(black_box(&record), fast).unwrap());
        });
        println!(
            "record {seconds:>5} s ({} samples): bank best {filter_best:.2} ms (median {filter_median:.2}); \
             analysis leq/whole best {analysis_best:.2} ms (median {analysis_median:.2}); \
             fast/passage best {fast_best:.2} ms",
            samples.len()
        );
    }
}
