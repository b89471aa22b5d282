//! One-third-octave bands, base 10 (IEC 61260-1:2014, clause 5.2 and 5.4).
//!
//! The exact mid-band frequency of band `n` is `10^(n/10)` Hz and its edges are
//! `f_m · 10^(∓1/20)`. The service covers n = 0…25, i.e. 1 Hz to 315 Hz (method §3).

use crate::domain::readable::readable;

use std::fmt;

/// Lowest band index served (1 Hz).
const FIRST_INDEX: i32 = 0;
/// Highest band index served (315 Hz).
const LAST_INDEX: i32 = 25;
/// Number of bands the service knows.
pub const BAND_COUNT: usize = (LAST_INDEX - FIRST_INDEX + 1) as usize;

/// Nominal labels of IEC 61260-1:2014 Annex E for n = 0…25.
const NOMINAL_LABELS_HZ: [f64; BAND_COUNT] = [
    1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0,
    50.0, 63.0, 80.0, 100.0, 125.0, 160.0, 200.0, 250.0, 315.0,
];

/// How far (relative to the exact centre) a given frequency may lie from a band centre and still
/// name that band. Nominal labels differ from exact centres by at most 1 % (1.6 Hz vs 1.585 Hz);
/// neighbouring centres are 26 % apart, so 3 % cannot be ambiguous.
pub const CENTRE_TOLERANCE: f64 = 0.03;

/// A one-third-octave band of the service's range, identified by its base-10 index.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Band(u8);

/// Why a frequency does not name a band of the service.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BandError {
    #[error("{} Hz is not a finite positive frequency", readable(.0))]
    NotPositive(f64),
    #[error(
        "{} Hz is not a one-third-octave band centre (nearest: {nearest_nominal_hz} Hz, exact {nearest_exact_hz:.4} Hz; tolerance ±3 %)",
        readable(.frequency_hz)
    )]
    NotABandCentre {
        frequency_hz: f64,
        nearest_nominal_hz: f64,
        nearest_exact_hz: f64,
    },
    #[error(
        "{} Hz is a one-third-octave band outside the service's range 1–315 Hz (nearest served band: {} Hz)",
        readable(.frequency_hz),
        if *.frequency_hz < 1.0 { 1.0 } else { 315.0 }
    )]
    OutOfRange { frequency_hz: f64 },
}

impl Band {
    /// All bands of the service, ascending.
    pub fn all() -> impl DoubleEndedIterator<Item = Band> + ExactSizeIterator + Clone {
        (0..BAND_COUNT as u8).map(Band)
    }

    /// The band of base-10 index `n` (0 = 1 Hz), if served.
    pub fn from_index(n: i32) -> Option<Band> {
        (FIRST_INDEX..=LAST_INDEX)
            .contains(&n)
            .then(|| Band((n - FIRST_INDEX) as u8))
    }

    /// The band a frequency names, by nominal label or exact centre (method §3). Never snaps a
    /// frequency that is not within [`CENTRE_TOLERANCE`] of a centre.
    pub fn from_frequency(frequency_hz: f64) -> Result<Band, BandError> {
        if !(frequency_hz.is_finite() && frequency_hz > 0.0) {
            return Err(BandError::NotPositive(frequency_hz));
        }
        // Most spectra name their bands by nominal label: found without a logarithm (a request
        // of 10,000 vehicles names half a million bands).
        if let Ok(position) =
            NOMINAL_LABELS_HZ.binary_search_by(|label| label.total_cmp(&frequency_hz))
        {
            return Ok(Band(position as u8));
        }
        let n = (10.0 * frequency_hz.log10()).round() as i32;
        let exact = 10f64.powf(f64::from(n) / 10.0);
        if ((frequency_hz - exact) / exact).abs() > CENTRE_TOLERANCE {
            let nearest = Band::from_index(n.clamp(FIRST_INDEX, LAST_INDEX)).expect("clamped");
            return Err(BandError::NotABandCentre {
                frequency_hz,
                nearest_nominal_hz: nearest.nominal_hz(),
                nearest_exact_hz: nearest.centre_hz(),
            });
        }
        Band::from_index(n).ok_or(BandError::OutOfRange { frequency_hz })
    }

    /// Whether `bands` (ascending or not) are four or more consecutive 1/1-octave centres (base
    /// 10, IEC 61260-1 Annex E: 1, 2, 4, 8, 16, 31.5, 63, 125, 250 Hz, every third band) and
    /// nothing else: octave-band levels, which read as third-octave levels would lose two bands
    /// in three and the energy of each octave would sit in one third of it.
    pub fn are_octave_centres(bands: &[Band]) -> bool {
        let mut indices: Vec<i32> = bands.iter().map(|b| b.index()).collect();
        indices.sort_unstable();
        indices.len() >= 4
            && indices.iter().all(|n| n % 3 == 0)
            && indices.windows(2).all(|w| w[1] - w[0] == 3)
    }

    /// Whether `frequencies_hz`, none of them a served band, are three or more band centres of
    /// 1–315 Hz written in kHz (0.001–0.315): a spectrum whose unit is wrong, not one whose
    /// bands each are.
    pub fn are_khz_of_served_bands(frequencies_hz: &[f64]) -> bool {
        frequencies_hz.len() >= 3
            && frequencies_hz
                .iter()
                .all(|&f| Band::from_frequency(f).is_err() && Band::from_frequency(f * 1e3).is_ok())
    }

