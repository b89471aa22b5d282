//! Assessment of levels in buildings against the criteria users are asked about: the FTA's
//! ground-borne vibration and noise impact criteria, and DIN 4150-2's KB values.

pub mod din_4150_2;
pub mod fta;

use super::bands::Band;
use super::level::energetic_sum;
use super::reference::Velocity;
use super::spectrum::BandSpectrum;

/// One comparison of a level with a limit.
#[derive(Clone, Debug, PartialEq)]
pub struct CriterionCheck {
    /// What is compared, e.g. "FTA category 2 (residential), frequent events: vibration".
    pub criterion: String,
    /// The quantity, e.g. "L_v", "KB_Fmax".
    pub quantity: &'static str,
    pub unit: &'static str,
    pub level: f64,
    pub limit: f64,
    /// `level > limit`.
    pub exceeded: bool,
}

impl CriterionCheck {
    fn new(
        criterion: String,
        quantity: &'static str,
        unit: &'static str,
        level: f64,
        limit: f64,
    ) -> Self {
        Self {
            criterion,
            quantity,
            unit,
            level,
            limit,
            exceeded: level > limit,
        }
    }
}

/// 10·lg Σ 10^((L + W(f))/10) over the bands of `spectrum` from `low_hz` to `high_hz`.
fn weighted_overall(
    spectrum: &BandSpectrum<Velocity>,
    (low_hz, high_hz): (f64, f64),
    weighting_db: impl Fn(f64) -> f64,
) -> Option<f64> {
    let low = Band::from_frequency(low_hz).expect("a band");
    let high = Band::from_frequency(high_hz).expect("a band");
    let levels: Vec<f64> = spectrum
        .iter()
        .filter(|(b, _)| *b >= low && *b <= high)
        .map(|(b, l)| l + weighting_db(b.centre_hz()))
        .collect();
    energetic_sum(levels)
}
