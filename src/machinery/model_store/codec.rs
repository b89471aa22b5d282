//! The payloads of stored values: every number kept bit for bit, so that a restarted service
//! answers exactly what it answered before.
//!
//! The rail receptance table (1.2 MB of complex numbers, the value worth storing most) and TM_L
//! sets are written as little-endian IEEE 754 words, with no dependency and at memory speed, and
//! so is a site's prediction (the model's TM_L per band and its single-frequency responses):
//! domain types only, so that a change of the API's JSON never changes what the store holds.

use crate::domain::bands::Band;
use crate::domain::reference::LineTransferMobility;
use crate::domain::spectrum::BandSpectrum;
use crate::domain::track_ground::{FrequencyResponse, Prediction, RailReceptanceTable};
use num_complex::Complex64;

use super::Kind;

/// A site's TM_L over the profile bands at each of a set of distances.
pub type SiteLineTransferMobilities = Vec<BandSpectrum<LineTransferMobility>>;

/// A value the store can keep: its kind, and its bytes both ways. `decode` answers `None` for
/// any bytes it did not write (never panics).
pub trait Persist: Sized {
    const KIND: Kind;
    fn encode(&self) -> Vec<u8>;
    fn decode(bytes: &[u8]) -> Option<Self>;
}

/// Little-endian words into a buffer.
#[derive(Default)]
pub(crate) struct Writer(pub Vec<u8>);

impl Writer {
    pub fn u8(&mut self, value: u8) {
        self.0.push(value);
    }
    pub fn u32(&mut self, value: u32) {
        self.0.extend_from_slice(&value.to_le_bytes());
    }
    pub fn u64(&mut self, value: u64) {
        self.0.extend_from_slice(&value.to_le_bytes());
    }
    pub fn f64(&mut self, value: f64) {
        self.0.extend_from_slice(&value.to_bits().to_le_bytes());
    }
    pub fn len(&mut self, len: usize) {
        self.u32(u32::try_from(len).expect("stored sequences are far below 4 G items"));
    }
    pub fn band(&mut self, band: Band) {
        self.u8(band.position() as u8);
    }
}

/// Little-endian words out of a buffer; `None` past its end.
pub struct Reader<'a>(pub &'a [u8]);

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> Option<[u8; N]> {
        let (head, rest) = self.0.split_first_chunk::<N>()?;
        self.0 = rest;
        Some(*head)
    }
    pub fn u8(&mut self) -> Option<u8> {
        self.take::<1>().map(|[b]| b)
    }
    pub fn u32(&mut self) -> Option<u32> {
        self.take().map(u32::from_le_bytes)
    }
    pub fn u64(&mut self) -> Option<u64> {
        self.take().map(u64::from_le_bytes)
    }
    pub fn f64(&mut self) -> Option<f64> {
        self.take().map(|b| f64::from_bits(u64::from_le_bytes(b)))
    }
    /// A sequence's length, refused when its items (of `item_bytes` at least) cannot all be there:
    /// a garbage length allocates nothing.
    pub fn len(&mut self, item_bytes: usize) -> Option<usize> {
        let len = self.u32()? as usize;
        (len.checked_mul(item_bytes)? <= self.0.len()).then_some(len)
    }
    pub fn band(&mut self) -> Option<Band> {
        let position = self.u8()? as usize;
        Band::all().nth(position)
    }
    /// Whether every byte was read.
    pub fn done(&self) -> bool {
        self.0.is_empty()
    }
}

impl Persist for Prediction {
    const KIND: Kind = Kind::Prediction;
    fn encode(&self) -> Vec<u8> {
        let mut out = Writer::default();
        let distances = self
            .band_levels
            .first()
            .map_or(0, |(_, levels)| levels.len());
        out.len(distances);
        out.len(self.band_levels.len());
        for (band, levels) in &self.band_levels {
            out.band(*band);
            levels.iter().for_each(|&level| out.f64(level));
        }
        out.len(self.responses.len());
        for response in &self.responses {
            out.f64(response.frequency_hz);
            response
                .line_transfer_mobility
                .iter()
                .for_each(|&value| out.f64(value));
            match response.rail_receptance_m_per_n {
                Some(value) => {
                    out.u8(1);
                    out.f64(value.re);
                    out.f64(value.im);
                }
                None => out.u8(0),
            }
            out.u8(u8::from(response.converged));
            out.u64(response.integrand_evaluations as u64);
        }
        out.u64(self.computation_time.as_secs());
        out.u32(self.computation_time.subsec_nanos());
        out.0
    }

