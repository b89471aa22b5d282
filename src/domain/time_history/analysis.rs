//! One-third-octave velocity levels of a record over a window.
//!
//! Each band signal's mean square over the window gives its L_eq; with a time weighting, the
//! largest running mean square gives its maximum level. Levels are velocity levels re 5e-8 m/s
//! (method §2). An acceleration record is integrated band by band: the velocity mean square of a
//! band is its acceleration mean square divided by (2π f_m)², f_m the exact mid-band frequency.
//! That is exact for an acceleration spectrum that is flat within the band, since the band mean
//! of 1/f² over f₁…f₂ is 1/(f₁f₂) = 1/f_m² (base-10 edges: f_m = √(f₁f₂)); for a spectrum
//! sloping by ±6 dB per octave within the band it is off by less than 0.03 dB.

use std::time::Instant;

use super::error::AnalysisError;
use super::filter_bank::{BandFilter, FilterBank};
use super::record::{Quantity, Record};
use super::running::{Maximum, TimeWeighting, Window, passage};
use super::stream::{BLOCK_SAMPLES, level_length, stream};
use super::sums::{BandSums, BroadbandGrid, WindowSums};
use crate::domain::bands::Band;
use crate::domain::reference::{Quantity as _, Velocity};

/// How to analyse a record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    pub window: Window,
    pub time_weighting: TimeWeighting,
}

/// A band's levels and how they were obtained.
#[derive(Clone, Debug, PartialEq)]
pub struct BandLevel {
    pub band: Band,
    /// Velocity level L_eq over the window, dB re 5e-8 m/s.
    pub leq_db: f64,
    /// The largest time-weighted velocity level, dB re 5e-8 m/s, and when it occurred.
    pub max_db: Option<f64>,
    pub max_time_s: Option<f64>,
    /// The rate the band was filtered at, Hz.
    pub rate_hz: f64,
    pub settling_time_s: f64,
    /// Bandwidth × window length: for a noise-like signal the level scatters by about
    /// 4.34/√(B·T) dB.
    pub bandwidth_time_product: f64,
}

/// A band that was not computed, and why.
#[derive(Clone, Debug, PartialEq)]
pub enum DroppedBand {
    /// The band's upper edge is beyond 45 % of the sampling rate.
    BeyondSamplingRate { band: Band, limit_hz: f64 },
    /// The window ends before the band's filter has settled from the start of the record.
    NotSettled {
        band: Band,
        settling_time_s: f64,
        window_end_s: f64,
    },
    /// The window is shorter than one period of the band's lower edge.
    WindowTooShort { band: Band, period_s: f64 },
    /// The band carries no signal at all (its mean square is 0).
    NoSignal { band: Band },
}

/// A band that was computed but whose level is uncertain.
#[derive(Clone, Debug, PartialEq)]
pub enum BandWarning {
    /// The window starts before the band's filter has settled: for a steady signal the level is
    /// about `bias_db` low.
    StartTransient {
        band: Band,
        settling_time_s: f64,
        bias_db: f64,
    },
    /// The window is short for the bandwidth: a noise-like signal's level scatters by about
    /// `standard_deviation_db`.
    ShortWindow {
        band: Band,
        bandwidth_time_product: f64,
        standard_deviation_db: f64,
    },
}

/// What the analysis of a record gives.
#[derive(Clone, Debug, PartialEq)]
pub struct Analysis {
    pub start_s: f64,
    pub end_s: f64,
    pub bands: Vec<BandLevel>,
    pub dropped: Vec<DroppedBand>,
    pub warnings: Vec<BandWarning>,
    /// Taps of each half-band decimation stage.
    pub halfband_taps: usize,
}

/// Above this scatter a band's level is warned about (dB).
const WARN_STANDARD_DEVIATION_DB: f64 = 1.0;
/// Above this start-up bias a band's level is warned about (dB).
const WARN_BIAS_DB: f64 = 0.1;

/// The velocity mean square of `mean_square` (of the record's quantity) in `band`.
pub(super) fn velocity_mean_square(mean_square: f64, quantity: Quantity, band: Band) -> f64 {
    match quantity {
        Quantity::Velocity => mean_square,
        Quantity::Acceleration => {
            let omega = 2.0 * std::f64::consts::PI * band.centre_hz();
            mean_square / (omega * omega)
        }
    }
}

/// dB re 5e-8 m/s of a velocity mean square in (m/s)².
fn velocity_level_db(mean_square: f64) -> f64 {
    let reference = Velocity::canonical_reference().amplitude_si;
    10.0 * (mean_square / (reference * reference)).log10()
}

/// Samples `from..to` of a band signal at `rate_hz` that fall in `start_s..end_s`.
pub(super) fn sample_range(
    rate_hz: f64,
    length: usize,
    start_s: f64,
    end_s: f64,
) -> (usize, usize) {
    let index = |t: f64| ((t * rate_hz - 1e-9).ceil().max(0.0) as usize).min(length);
    (index(start_s), index(end_s))
}

