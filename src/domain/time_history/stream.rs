//! The filter bank over a record block by block: the band signals stream past a [`BandSink`]
//! and are never held whole, so the memory is that of the record, a block per level and what
//! the sink keeps, not bands × samples.
//!
//! Each level's band-pass sections and half-band stage carry their state from block to block;
//! the band samples are those of [`FilterBank::filter`] on the whole record, bit for bit.

use std::time::Instant;

use super::cascade::Chains;
use super::error::AnalysisError;
use super::filter_bank::FilterBank;
use super::halfband::Decimator;

/// Record samples per block: 512 KiB of samples, the band outputs of a level a few MiB.
pub const BLOCK_SAMPLES: usize = 1 << 16;

/// What takes the band signals as they stream by.
pub trait BandSink {
    /// The next `samples` of band `band` (an index into [`FilterBank::filters`]); the first is
    /// the band's sample `first` (at the band's rate).
    fn take(&mut self, band: usize, first: usize, samples: &[f64]);
}

/// One decimation level: its bands, the stage to the next level, and scratch for a block.
struct Level {
    bands: Vec<usize>,
    chains: Chains,
    /// To the next level; none on the deepest.
    decimator: Option<Decimator>,
    /// Samples of this level so far.
    produced: usize,
    outputs: Vec<Vec<f64>>,
    decimated: Vec<f64>,
}

/// Streams `samples` (at the bank's rate) through `bank` in blocks of `block_samples`, checking
/// `deadline` before each block.
pub fn stream(
    bank: &FilterBank,
    samples: &[f64],
    block_samples: usize,
    deadline: Option<Instant>,
    sink: &mut impl BandSink,
) -> Result<(), AnalysisError> {
    let deepest = bank.deepest_level();
    let mut levels: Vec<Level> = (0..=deepest)
        .map(|level| {
            let bands: Vec<usize> = (0..bank.filters().len())
                .filter(|&i| bank.filters()[i].level == level)
                .collect();
            let sections: Vec<_> = bands.iter().map(|&i| &bank.filters()[i].sections).collect();
            Level {
                chains: Chains::new(&sections),
                outputs: vec![Vec::new(); bands.len()],
                bands,
                decimator: (level < deepest).then(|| Decimator::new(bank.halfband())),
                produced: 0,
                decimated: Vec::new(),
            }
        })
        .collect();
    for block in samples.chunks(block_samples.max(1)) {
        if deadline.is_some_and(|d| Instant::now() >= d) {
            return Err(AnalysisError::DeadlinePassed);
        }
        feed(&mut levels, block, sink);
    }
    finish(&mut levels, sink);
    Ok(())
}

/// The next `input` samples of `levels[0]` through its bands, and decimated on to the deeper
/// levels as far as the half-band stages let them through.
fn feed(levels: &mut [Level], input: &[f64], sink: &mut impl BandSink) {
    let Some((level, deeper)) = levels.split_first_mut() else {
        return;
    };
    if input.is_empty() {
        return;
    }
    for output in &mut level.outputs {
        output.resize(input.len(), 0.0);
    }
    let mut outputs: Vec<&mut [f64]> = level.outputs.iter_mut().map(|o| &mut o[..]).collect();
    level.chains.run(input, &mut outputs);
    for (&band, output) in level.bands.iter().zip(&level.outputs) {
        sink.take(band, level.produced, output);
    }
    level.produced += input.len();
    if let Some(decimator) = &mut level.decimator {
        level.decimated.clear();
        decimator.push(input, &mut level.decimated);
        feed(deeper, &level.decimated, sink);
    }
}

/// The end of the record: each stage's held-back outputs on to the next level, level by level.
fn finish(levels: &mut [Level], sink: &mut impl BandSink) {
    let Some((level, deeper)) = levels.split_first_mut() else {
        return;
    };
    if let Some(decimator) = &mut level.decimator {
        level.decimated.clear();
        decimator.finish(&mut level.decimated);
        feed(deeper, &level.decimated, sink);
        finish(deeper, sink);
    }
}

/// Samples on `level` of a record of `samples`: each stage keeps every second one, the first
/// included.
pub fn level_length(samples: usize, level: usize) -> usize {
    (0..level).fold(samples, |n, _| n.div_ceil(2))
}
