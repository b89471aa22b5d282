//! Band spectra: one level per one-third-octave band, each band at most once, stored re the
//! quantity's canonical reference (see [`super::reference`]).

use std::collections::BTreeMap;
use std::marker::PhantomData;

use super::bands::Band;
use super::reference::{Quantity, Reference};

/// Largest level magnitude accepted, in dB. Real levels lie within ±300 dB of any reference the
/// service knows; the bound keeps every sum, difference and spread of levels finite.
pub const MAX_LEVEL_DB: f64 = 1000.0;

/// Levels of quantity `Q` per band, in dB re `Q::canonical_reference()`.
#[derive(Clone, Debug, PartialEq)]
pub struct BandSpectrum<Q: Quantity> {
    levels_db: BTreeMap<Band, f64>,
    quantity: PhantomData<Q>,
}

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
    #[error("level {level_db} dB is beyond ±1000 dB, the range of physical levels")]
    LevelOutOfRange { index: usize, level_db: f64 },
}

impl<Q: Quantity> Default for BandSpectrum<Q> {
    fn default() -> Self {
        Self {
            levels_db: BTreeMap::new(),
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
        let mut first_index: BTreeMap<Band, usize> = BTreeMap::new();
        let mut spectrum = Self::default();
        let mut errors = Vec::new();
        for (index, (band, level_db)) in levels.into_iter().enumerate() {
            if let Some(&first) = first_index.get(&band) {
                errors.push(SpectrumError::DuplicateBand { band, index, first });
                continue;
            }
            first_index.insert(band, index);
            if !(level_db.is_finite() && level_db.abs() <= MAX_LEVEL_DB) {
                errors.push(SpectrumError::LevelOutOfRange { index, level_db });
                continue;
            }
            spectrum.levels_db.insert(band, level_db + offset_db);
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
        Self {
            levels_db: levels.into_iter().collect(),
            quantity: PhantomData,
        }
    }

    /// Level of a band re the canonical reference.
    pub fn get(&self, band: Band) -> Option<f64> {
        self.levels_db.get(&band).copied()
    }

    /// Bands and canonical levels, ascending in frequency.
    pub fn iter(&self) -> impl Iterator<Item = (Band, f64)> + Clone + '_ {
        self.levels_db.iter().map(|(&band, &level)| (band, level))
    }

    pub fn bands(&self) -> impl DoubleEndedIterator<Item = Band> + Clone + '_ {
        self.levels_db.keys().copied()
    }

    pub fn contains(&self, band: Band) -> bool {
        self.levels_db.contains_key(&band)
    }

    pub fn len(&self) -> usize {
        self.levels_db.len()
    }

    pub fn is_empty(&self) -> bool {
        self.levels_db.is_empty()
    }

    /// Levels re another reference of the same quantity.
    pub fn levels_re(&self, reference: Reference) -> impl Iterator<Item = (Band, f64)> + '_ {
        let offset_db = Q::canonical_reference().offset_to_db(reference);
        self.iter()
            .map(move |(band, level)| (band, level + offset_db))
    }
}