    /// Base-10 band index n (IEC 61260-1 Eq. 2): 0 for 1 Hz.
    pub fn index(self) -> i32 {
        i32::from(self.0) + FIRST_INDEX
    }

    /// Position of the band in dense per-band arrays.
    pub fn position(self) -> usize {
        usize::from(self.0)
    }

    /// Exact mid-band frequency 10^(n/10) Hz, at which all weightings are evaluated.
    pub fn centre_hz(self) -> f64 {
        10f64.powf(f64::from(self.index()) / 10.0)
    }

    /// Nominal label (IEC 61260-1 Annex E).
    pub fn nominal_hz(self) -> f64 {
        NOMINAL_LABELS_HZ[self.position()]
    }

    /// Lower band edge f_m · 10^(−1/20).
    pub fn lower_edge_hz(self) -> f64 {
        self.centre_hz() * 10f64.powf(-1.0 / 20.0)
    }

    /// Upper band edge f_m · 10^(+1/20).
    pub fn upper_edge_hz(self) -> f64 {
        self.centre_hz() * 10f64.powf(1.0 / 20.0)
    }

    /// Bands from `low` to `high` inclusive.
    pub fn range(low: Band, high: Band) -> impl Iterator<Item = Band> {
        (low.0..=high.0).map(Band)
    }
}

impl fmt::Display for Band {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} Hz", self.nominal_hz())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn service_range_is_1_to_315_hz_in_26_bands() {
        assert_eq!(Band::all().len(), 26);
        assert_eq!(Band::all().next().unwrap().centre_hz(), 1.0);
        let last = Band::all().next_back().unwrap();
        assert!((last.centre_hz() - 316.227_766).abs() < 1e-5);
        assert_eq!(last.nominal_hz(), 315.0);
    }

    #[test]
    fn nominal_labels_and_exact_centres_name_the_same_band() {
        for band in Band::all() {
            assert_eq!(Band::from_frequency(band.nominal_hz()), Ok(band));
            assert_eq!(Band::from_frequency(band.centre_hz()), Ok(band));
            // Nominal labels round the exact centres (IEC 61260-1 Annex E): within 2 %.
            let relative = (band.nominal_hz() - band.centre_hz()).abs() / band.centre_hz();
            assert!(relative < 0.02, "{band}: {relative}");
        }
    }

    #[test]
    fn edges_are_a_third_octave_apart_and_touch_their_neighbours() {
        for (low, high) in Band::all().zip(Band::all().skip(1)) {
            assert!((low.upper_edge_hz() - high.lower_edge_hz()).abs() < 1e-12 * high.centre_hz());
        }
        let b = Band::from_frequency(10.0).unwrap();
        assert!((b.upper_edge_hz() / b.lower_edge_hz() - 10f64.powf(0.1)).abs() < 1e-12);
    }

    #[test]
    fn frequencies_between_bands_are_refused_not_snapped() {
        assert!(matches!(
            Band::from_frequency(11.0),
            Err(BandError::NotABandCentre { .. })
        ));
        assert!(matches!(
            Band::from_frequency(0.8),
            Err(BandError::OutOfRange { .. })
        ));
        assert!(matches!(
            Band::from_frequency(400.0),
            Err(BandError::OutOfRange { .. })
        ));
        assert!(matches!(
            Band::from_frequency(-1.0),
            Err(BandError::NotPositive(_))
        ));
        assert!(matches!(
            Band::from_frequency(f64::NAN),
            Err(BandError::NotPositive(_))
        ));
    }

    /// The octave centres of IEC 61260-1 Annex E are every third band from 1 Hz; four or more
    /// of them in a row are octave data, fewer (or any third-octave band among them) are not.
    #[test]
    fn consecutive_octave_centres_are_recognised() {
        let bands = |hz: &[f64]| -> Vec<Band> {
            hz.iter()
                .map(|&f| Band::from_frequency(f).unwrap())
                .collect()
        };
        assert!(Band::are_octave_centres(&bands(&[
            1.0, 2.0, 4.0, 8.0, 16.0, 31.5, 63.0
        ])));
        assert!(Band::are_octave_centres(&bands(&[
            250.0, 125.0, 63.0, 31.5
        ])));
        assert!(!Band::are_octave_centres(&bands(&[8.0, 16.0, 31.5])));
        assert!(!Band::are_octave_centres(&bands(&[
            8.0, 16.0, 31.5, 40.0, 63.0
        ])));
        assert!(!Band::are_octave_centres(&bands(&[8.0, 16.0, 63.0, 125.0])));
        assert!(!Band::are_octave_centres(&bands(&[10.0, 12.5, 16.0, 20.0])));
    }

    /// A third-octave spectrum of 1–315 Hz whose frequencies were written in kHz is one wrong
    /// unit; a few bands outside the range among served ones, or analyser bands above 315 Hz,
    /// are not.
    #[test]
    fn a_spectrum_in_khz_is_told_from_bands_outside_the_range() {
        let khz: Vec<f64> = Band::all().map(|b| b.nominal_hz() / 1e3).collect();
        assert!(Band::are_khz_of_served_bands(&khz));
        assert!(!Band::are_khz_of_served_bands(&khz[..2]));
        assert!(!Band::are_khz_of_served_bands(&[0.001, 0.00125, 10.0]));
        assert!(!Band::are_khz_of_served_bands(&[400.0, 500.0, 630.0]));
        // 0.8 Hz × 1000 = 800 Hz is outside the range as well.
        assert!(!Band::are_khz_of_served_bands(&[0.8, 0.001, 0.00125]));
    }
}
