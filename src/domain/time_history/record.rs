//! A recorded time signal, validated.

use crate::domain::readable::readable;

/// What the samples measure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// Particle velocity, m/s.
    Velocity,
    /// Acceleration, m/s²: integrated to velocity band by band (see [`super::analysis`]).
    Acceleration,
}

/// Largest sample magnitude accepted, in SI units: squares and sums of squares of a record stay
/// finite (1e100 m/s is beyond any vibration by a hundred orders of magnitude).
pub const MAX_SAMPLE: f64 = 1e100;
/// Highest sampling rate accepted (1 MHz: above any vibration recorder).
pub const MAX_RATE_HZ: f64 = 1e6;
/// Fewest samples a record may have.
pub const MIN_SAMPLES: usize = 2;

/// Samples at a constant rate, in SI units of their quantity.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    rate_hz: f64,
    samples: Vec<f64>,
    quantity: Quantity,
}

/// Why samples are not a record.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RecordError {
    #[error("the sampling rate must be a finite number above 0 and at most 1 MHz, not {}", readable(.0))]
    Rate(f64),
    #[error("a record needs at least {MIN_SAMPLES} samples; this one has {0}")]
    TooShort(usize),
    #[error("sample {index} is {}: samples must be finite and at most 1e100 in magnitude", readable(.value))]
    Sample { index: usize, value: f64 },
}

impl Record {
    /// Reports the first non-finite or oversized sample; use [`Record::bad_samples`] for all.
    pub fn new(rate_hz: f64, samples: Vec<f64>, quantity: Quantity) -> Result<Record, RecordError> {
        if !(rate_hz.is_finite() && rate_hz > 0.0 && rate_hz <= MAX_RATE_HZ) {
            return Err(RecordError::Rate(rate_hz));
        }
        if samples.len() < MIN_SAMPLES {
            return Err(RecordError::TooShort(samples.len()));
        }
        if let Some(index) = Self::bad_samples(&samples).next() {
            return Err(RecordError::Sample {
                index,
                value: samples[index],
            });
        }
        Ok(Record {
            rate_hz,
            samples,
            quantity,
        })
    }

    /// Indices of samples that are not finite or exceed [`MAX_SAMPLE`].
    pub fn bad_samples(samples: &[f64]) -> impl Iterator<Item = usize> + '_ {
        samples
            .iter()
            .enumerate()
            .filter(|(_, v)| !(v.is_finite() && v.abs() <= MAX_SAMPLE))
            .map(|(i, _)| i)
    }

    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    pub fn samples(&self) -> &[f64] {
        &self.samples
    }

    pub fn quantity(&self) -> Quantity {
        self.quantity
    }

    /// Length in seconds: samples / rate.
    pub fn duration_s(&self) -> f64 {
        self.samples.len() as f64 / self.rate_hz
    }
}
