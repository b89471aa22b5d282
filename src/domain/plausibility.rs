//! Plausible ranges of what engineers measure, in the canonical references of method §2: a
//! spectrum outside them is almost always a unit, a reference or a sign given wrong, which the
//! method would otherwise rank without a word (a TM_L given with the opposite sign answered
//! TVI_1 −282.9 dB, class `reference`; velocities in m/s answered 8.1 dB).
//!
//! The ranges are wide on purpose: they hold every site and vehicle the service models and
//! the measurements its sources report, and refuse only what no railway gives.

use crate::domain::bands::Band;
use crate::domain::reference::{ForceDensity, LineTransferMobility, Quantity, Velocity};
use crate::domain::spectrum::BandSpectrum;

/// A quantity's plausible band levels, dB re its canonical reference.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlausibleRange {
    /// No band lies below this.
    pub lowest_db: f64,
    /// No band lies above this.
    pub highest_db: f64,
    /// The largest band of a spectrum reaches at least this (a spectrum of linear amplitudes
    /// read as dB lies far below it).
    pub largest_at_least_db: Option<f64>,
    /// What the range rests on, for the documentation and the messages.
    pub source: &'static str,
}

/// A quantity with a plausible range.
pub trait Plausible: Quantity {
    const RANGE: PlausibleRange;
    /// The likely cause of a band above the range.
    const ABOVE: &'static str;
    /// The likely cause of a band below it.
    const BELOW: &'static str;
}

impl Plausible for Velocity {
    // 150 dB re 5e-8 m/s is 1.6 m/s; −40 dB is 5e-10 m/s, below a geophone's self-noise.
    const RANGE: PlausibleRange = PlausibleRange {
        lowest_db: -40.0,
        highest_db: 150.0,
        largest_at_least_db: Some(10.0),
        source: "the service's own answers: the intercity train at 16 m on soft pads 22.3–68.0 dB \
                 re 5e-8 m/s over 1–250 Hz (openapi/examples/force-density-soft-pads.json); \
                 150 dB is 1.6 m/s, −40 dB 5e-10 m/s, below a geophone's self-noise; a \
                 passage's largest band far above 10 dB (1.6e-7 m/s)",
    };
    const ABOVE: &'static str =
        "above 1.6 m/s: is the reference 1e-9 m/s (`reference`), or is it a level in another unit?";
    const BELOW: &'static str =
        "below 5e-10 m/s, under any transducer's noise: is the sign of the level wrong?";
}

impl Plausible for LineTransferMobility {
    const RANGE: PlausibleRange = PlausibleRange {
        lowest_db: -230.0,
        highest_db: -60.0,
        largest_at_least_db: None,
        source: "the service's own answers: −192.0 to −130.9 dB re 1 (m/s)/(N/m^0.5) at 8–64 m over \
                 1–250 Hz on the paper's tracks and soils (openapi/examples/predict-*.json, \
                 line-*.json, levels.json); a passive ground never gives −60 dB",
    };
    const ABOVE: &'static str = "no ground moves that much under a force density: is the transfer \
                                 mobility given with the opposite sign, or re 5e-8 m/s?";
    const BELOW: &'static str = "below any hammer test's noise floor: is the reference wrong?";
}

impl Plausible for ForceDensity {
    const RANGE: PlausibleRange = PlausibleRange {
        lowest_db: -20.0,
        highest_db: 160.0,
        largest_at_least_db: Some(10.0),
        source: "the service's own answers: the intercity model 36.6–62.0 dB re 1 N/m^0.5 over \
                 1–250 Hz (openapi/examples/force-density-*.json); a linear value of 1 kN/m^0.5 \
                 would read 1000 dB",
    };
    const ABOVE: &'static str =
        "no train excites the ground with that force: is it a linear value in N/m^0.5, not dB?";
    const BELOW: &'static str = "below any train's force density: is the sign of the level wrong?";
}

/// What is implausible about a spectrum.
#[derive(Clone, Debug, PartialEq)]
pub enum Implausible {
    /// Its largest band lies below the range's floor for a largest band: linear values read
    /// as dB.
    LooksLinear { largest_db: f64 },
    /// Bands above the range, with their levels.
    Above { bands: Vec<(Band, f64)> },
    /// Bands below it.
    Below { bands: Vec<(Band, f64)> },
}

/// The implausibilities of `spectrum` (levels re its canonical reference), none when plausible.
pub fn check<Q: Plausible>(spectrum: &BandSpectrum<Q>) -> Vec<Implausible> {
    let range = Q::RANGE;
    // Read in place: a plausible spectrum (nearly every one) costs no allocation.
    let levels = spectrum.iter();
    let mut found = Vec::new();
    let largest = levels
        .clone()
        .map(|l| l.1)
        .fold(f64::NEG_INFINITY, f64::max);
    if let Some(floor) = range.largest_at_least_db
        && largest < floor
        && levels.clone().all(|l| l.1 >= 0.0)
    {
        // Linear amplitudes: every value small and positive; band checks would only repeat it.
        found.push(Implausible::LooksLinear {
            largest_db: largest,
        });
        return found;
    }
    if levels.clone().any(|l| l.1 > range.highest_db) {
        let bands = levels.clone().filter(|l| l.1 > range.highest_db).collect();
        found.push(Implausible::Above { bands });
    }
    if levels.clone().any(|l| l.1 < range.lowest_db) {
        let bands = levels.filter(|l| l.1 < range.lowest_db).collect();
        found.push(Implausible::Below { bands });
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spectrum<Q: Quantity>(levels: &[f64]) -> BandSpectrum<Q> {
        BandSpectrum::from_canonical(
            Band::all()
                .filter(|b| b.nominal_hz() >= 8.0)
                .zip(levels.iter().copied()),
        )
    }

    /// The three silent wrong answers that were ranked without a word are each refused: a TM_L with the opposite sign,
    /// velocities in m/s, a force density of 400 dB; the service's own nominal spectra pass.
    #[test]
    fn what_no_railway_gives_is_implausible_and_real_spectra_are_not() {
        let flipped = spectrum::<LineTransferMobility>(&[134.0, 150.0, 168.0]);
        assert!(matches!(&check(&flipped)[..], [Implausible::Above { bands }] if bands.len() == 3));
        let linear = spectrum::<Velocity>(&[9e-6, 4e-5, 2.34e-4]);
        assert!(matches!(
            &check(&linear)[..],
            [Implausible::LooksLinear { .. }]
        ));
        let huge = spectrum::<ForceDensity>(&[60.0, 400.0, 70.0]);
        assert!(matches!(&check(&huge)[..], [Implausible::Above { bands }] if bands[0].1 == 400.0));
        // docs/ground-model.md: TM_L at 16 m −130 to −150 dB; L_v 40–100 dB; L_F 40–100 dB.
        assert!(check(&spectrum::<LineTransferMobility>(&[-130.0, -140.0, -150.0])).is_empty());
        assert!(check(&spectrum::<Velocity>(&[40.0, 70.0, 100.0])).is_empty());
        assert!(check(&spectrum::<ForceDensity>(&[40.0, 70.0, 100.0])).is_empty());
        // A quiet band beside loud ones is plausible: only the largest band must be loud.
        assert!(check(&spectrum::<Velocity>(&[-5.0, 60.0])).is_empty());
    }
}
