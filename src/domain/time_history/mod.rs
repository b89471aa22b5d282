//! From a recorded time signal of a train passage to one-third-octave band levels: the
//! measurement chain that analysers (and scipy or phonometry scripts) do before the method can
//! start.
//!
//! - [`record`]: the validated record (rate, samples in SI units, velocity or acceleration).
//! - [`filter_bank`]: the IEC 61260-1 class-1 bank, order-6 Butterworth band-passes in f64 on a
//!   half-band decimation cascade ([`butterworth`], [`halfband`]); [`iec_61260`] holds the mask
//!   it is tested against.
//! - [`running`]: time weightings (exponential Fast and Slow, linear 1 s) and the passage window.
//! - [`stream`]: the bank over the record block by block, and [`sums`]: what each band keeps of
//!   its signal as it streams by (the band signals are never held whole).
//! - [`analysis`]: band levels over a window, the maximum running r.m.s., and what was left out
//!   or is uncertain, and why; [`cost`]: its CPU time, estimated before it runs.

pub mod analysis;
pub mod butterworth;
mod cascade;
pub mod cost;
pub mod error;
pub mod filter_bank;
pub mod halfband;
pub mod iec_61260;
pub mod record;
pub mod running;
pub mod stream;
pub mod sums;

pub use analysis::{
    Analysis, BandLevel, BandWarning, DroppedBand, Options, analyse, analyse_until,
};
pub use error::AnalysisError;
pub use record::{Quantity, Record, RecordError};
pub use running::{TimeWeighting, Window};

#[cfg(test)]
mod stream_tests;
#[cfg(test)]
mod tests;
