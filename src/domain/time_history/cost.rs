//! The CPU time of an analysis, estimated before it runs from the work the bank does on the
//! record: each band's second-order sections and sums on its level's samples, and the half-band
//! stages between levels.

use super::analysis::Options;
use super::filter_bank::{BUTTERWORTH_ORDER, FilterBank};
use super::running::Window;
use super::stream::level_length;

/// The sums a band keeps per sample (sum of squares, running mean square and its maximum), in
/// second-order sections of work.
const SUMS_PER_BAND_SAMPLE: f64 = 1.0;
/// A half-band tap per output (two additions and a multiplication over contiguous samples, which
/// the compiler packs into vector registers), in second-order sections of work.
const SECTIONS_PER_HALFBAND_TAP: f64 = 0.25;
/// Single-thread seconds per second-order section and sample. Fitted with
/// `cargo bench --bench time_history -- cost` (the measured time of each analysis over its
/// [`work`]) on the 2-core development machine (2026-12, x86-64, release build, both cores
/// shared with two other builds): records of about 2.5 M samples of noise at 127 Hz (18 bands
/// on one level, no half-band), 4096 Hz and 51.2 kHz (mostly half-band stages), with the leq,
/// fast and 1 s weightings, whole and passage windows. The ratios were 1.2e-9 to 2.7e-9 s
/// (one outlier at 3.4e-9 s); the figure is rounded up from the bulk, so that the estimate errs
/// long, and the deadline stops what it underestimates.
pub const SECONDS_PER_SECTION_SAMPLE: f64 = 3.0e-9;

/// The work of streaming `samples` once through `bank`, in second-order section-samples.
pub fn work(bank: &FilterBank, samples: usize) -> f64 {
    let deepest = bank.deepest_level();
    let taps = bank.halfband().nonzero_taps() as f64;
    (0..=deepest)
        .map(|level| {
            let bands = bank.filters().iter().filter(|f| f.level == level).count() as f64;
            let band_work = BUTTERWORTH_ORDER as f64 + SUMS_PER_BAND_SAMPLE;
            let own = level_length(samples, level) as f64 * bands * band_work;
            let decimation = if level < deepest {
                level_length(samples, level + 1) as f64 * taps * SECTIONS_PER_HALFBAND_TAP
            } else {
                0.0
            };
            own + decimation
        })
        .sum()
}

/// The single-thread seconds of analysing `samples` with `bank` as `options` ask: a passage
/// window streams the record twice (see [`super::analysis::analyse_until`]).
pub fn estimated_seconds(bank: &FilterBank, samples: usize, options: Options) -> f64 {
    let passes = match options.window {
        Window::Passage { .. } => 2.0,
        Window::Whole | Window::Interval { .. } => 1.0,
    };
    passes * work(bank, samples) * SECONDS_PER_SECTION_SAMPLE
}