/// Analyses `record` with the class-1 bank for its rate (designed once per rate).
pub fn analyse(record: &Record, options: Options) -> Result<Analysis, AnalysisError> {
    analyse_with(&FilterBank::for_rate(record.rate_hz()), record, options)
}

/// As [`analyse`] with a bank already designed for the record's rate.
pub fn analyse_with(
    bank: &FilterBank,
    record: &Record,
    options: Options,
) -> Result<Analysis, AnalysisError> {
    analyse_until(bank, record, options, None)
}

/// As [`analyse_with`], stopping with [`AnalysisError::DeadlinePassed`] once `deadline` has
/// passed (checked between blocks of [`BLOCK_SAMPLES`] record samples).
///
/// The record streams through the bank ([`super::stream`]) and each band keeps only its sums
/// ([`super::sums`]): memory is the record's and O(block × levels + bands × 1 s), whatever the
/// record's length. A passage window needs the broadband level before the band levels can be
/// summed over it, so it streams the record twice: twice the filtering work of the other
/// windows.
pub fn analyse_until(
    bank: &FilterBank,
    record: &Record,
    options: Options,
    deadline: Option<Instant>,
) -> Result<Analysis, AnalysisError> {
    analyse_in_blocks(bank, record, options, deadline, BLOCK_SAMPLES)
}

/// As [`analyse_until`] in blocks of `block_samples`.
pub(super) fn analyse_in_blocks(
    bank: &FilterBank,
    record: &Record,
    options: Options,
    deadline: Option<Instant>,
    block_samples: usize,
) -> Result<Analysis, AnalysisError> {
    check(bank, record, options)?;
    let (start_s, end_s) = match options.window {
        Window::Whole => (0.0, record.duration_s()),
        Window::Interval { start_s, end_s } => (start_s, end_s.min(record.duration_s())),
        Window::Passage { threshold_db } => {
            passage_window(bank, record, threshold_db, deadline, block_samples)?
                .ok_or(AnalysisError::NoPassage)?
        }
    };
    if let Some(averaging_s) = options.time_weighting.time_s()
        && options.time_weighting == TimeWeighting::OneSecond
        && end_s - start_s < averaging_s
    {
        return Err(AnalysisError::WindowShorterThanAveraging {
            window_s: end_s - start_s,
            averaging_s,
        });
    }
    let samples = record.samples().len();
    let averaging_s = options.time_weighting.time_s().unwrap_or(0.0);
    let mut sums = WindowSums(
        bank.filters()
            .iter()
            .map(|f| {
                let length = level_length(samples, f.level);
                let (from, to) = sample_range(f.rate_hz, length, start_s, end_s);
                BandSums::new(f.rate_hz, from, to, options.time_weighting, averaging_s)
            })
            .collect(),
    );
    stream(bank, record.samples(), block_samples, deadline, &mut sums)?;
    let results: Vec<(f64, Option<Maximum>)> = sums
        .0
        .iter()
        .map(|s| (s.mean_square(), s.maximum()))
        .collect();
    Ok(assemble(bank, record, start_s, end_s, &results))
}

/// The bank fits the record, and the window is one.
fn check(bank: &FilterBank, record: &Record, options: Options) -> Result<(), AnalysisError> {
    assert_eq!(bank.rate_hz(), record.rate_hz());
    if bank.filters().is_empty() {
        return Err(AnalysisError::NoBandFits {
            rate_hz: record.rate_hz(),
        });
    }
    let duration_s = record.duration_s();
    if let Window::Interval { start_s, end_s } = options.window
        && !(start_s.is_finite()
            && end_s.is_finite()
            && 0.0 <= start_s
            && start_s < end_s
            && end_s <= duration_s * (1.0 + 1e-12))
    {
        return Err(AnalysisError::WindowOutsideRecord {
            start_s,
            end_s,
            duration_s,
        });
    }
    if let Window::Passage { threshold_db } = options.window
        && !(threshold_db.is_finite() && threshold_db > 0.0)
    {
        return Err(AnalysisError::Threshold(threshold_db));
    }
    Ok(())
}

/// The analysis over `start_s..end_s` from each band's mean square over it and the maximum of
/// its running mean square (in the order of the bank's filters).
pub(super) fn assemble(
    bank: &FilterBank,
    record: &Record,
    start_s: f64,
    end_s: f64,
    results: &[(f64, Option<Maximum>)],
) -> Analysis {
    let mut analysis = Analysis {
        start_s,
        end_s,
        bands: Vec::new(),
        dropped: bank
            .beyond_rate()
            .iter()
            .map(|&band| DroppedBand::BeyondSamplingRate {
                band,
                limit_hz: 0.45 * record.rate_hz(),
            })
            .collect(),
        warnings: Vec::new(),
        halfband_taps: bank.halfband_length(),
    };
    for (filter, &(mean_square, max)) in bank.filters().iter().zip(results) {
        band_level(filter, mean_square, max, record.quantity(), &mut analysis);
    }
    analysis.dropped.sort_by_key(DroppedBand::band);
    analysis
}

