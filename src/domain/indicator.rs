//! The track-independent vehicle indicators (paper Eq. 2, method §5):
//! TVI_i = 10·lg Σ_k 10^((L_F(k) + W_F,i(k))/10) over the bands of W_F,i.

use super::bands::Band;
use super::level::energetic_sum;
use super::reference::{ForceDensity, Quantity};
use super::spectrum::BandSpectrum;

/// The two indicators.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Indicator {
    /// TVI_1: W_m-weighted floor vibration, dB re 5e-8 m/s.
    Vibration,
    /// TVI_2: A-weighted room noise, dB(A) re 2e-5 Pa.
    Noise,
}

impl Indicator {
    pub const BOTH: [Indicator; 2] = [Indicator::Vibration, Indicator::Noise];

    pub fn name(self) -> &'static str {
        match self {
            Indicator::Vibration => "vibration",
            Indicator::Noise => "noise",
        }
    }
}

/// A value for each indicator.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct PerIndicator<T> {
    pub vibration: T,
    pub noise: T,
}

impl<T> PerIndicator<T> {
    pub fn get(&self, indicator: Indicator) -> &T {
        match indicator {
            Indicator::Vibration => &self.vibration,
            Indicator::Noise => &self.noise,
        }
    }

    pub fn from_fn(mut f: impl FnMut(Indicator) -> T) -> Self {
        Self {
            vibration: f(Indicator::Vibration),
            noise: f(Indicator::Noise),
        }
    }

    pub fn map<U>(&self, mut f: impl FnMut(Indicator, &T) -> U) -> PerIndicator<U> {
        PerIndicator {
            vibration: f(Indicator::Vibration, &self.vibration),
            noise: f(Indicator::Noise, &self.noise),
        }
    }
}

/// TVI over `bands` (each present in both spectra), in dB re the reference the weighting's
/// quantity implies (the weighting's reference times 1 N/√m). `None` when no band is given.
pub fn track_independent_vehicle_indicator<W: Quantity>(
    force_density: &BandSpectrum<ForceDensity>,
    weighting: &BandSpectrum<W>,
    bands: &[Band],
) -> Option<f64> {
    let weighted = bands.iter().map(|&band| {
        force_density.get(band).expect("band of the force density")
            + weighting.get(band).expect("band of the weighting")
    });
    energetic_sum(weighted)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::level::DOUBLING_DB;
    use crate::domain::reference::VibrationWeighting;
    use proptest::prelude::*;

    fn bands(n: usize) -> Vec<Band> {
        Band::all().take(n).collect()
    }

    fn spectrum<Q: Quantity>(levels: &[f64]) -> BandSpectrum<Q> {
        BandSpectrum::from_canonical(Band::all().zip(levels.iter().copied()))
    }

    #[test]
    fn one_band_gives_force_density_plus_weighting() {
        let lf = spectrum::<ForceDensity>(&[60.0]);
        let w = spectrum::<VibrationWeighting>(&[-8.5]);
        let tvi = track_independent_vehicle_indicator(&lf, &w, &bands(1)).unwrap();
        assert!((tvi - 51.5).abs() < 1e-12);
    }

    #[test]
    fn two_equal_weighted_bands_add_3_01_db() {
        let lf = spectrum::<ForceDensity>(&[60.0, 50.0]);
        let w = spectrum::<VibrationWeighting>(&[0.0, 10.0]);
        let tvi = track_independent_vehicle_indicator(&lf, &w, &bands(2)).unwrap();
        assert!((tvi - 60.0 - DOUBLING_DB).abs() < 1e-12);
    }

    #[test]
    fn bands_outside_the_given_range_do_not_enter() {
        let lf = spectrum::<ForceDensity>(&[60.0, 200.0]);
        let w = spectrum::<VibrationWeighting>(&[0.0, 0.0]);
        let tvi = track_independent_vehicle_indicator(&lf, &w, &bands(1)).unwrap();
        assert_eq!(tvi, 60.0);
        assert_eq!(track_independent_vehicle_indicator(&lf, &w, &[]), None);
    }

    fn levels() -> impl Strategy<Value = Vec<f64>> {
        prop::collection::vec(-100.0f64..150.0, 1..26)
    }

    proptest! {
        // Shifting every L_F by Δ shifts the TVI by Δ.
        #[test]
        fn shifting_the_force_density_shifts_the_indicator(ls in levels(), shift in -50.0f64..50.0) {
            let w: Vec<f64> = ls.iter().enumerate().map(|(i, _)| i as f64 - 10.0).collect();
            let b = bands(ls.len());
            let shifted: Vec<f64> = ls.iter().map(|l| l + shift).collect();
            let base = track_independent_vehicle_indicator(&spectrum::<ForceDensity>(&ls), &spectrum::<VibrationWeighting>(&w), &b).unwrap();
            let moved = track_independent_vehicle_indicator(&spectrum::<ForceDensity>(&shifted), &spectrum::<VibrationWeighting>(&w), &b).unwrap();
            prop_assert!((moved - base - shift).abs() < 1e-9);
        }

        // ΔTVI between two vehicles does not depend on a common offset of W_F.
        #[test]
        fn difference_is_independent_of_a_common_weighting_offset(
            a in levels(), offset in -80.0f64..80.0, spread in 0.0f64..10.0
        ) {
            let b_levels: Vec<f64> = a.iter().enumerate().map(|(i, l)| l + spread * (i % 3) as f64).collect();
            let w: Vec<f64> = a.iter().enumerate().map(|(i, _)| -(i as f64)).collect();
            let w_off: Vec<f64> = w.iter().map(|x| x + offset).collect();
            let b = bands(a.len());
            let tvi = |l: &[f64], w: &[f64]| track_independent_vehicle_indicator(&spectrum::<ForceDensity>(l), &spectrum::<VibrationWeighting>(w), &b).unwrap();
            let delta = tvi(&b_levels, &w) - tvi(&a, &w);
            let delta_off = tvi(&b_levels, &w_off) - tvi(&a, &w_off);
            prop_assert!((delta - delta_off).abs() < 1e-9);
        }
    }
}
