//! Band spectra: one level per one-third-octave band, each band at most once, stored re the
//! quantity's canonical reference (see [`super::reference`]).

use crate::domain::readable::readable;

use std::marker::PhantomData;

use super::bands::{BAND_COUNT, Band};
use super::reference::{Quantity, Reference};

/// Largest level magnitude accepted, in dB. Real levels lie within ±300 dB of any reference the
/// service knows; the bound keeps every sum, difference and spread of levels finite.
pub const MAX_LEVEL_DB: f64 = 1000.0;

/// Levels of quantity `Q` per band, in dB re `Q::canonical_reference()`.
///
/// Stored densely, indexed by [`Band::position`], with a mask of the bands present: a spectrum is
/// a few hundred bytes on the stack, cloned without allocating, and read without a search (a request of
/// 10,000 vehicles builds about 100,000 of them).
#[derive(Clone, Debug, PartialEq)]
pub struct BandSpectrum<Q: Quantity> {
    /// Absent bands hold 0.0, so that the derived equality compares present bands only.
    levels_db: [f64; BAND_COUNT],
    /// Bit `position` set: that band is present.
    present: u32,
    quantity: PhantomData<Q>,
}

const _: () = assert!(
    BAND_COUNT <= u32::BITS as usize,
    "the mask holds every band"
);

/// Why band levels do not make a spectrum.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SpectrumError {
    /// Index (in the caller's order) of the second occurrence, and of the first.
    #[error("band {band} is listed twice (first at index {first})")]
    DuplicateBand {
        band: Band,
        index: usize,
        first: usize,
    },
    #[error("level {} dB is beyond ±1000 dB, the range of physical levels", readable(.level_db))]
    LevelOutOfRange { index: usize, level_db: f64 },
}

impl<Q: Quantity> Default for BandSpectrum<Q> {
    fn default() -> Self {
        Self {
            levels_db: [0.0; BAND_COUNT],
            present: 0,
            quantity: PhantomData,
        }
    }
}

impl<Q: Quantity> BandSpectrum<Q> {
    /// A spectrum from (band, level) pairs expressed re `reference`; fails on a band listed twice
    /// or a non-finite level, reporting every offending index.
    pub fn from_levels(
        levels: impl IntoIterator<Item = (Band, f64)>,
        reference: Reference,
    ) -> Result<Self, Vec<SpectrumError>> {
        let offset_db = reference.offset_to_db(Q::canonical_reference());
        let mut first_index = [usize::MAX; BAND_COUNT];
        let mut spectrum = Self::default();
        let mut errors = Vec::new();
        for (index, (band, level_db)) in levels.into_iter().enumerate() {
            let first = first_index[band.position()];
            if first != usize::MAX {
                errors.push(SpectrumError::DuplicateBand { band, index, first });
                continue;
            }
            first_index[band.position()] = index;
            if !(level_db.is_finite() && level_db.abs() <= MAX_LEVEL_DB) {
                errors.push(SpectrumError::LevelOutOfRange { index, level_db });
                continue;
            }
            spectrum.insert(band, level_db + offset_db);
        }
        if errors.is_empty() {
            Ok(spectrum)
        } else {
            Err(errors)
        }
    }

    /// A spectrum from canonical levels computed by the domain core; used where the bands are
    /// known to be distinct.
    pub fn from_canonical(levels: impl IntoIterator<Item = (Band, f64)>) -> Self {
        let mut spectrum = Self::default();
        for (band, level_db) in levels {
            spectrum.insert(band, level_db);
        }
        spectrum
    }

    /// Sets (or replaces) a band's canonical level.
    fn insert(&mut self, band: Band, level_db: f64) {
        self.levels_db[band.position()] = level_db;
        self.present |= 1 << band.position();
    }

    /// Level of a band re the canonical reference.
    pub fn get(&self, band: Band) -> Option<f64> {
        self.contains(band).then(|| self.levels_db[band.position()])
    }

    /// Bands and canonical levels, ascending in frequency.
    pub fn iter(&self) -> impl Iterator<Item = (Band, f64)> + Clone + '_ {
        self.bands()
            .map(|band| (band, self.levels_db[band.position()]))
    }

    pub fn bands(&self) -> impl DoubleEndedIterator<Item = Band> + Clone + '_ {
        let present = self.present;
        Band::all().filter(move |band| present & (1 << band.position()) != 0)
    }

    pub fn contains(&self, band: Band) -> bool {
        self.present & (1 << band.position()) != 0
    }

    pub fn len(&self) -> usize {
        self.present.count_ones() as usize
    }

    pub fn is_empty(&self) -> bool {
        self.present == 0
    }

    /// Levels re another reference of the same quantity.
    pub fn levels_re(&self, reference: Reference) -> impl Iterator<Item = (Band, f64)> + '_ {
        let offset_db = Q::canonical_reference().offset_to_db(reference);
        self.iter()
            .map(move |(band, level)| (band, level + offset_db))
    }
}