impl DroppedBand {
    pub fn band(&self) -> Band {
        match self {
            DroppedBand::BeyondSamplingRate { band, .. }
            | DroppedBand::NotSettled { band, .. }
            | DroppedBand::WindowTooShort { band, .. }
            | DroppedBand::NoSignal { band } => *band,
        }
    }
}

impl BandWarning {
    pub fn band(&self) -> Band {
        match self {
            BandWarning::StartTransient { band, .. } | BandWarning::ShortWindow { band, .. } => {
                *band
            }
        }
    }
}

/// One band's levels over the analysis window, or why it has none; with its warnings.
fn band_level(
    filter: &BandFilter,
    mean_square: f64,
    max: Option<Maximum>,
    quantity: Quantity,
    analysis: &mut Analysis,
) {
    let band = filter.band;
    let (start_s, end_s) = (analysis.start_s, analysis.end_s);
    let period_s = 1.0 / band.lower_edge_hz();
    if end_s - start_s < period_s {
        analysis
            .dropped
            .push(DroppedBand::WindowTooShort { band, period_s });
        return;
    }
    if end_s < filter.settling_time_s {
        analysis.dropped.push(DroppedBand::NotSettled {
            band,
            settling_time_s: filter.settling_time_s,
            window_end_s: end_s,
        });
        return;
    }
    let velocity = velocity_mean_square(mean_square, quantity, band);
    if velocity <= 0.0 {
        analysis.dropped.push(DroppedBand::NoSignal { band });
        return;
    }
    let max = max.filter(|m| m.mean_square > 0.0);
    let bandwidth_hz = band.upper_edge_hz() - band.lower_edge_hz();
    let bandwidth_time_product = bandwidth_hz * (end_s - start_s);
    let standard_deviation_db = 10.0 / std::f64::consts::LN_10 / bandwidth_time_product.sqrt();
    if standard_deviation_db > WARN_STANDARD_DEVIATION_DB {
        analysis.warnings.push(BandWarning::ShortWindow {
            band,
            bandwidth_time_product,
            standard_deviation_db,
        });
    }
    let bias_db = start_up_bias_db(filter, start_s, end_s);
    if bias_db < -WARN_BIAS_DB {
        analysis.warnings.push(BandWarning::StartTransient {
            band,
            settling_time_s: filter.settling_time_s,
            bias_db,
        });
    }
    analysis.bands.push(BandLevel {
        band,
        leq_db: velocity_level_db(velocity),
        max_db: max.map(|m| velocity_level_db(velocity_mean_square(m.mean_square, quantity, band))),
        max_time_s: max.map(|m| m.time_s),
        rate_hz: filter.rate_hz,
        settling_time_s: filter.settling_time_s,
        bandwidth_time_product,
    });
}

/// For a steady signal, how much lower the window's L_eq is than the settled level because the
/// filter starts from rest at the first sample: the window misses ∫(1 − C(t)) dt of the band's
/// power, C the normalised cumulative impulse-response energy, which [`BandFilter`] holds.
fn start_up_bias_db(filter: &BandFilter, start_s: f64, end_s: f64) -> f64 {
    let missing_s = filter.missing_energy_s(start_s, end_s);
    10.0 * (1.0 - missing_s / (end_s - start_s)).max(1e-12).log10()
}

/// The passage window from the Fast running mean square of the velocity summed over the bands,
/// on the grid of the slowest band rate: a first pass of the record through the bank.
fn passage_window(
    bank: &FilterBank,
    record: &Record,
    threshold_db: f64,
    deadline: Option<Instant>,
    block_samples: usize,
) -> Result<Option<(f64, f64)>, AnalysisError> {
    let filters = bank.filters();
    let deepest = bank.deepest_level();
    let grid_rate = bank.rate_hz() / f64::from(1u32 << deepest);
    let samples = record.samples().len();
    let grid_length = filters
        .iter()
        .map(|f| level_length(samples, f.level).div_ceil(1 << (deepest - f.level)))
        .min()
        .unwrap_or(0);
    let bands = filters.iter().map(|f| {
        let scale = velocity_mean_square(1.0, record.quantity(), f.band);
        (f.rate_hz, 1 << (deepest - f.level), scale)
    });
    let fast_s = TimeWeighting::Fast
        .time_s()
        .expect("an exponential weighting");
    let mut broadband = BroadbandGrid::new(bands, grid_length, fast_s);
    stream(
        bank,
        record.samples(),
        block_samples,
        deadline,
        &mut broadband,
    )?;
    Ok(passage(&broadband.grid, grid_rate, threshold_db))
}
