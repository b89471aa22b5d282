//! Force density L_F = L_v − TM_L (paper Eq. 1, method §4), with the references handled
//! explicitly, and the mean over several measurements of one vehicle.

use super::bands::{BAND_COUNT, Band};
use super::level::{arithmetic_mean, energetic_mean};
use super::reference::{ForceDensity, LineTransferMobility, Quantity, Velocity};
use super::spectrum::BandSpectrum;

/// dB to add to L_v − TM_L (each re its canonical reference) for L_F re 1 N/√m:
/// 20·lg(v₀ / (TM₀·F₀)) = 20·lg(5e-8) = −146.0206 dB (method §2, "the reference trap").
pub fn reference_offset_db() -> f64 {
    let v0 = Velocity::canonical_reference().amplitude_si;
    let tm0 = LineTransferMobility::canonical_reference().amplitude_si;
    let f0 = ForceDensity::canonical_reference().amplitude_si;
    20.0 * (v0 / (tm0 * f0)).log10()
}

/// The force density of one measurement, over the bands both spectra share, and the bands only
/// one of them has.
#[derive(Clone, Debug, PartialEq)]
pub struct MeasuredForceDensity {
    pub force_density: BandSpectrum<ForceDensity>,
    /// Bands of the velocity level without transfer mobility.
    pub velocity_only: Vec<Band>,
    /// Bands of the transfer mobility without velocity level.
    pub transfer_mobility_only: Vec<Band>,
}

/// L_F(k) = L_v(k) − TM_L(k) for the bands both spectra have (paper Eq. 1).
pub fn force_density(
    velocity: &BandSpectrum<Velocity>,
    transfer_mobility: &BandSpectrum<LineTransferMobility>,
) -> MeasuredForceDensity {
    let offset = reference_offset_db();
    let force_density = BandSpectrum::from_canonical(velocity.iter().filter_map(|(band, lv)| {
        transfer_mobility
            .get(band)
            .map(|tm| (band, lv - tm + offset))
    }));
    MeasuredForceDensity {
        force_density,
        velocity_only: velocity
            .bands()
            .filter(|&b| !transfer_mobility.contains(b))
            .collect(),
        transfer_mobility_only: transfer_mobility
            .bands()
            .filter(|&b| !velocity.contains(b))
            .collect(),
    }
}

/// How several force density spectra of one vehicle are averaged per band (method §4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum MeanKind {
    /// Arithmetic mean of the dB values: common practice, the default.
    #[default]
    Arithmetic,
    /// 10·lg of the mean of the powers.
    Energetic,
}

/// The per-band mean of several spectra over the bands all of them have, and the bands some lack.
pub fn mean_force_density(
    spectra: &[BandSpectrum<ForceDensity>],
    kind: MeanKind,
) -> (BandSpectrum<ForceDensity>, Vec<Band>) {
    let Some(first) = spectra.first() else {
        return (BandSpectrum::default(), Vec::new());
    };
    // One pass to count in how many spectra each band appears: linear in the input size.
    let mut occurrences = [0usize; BAND_COUNT];
    for spectrum in spectra {
        for band in spectrum.bands() {
            occurrences[band.position()] += 1;
        }
    }
    let in_all = |band: Band| occurrences[band.position()] == spectra.len();
    let partial: Vec<Band> = Band::all()
        .filter(|&b| (1..spectra.len()).contains(&occurrences[b.position()]))
        .collect();
    let mean = BandSpectrum::from_canonical(first.bands().filter(|&b| in_all(b)).map(|band| {
        let levels = spectra
            .iter()
            .map(move |s| s.get(band).expect("band in all"));
        let mean = match kind {
            MeanKind::Arithmetic => arithmetic_mean(levels),
            MeanKind::Energetic => energetic_mean(levels),
        };
        (band, mean.expect("at least one spectrum"))
    }));
    (mean, partial)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn band(f: f64) -> Band {
        Band::from_frequency(f).unwrap()
    }

    #[test]
    fn reference_offset_is_minus_146_0206_db() {
        assert!((reference_offset_db() + 146.0206).abs() < 1e-4);
    }

    #[test]
    fn force_density_is_velocity_minus_mobility_over_shared_bands() {
        let lv = BandSpectrum::<Velocity>::from_canonical([(band(10.0), 80.0), (band(12.5), 82.0)]);
        let tm = BandSpectrum::<LineTransferMobility>::from_canonical([
            (band(12.5), -140.0),
            (band(16.0), -139.0),
        ]);
        let measured = force_density(&lv, &tm);
        assert_eq!(measured.force_density.len(), 1);
        let lf = measured.force_density.get(band(12.5)).unwrap();
        assert!((lf - (82.0 + 140.0 - 146.0206)).abs() < 1e-4);
        assert_eq!(measured.velocity_only, vec![band(10.0)]);
        assert_eq!(measured.transfer_mobility_only, vec![band(16.0)]);
    }

    #[test]
    fn means_keep_only_bands_present_in_every_measurement() {
        let a =
            BandSpectrum::<ForceDensity>::from_canonical([(band(10.0), 60.0), (band(12.5), 70.0)]);
        let b = BandSpectrum::<ForceDensity>::from_canonical([(band(10.0), 70.0)]);
        let (arith, partial) = mean_force_density(&[a.clone(), b.clone()], MeanKind::Arithmetic);
        assert_eq!(arith.get(band(10.0)), Some(65.0));
        assert_eq!(arith.get(band(12.5)), None);
        assert_eq!(partial, vec![band(12.5)]);
        let (energetic, _) = mean_force_density(&[a, b], MeanKind::Energetic);
        // 10·lg((10^6 + 10^7)/2) = 67.404 dB
        assert!((energetic.get(band(10.0)).unwrap() - 67.4036).abs() < 1e-4);
    }
}