    fn decode(bytes: &[u8]) -> Option<Self> {
        let mut input = Reader(bytes);
        let distances = input.len(0)?;
        // Checked: "decode never panics" on every target, 32-bit ones too.
        let band_bytes = distances.checked_mul(8)?.checked_add(1)?;
        let response_bytes = distances.checked_add(1)?.checked_mul(8)?.checked_add(10)?;
        let bands = input.len(band_bytes)?;
        let mut band_levels = Vec::with_capacity(bands);
        for _ in 0..bands {
            let band = input.band()?;
            let levels = (0..distances).map(|_| input.f64()).collect::<Option<_>>()?;
            band_levels.push((band, levels));
        }
        let count = input.len(response_bytes)?;
        let mut responses = Vec::with_capacity(count);
        for _ in 0..count {
            let frequency_hz = input.f64()?;
            let line_transfer_mobility =
                (0..distances).map(|_| input.f64()).collect::<Option<_>>()?;
            let rail_receptance_m_per_n = match input.u8()? {
                0 => None,
                1 => Some(Complex64::new(input.f64()?, input.f64()?)),
                _ => return None,
            };
            let converged = match input.u8()? {
                0 => false,
                1 => true,
                _ => return None,
            };
            responses.push(FrequencyResponse {
                frequency_hz,
                line_transfer_mobility,
                rail_receptance_m_per_n,
                converged,
                integrand_evaluations: usize::try_from(input.u64()?).ok()?,
            });
        }
        let seconds = input.u64()?;
        let nanos = input.u32()?;
        if nanos >= 1_000_000_000 || !input.done() {
            return None;
        }
        let prediction = Prediction {
            band_levels,
            responses,
            computation_time: std::time::Duration::new(seconds, nanos),
        };
        // Only one encoding of a prediction (its distance count is its bands' own): the stored
        // one, or nothing.
        (prediction.encode() == bytes).then_some(prediction)
    }
}

impl Persist for RailReceptanceTable {
    const KIND: Kind = Kind::RailReceptance;
    fn encode(&self) -> Vec<u8> {
        let mut out = Writer::default();
        out.len(self.frequencies.len());
        for (i, &(band, frequency_hz)) in self.frequencies.iter().enumerate() {
            out.band(band);
            out.f64(frequency_hz);
            out.u8(u8::from(self.converged[i]));
        }
        out.f64(self.computation_seconds);
        out.len(self.frequencies.first().map_or(0, |_| self.row(0).len()));
        for i in 0..self.frequencies.len() {
            for value in self.row(i) {
                out.f64(value.re);
                out.f64(value.im);
            }
        }
        out.0
    }

    fn decode(bytes: &[u8]) -> Option<Self> {
        let mut input = Reader(bytes);
        let count = input.len(10)?;
        let mut frequencies = Vec::with_capacity(count);
        let mut converged = Vec::with_capacity(count);
        for _ in 0..count {
            frequencies.push((input.band()?, input.f64()?));
            converged.push(match input.u8()? {
                0 => false,
                1 => true,
                _ => return None,
            });
        }
        let computation_seconds = input.f64()?;
        let grid = input.len(16 * count.max(1))?;
        let mut rows = vec![Vec::with_capacity(grid); count];
        for row in &mut rows {
            for _ in 0..grid {
                row.push(Complex64::new(input.f64()?, input.f64()?));
            }
        }
        if !input.done() {
            return None;
        }
        let table = rebuild(frequencies, &rows, converged, computation_seconds);
        // The table is rebuilt through its public constructor (which lays out its own grid): it
        // is the stored one only if it encodes to the same bytes.
        (table.encode() == bytes).then_some(table)
    }
}

/// A table with `rows` at the grid separations of [`RailReceptanceTable::from_fn`].
fn rebuild(
    frequencies: Vec<(crate::domain::bands::Band, f64)>,
    rows: &[Vec<Complex64>],
    converged: Vec<bool>,
    computation_seconds: f64,
) -> RailReceptanceTable {
    use crate::domain::track_ground::SEPARATION_STEP_M;
    let row_of: std::collections::HashMap<u64, usize> = frequencies
        .iter()
        .enumerate()
        .rev() // the first of equal frequencies wins
        .map(|(i, &(_, f))| (f.to_bits(), i))
        .collect();
    let nan = Complex64::new(f64::NAN, f64::NAN);
    let mut table = RailReceptanceTable::from_fn(frequencies, |f, x| {
        let m = (x / SEPARATION_STEP_M).round() as usize;
        row_of
            .get(&f.to_bits())
            .and_then(|&i| rows[i].get(m).copied())
            .unwrap_or(nan)
    });
    table.converged = converged;
    table.computation_seconds = computation_seconds;
    table
}

impl Persist for SiteLineTransferMobilities {
    const KIND: Kind = Kind::LineTransferMobilities;
    fn encode(&self) -> Vec<u8> {
        let mut out = Writer::default();
        out.len(self.len());
        for spectrum in self {
            out.len(spectrum.len());
            for (band, level_db) in spectrum.iter() {
                out.band(band);
                out.f64(level_db);
            }
        }
        out.0
    }

