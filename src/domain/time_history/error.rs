//! Why a record cannot be analysed as asked: the error of [`super::analysis`], which
//! [`super::stream`] also stops with when the deadline passes (a module of its own, below both).

use crate::domain::readable::readable;

/// Why a record cannot be analysed as asked.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    #[error(
        "the window {}–{} s is not an interval inside the record (0–{} s)",
        readable(.start_s),
        readable(.end_s),
        readable(.duration_s)
    )]
    WindowOutsideRecord {
        start_s: f64,
        end_s: f64,
        duration_s: f64,
    },
    #[error("the passage threshold must be a finite number above 0 dB, not {}", readable(.0))]
    Threshold(f64),
    #[error("no passage found: the record is silent in every band")]
    NoPassage,
    #[error(
        "the window ({} s) is shorter than the {averaging_s} s of the time weighting",
        readable(.window_s)
    )]
    WindowShorterThanAveraging { window_s: f64, averaging_s: f64 },
    #[error(
        "at {} Hz no band of 1–315 Hz fits: the 1 Hz band needs at least 2.5 Hz (its upper edge at 45 % of the rate)",
        readable(.rate_hz)
    )]
    NoBandFits { rate_hz: f64 },
    #[error("the analysis did not finish before its deadline")]
    DeadlinePassed,
}
