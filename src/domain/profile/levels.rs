//! The levels a force density gives in the building of a profile (paper §7): per band, floor
//! velocity L_v = L_F + TM_L + 146.0206 + C_b^vib (re 5e-8 m/s) and room sound pressure
//! L_p = L_v + C_b4 (re 2e-5 Pa), unweighted. Their weighted sums over the profile's ranges are
//! the TVIs of that profile: Eqs. 2–4 are the nominal special case.

use super::{ProfileBand, WeightingProfile};
use crate::domain::reference::{
    ForceDensity, LineTransferMobility, Quantity, SoundPressure, Velocity, VibrationWeighting,
};
use crate::domain::spectrum::BandSpectrum;

/// Unweighted levels in a building, per band.
#[derive(Clone, Debug, PartialEq)]
pub struct BuildingLevels {
    /// Floor velocity, dB re 5e-8 m/s.
    pub floor_velocity: BandSpectrum<Velocity>,
    /// Room sound pressure, dB re 2e-5 Pa.
    pub room_noise: BandSpectrum<SoundPressure>,
    /// Floor velocity plus the profile's W_m over its vibration range (1–80 Hz), dB(W_m) re
    /// 5e-8 m/s: the spectrum whose energetic sum is the overall vibration level (paper Fig. 4a).
    pub weighted_floor_velocity: BandSpectrum<Velocity>,
    /// Room sound pressure plus A over the noise range, dB(A) re 2e-5 Pa (paper Fig. 4b).
    pub weighted_room_noise: BandSpectrum<SoundPressure>,
}

/// TM_L re 1 (m/s)/(N/√m) plus L_F re 1 N/√m re-expressed re 5e-8 m/s: the +146.0206 dB of
/// paper Eqs. 3 and 4.
pub fn reference_change_db() -> f64 {
    LineTransferMobility::canonical_reference()
        .offset_to_db(VibrationWeighting::canonical_reference())
}

/// The floor velocity and room noise over the bands of `force_density` the profile has.
pub fn building_levels(
    force_density: &BandSpectrum<ForceDensity>,
    profile: &WeightingProfile,
) -> BuildingLevels {
    let offset = reference_change_db();
    let floor = |b: &ProfileBand| {
        let l_f = force_density.get(b.band)?;
        // The same sum, in the same order, as W_F,1 without W_m (builder::assemble).
        Some((
            b.band,
            l_f + (b.line_transfer_mobility_db + offset + b.floor_coupling_db),
        ))
    };
    let bands: Vec<(&ProfileBand, f64, f64)> = profile
        .bands
        .iter()
        .filter_map(|b| floor(b).map(|(_, l_v)| (b, l_v, l_v + b.room_radiation_db)))
        .collect();
    BuildingLevels {
        floor_velocity: BandSpectrum::from_canonical(bands.iter().map(|&(b, v, _)| (b.band, v))),
        room_noise: BandSpectrum::from_canonical(bands.iter().map(|&(b, _, p)| (b.band, p))),
        weighted_floor_velocity: BandSpectrum::from_canonical(
            bands
                .iter()
                .filter(|(b, _, _)| b.vibration_weighting_db.is_some())
                .map(|&(b, v, _)| (b.band, v + b.wm_db)),
        ),
        weighted_room_noise: BandSpectrum::from_canonical(
            bands
                .iter()
                .filter(|(b, _, _)| b.noise_weighting_db.is_some())
                .map(|&(b, _, p)| (b.band, p + b.a_weighting_db)),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::bands::Band;
    use crate::domain::indicator::track_independent_vehicle_indicator;
    use crate::domain::level::energetic_sum;
    use crate::domain::profile::nominal_v1;
    use crate::domain::weighting::{a_weighting_db, wm};

    #[test]
    fn weighted_sums_of_the_building_levels_are_the_profiles_tvis() {
        // Paper Eqs. 2–4: TVI_1 = 10·lg Σ 10^((L_v,floor + W_m)/10), TVI_2 likewise with C_b4 + A.
        let profile = nominal_v1();
        let force_density = BandSpectrum::<ForceDensity>::from_canonical(
            profile
                .bands
                .iter()
                .enumerate()
                .map(|(i, b)| (b.band, 40.0 + (i % 7) as f64)),
        );
        let levels = building_levels(&force_density, &profile);
        let vibration_bands: Vec<Band> = profile.weighting.vibration.bands().collect();
        let vibration = energetic_sum(
            vibration_bands
                .iter()
                .map(|&b| levels.floor_velocity.get(b).unwrap() + wm::velocity_db(b.centre_hz())),
        )
        .unwrap();
        let noise = energetic_sum(
            levels
                .room_noise
                .iter()
                .map(|(b, l)| l + a_weighting_db(b.centre_hz())),
        )
        .unwrap();
        let tvi_1 = track_independent_vehicle_indicator(
            &force_density,
            &profile.weighting.vibration,
            &vibration_bands,
        )
        .unwrap();
        let noise_bands: Vec<Band> = profile.weighting.noise.bands().collect();
        let tvi_2 = track_independent_vehicle_indicator(
            &force_density,
            &profile.weighting.noise,
            &noise_bands,
        )
        .unwrap();
        assert!((vibration - tvi_1).abs() < 1e-9, "{vibration} vs {tvi_1}");
        assert!((noise - tvi_2).abs() < 1e-9, "{noise} vs {tvi_2}");
        // The weighted spectra are the terms of those sums.
        let weighted_vibration =
            energetic_sum(levels.weighted_floor_velocity.iter().map(|(_, l)| l)).unwrap();
        let weighted_noise =
            energetic_sum(levels.weighted_room_noise.iter().map(|(_, l)| l)).unwrap();
        assert!((weighted_vibration - tvi_1).abs() < 1e-9);
        assert!((weighted_noise - tvi_2).abs() < 1e-9);
    }

    #[test]
    fn room_noise_is_floor_velocity_plus_the_radiation_term() {
        let profile = nominal_v1();
        let force_density = BandSpectrum::<ForceDensity>::from_canonical(
            profile.bands.iter().map(|b| (b.band, 50.0)),
        );
        let levels = building_levels(&force_density, &profile);
        for ((_, v), (_, p)) in levels.floor_velocity.iter().zip(levels.room_noise.iter()) {
            assert!((p - v - 0.883).abs() < 5e-4);
        }
    }
}