    fn decode(bytes: &[u8]) -> Option<Self> {
        let mut input = Reader(bytes);
        let count = input.len(4)?;
        let mut sets = Vec::with_capacity(count);
        for _ in 0..count {
            let bands = input.len(9)?;
            let mut levels = Vec::with_capacity(bands);
            for _ in 0..bands {
                levels.push((input.band()?, input.f64()?));
            }
            // Canonical order, each band once: what `from_canonical` takes as given.
            if !levels.windows(2).all(|w| w[0].0 < w[1].0) {
                return None;
            }
            sets.push(BandSpectrum::from_canonical(levels));
        }
        input.done().then_some(sets)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> RailReceptanceTable {
        let frequencies = vec![
            (Band::from_frequency(10.0).unwrap(), 9.1),
            (Band::from_frequency(10.0).unwrap(), 10.7),
            (Band::from_frequency(250.0).unwrap(), 251.3),
        ];
        let mut table = RailReceptanceTable::from_fn(frequencies, |f, x| {
            Complex64::new((f * x).sin() * 1e-9 / 3.0, -1e-10 / (1.0 + x + f))
        });
        table.converged[1] = false;
        table.computation_seconds = 1.234_567_891_234;
        table
    }

    fn same_bits(a: &RailReceptanceTable, b: &RailReceptanceTable) -> bool {
        a.encode() == b.encode() && a == b
    }

    #[test]
    fn a_rail_receptance_table_round_trips_bit_for_bit() {
        let table = table();
        let bytes = table.encode();
        let back = RailReceptanceTable::decode(&bytes).unwrap();
        assert!(same_bits(&table, &back));
        assert_eq!(back.at(2, 13.37), table.at(2, 13.37));
    }

    #[test]
    fn a_cut_or_altered_table_does_not_decode() {
        let bytes = table().encode();
        for len in [0, 3, 4, 20, bytes.len() / 2, bytes.len() - 1] {
            assert!(
                RailReceptanceTable::decode(&bytes[..len]).is_none(),
                "{len}"
            );
        }
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(RailReceptanceTable::decode(&longer).is_none());
        // A band position past the last band, a converged flag that is not 0 or 1.
        let (mut band, mut flag) = (bytes.clone(), bytes.clone());
        band[4] = 200;
        flag[4 + 9] = 2;
        assert!(RailReceptanceTable::decode(&band).is_none());
        assert!(RailReceptanceTable::decode(&flag).is_none());
        // A huge announced length allocates nothing and fails.
        assert!(RailReceptanceTable::decode(&u32::MAX.to_le_bytes()).is_none());
    }

    #[test]
    fn line_transfer_mobilities_round_trip() {
        let sets: SiteLineTransferMobilities = vec![
            BandSpectrum::from_canonical(
                Band::all()
                    .take(25)
                    .map(|b| (b, -60.0 - b.centre_hz().ln() / 7.0)),
            ),
            BandSpectrum::from_canonical([(Band::from_frequency(4.0).unwrap(), -0.1)]),
        ];
        let bytes = sets.encode();
        assert_eq!(SiteLineTransferMobilities::decode(&bytes), Some(sets));
        assert!(SiteLineTransferMobilities::decode(&bytes[..bytes.len() - 1]).is_none());
    }

    fn prediction() -> Prediction {
        let response = |frequency_hz: f64, rail: Option<Complex64>, converged| FrequencyResponse {
            frequency_hz,
            line_transfer_mobility: vec![1e-7 / frequency_hz, 3e-8 / frequency_hz.sqrt()],
            rail_receptance_m_per_n: rail,
            converged,
            integrand_evaluations: 417,
        };
        Prediction {
            band_levels: vec![
                (Band::from_frequency(10.0).unwrap(), vec![-141.3, -149.87]),
                (
                    Band::from_frequency(12.5).unwrap(),
                    vec![-139.1, f64::MIN_POSITIVE],
                ),
            ],
            responses: vec![
                response(10.0, Some(Complex64::new(1.1e-9, -2.2e-10)), true),
                response(12.5, None, false),
            ],
            computation_time: std::time::Duration::new(2, 123_456_789),
        }
    }

    // What a restarted service reads is what it computed: every double, flag and nanosecond.
    #[test]
    fn a_prediction_round_trips_bit_for_bit() {
        let prediction = prediction();
        let bytes = prediction.encode();
        let back = Prediction::decode(&bytes).unwrap();
        assert_eq!(back, prediction);
        assert_eq!(back.encode(), bytes);
    }

    #[test]
    fn a_cut_or_altered_prediction_does_not_decode() {
        let bytes = prediction().encode();
        for len in [0, 3, 4, 8, 9, bytes.len() / 2, bytes.len() - 1] {
            assert!(Prediction::decode(&bytes[..len]).is_none(), "{len}");
        }
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(Prediction::decode(&longer).is_none());
        // Another distance count than the bands', a band past the last, a flag not 0 or 1.
        let (mut distances, mut band, mut flag) = (bytes.clone(), bytes.clone(), bytes.clone());
        distances[0] = 1;
        band[8] = 200;
        let first_response = 8 + 2 * (1 + 16) + 4;
        flag[first_response + 8 * 3] = 2;
        for altered in [&distances, &band, &flag] {
            assert!(Prediction::decode(altered).is_none());
        }
        assert!(Prediction::decode(&[0xff; 8]).is_none());
    }
}
