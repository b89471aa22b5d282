//! Profile `nominal` version 1 (method §6): soil-only line transfer mobility of the paper's medium
//! soil at 16 m, the ground floor of a large building, W_m and A-weighting.

use std::time::Instant;

use super::{ProfileBand, Provenance, WeightingProfile, WeightingSet};
use crate::domain::bands::Band;
use crate::domain::building::{ground_floor_coupling_db, room_radiation_db};
use crate::domain::ground::{
    HalfSpace, LambDiscretisation, LineLength, SurfaceGreen, line_transfer_mobility,
};
use crate::domain::reference::{LineTransferMobility, Quantity, VibrationWeighting};
use crate::domain::spectrum::BandSpectrum;
use crate::domain::weighting::{a_weighting_db, wm};

/// Receiver distance of the nominal situation (paper §3: x_rec = 16 m).
pub const NOMINAL_DISTANCE_M: f64 = 16.0;

/// Highest band of W_F,1 (paper §3: 1–80 Hz).
const VIBRATION_TOP_HZ: f64 = 80.0;
/// Highest band of W_F,2 (method §5: 1–250 Hz in the nominal profile).
const NOISE_TOP_HZ: f64 = 250.0;

/// TM_L of the nominal soil at 16 m for each band, in dB re 1 (m/s)/(N/√m), computed at the exact
/// centre frequencies; bands are shared out over the machine's cores.
pub fn nominal_soil_line_transfer_mobility(bands: &[Band]) -> BandSpectrum<LineTransferMobility> {
    let soil = HalfSpace::medium_soil();
    let workers = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(bands.len().max(1));
    let levels: Vec<(Band, f64)> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..workers)
            .map(|worker| {
                scope.spawn(move || {
                    bands
                        .iter()
                        .skip(worker)
                        .step_by(workers)
                        .map(|&band| {
                            let green = SurfaceGreen::new(
                                &soil,
                                band.centre_hz(),
                                LambDiscretisation::default(),
                            );
                            let mobility = line_transfer_mobility(
                                &green,
                                NOMINAL_DISTANCE_M,
                                LineLength::Infinite,
                            );
                            (band, 20.0 * mobility.log10())
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("ground model does not panic"))
            .collect()
    });
    BandSpectrum::from_canonical(levels)
}

/// Computes profile `nominal` v1 from first principles. Takes a fraction of a second; the service
/// does it once at start-up.
pub fn nominal_v1() -> WeightingProfile {
    let started = Instant::now();
    let top = Band::from_frequency(NOISE_TOP_HZ).expect("band");
    let vibration_top = Band::from_frequency(VIBRATION_TOP_HZ).expect("band");
    let bands: Vec<Band> = Band::all().filter(|&b| b <= top).collect();
    let tm_l = nominal_soil_line_transfer_mobility(&bands);
    // TM_L re 1 (m/s)/(N/√m) re-expressed re 5e-8: the +146.0206 dB of paper Eqs. 3 and 4.
    let reference_change_db = LineTransferMobility::canonical_reference()
        .offset_to_db(VibrationWeighting::canonical_reference());
    let radiation = room_radiation_db();

    let profile_bands: Vec<ProfileBand> = bands
        .iter()
        .map(|&band| {
            let f = band.centre_hz();
            let tm = tm_l.get(band).expect("computed for every band");
            let (coupling, coupling_source) = ground_floor_coupling_db(band);
            let wm_db = wm::velocity_db(f);
            let a_db = a_weighting_db(f);
            let common = tm + reference_change_db + coupling;
            ProfileBand {
                band,
                line_transfer_mobility_db: tm,
                floor_coupling_db: coupling,
                floor_coupling_source: coupling_source,
                room_radiation_db: radiation,
                wm_db,
                a_weighting_db: a_db,
                vibration_weighting_db: (band <= vibration_top).then_some(common + wm_db),
                noise_weighting_db: Some(common + radiation + a_db),
            }
        })
        .collect();

    let weighting = WeightingSet {
        vibration: BandSpectrum::from_canonical(
            profile_bands
                .iter()
                .filter_map(|b| Some((b.band, b.vibration_weighting_db?))),
        ),
        noise: BandSpectrum::from_canonical(
            profile_bands
                .iter()
                .filter_map(|b| Some((b.band, b.noise_weighting_db?))),
        ),
    };

    WeightingProfile {
        id: "nominal",
        version: 1,
        description: "Nominal situation of the SILVARSTAR TVI (Ntotsios et al.): medium soil \
            (S 200 m/s, P 400 m/s, 1800 kg/m³, damping ratio 0.025), receiver at 16 m, ground floor \
            of a large building, W_m (ISO 2631-2) for vibration and A-weighting for noise.",
        limitations: "Version 1 leaves the track out: TM_L is that of the bare soil (vertical point \
            loads on a homogeneous half-space, incoherent infinite line), not of the ballasted \
            track of the paper, whose database values are not public. Absolute TVIs therefore \
            differ from the paper's; differences between vehicles are what the method relies on. \
            C_b^vib is held constant below 4 Hz and above 80 Hz.",
        distance_m: NOMINAL_DISTANCE_M,
        line_length: LineLength::Infinite,
        bands: profile_bands,
        provenance: vec![
            Provenance {
                component: "TM_L",
                unit: "dB re 1 (m/s)/(N/m^0.5)",
                source: "Computed by this service: Lamb's problem for a vertical harmonic point load on a \
                    homogeneous visco-elastic half-space (Hankel transform, complex wave speeds \
                    c·√(1+2iβ)), medium soil of the paper §4, incoherent infinite line source, \
                    receiver at 16 m, exact band centres (method §6.3)."
                    .into(),
            },
            Provenance {
                component: "C_b^vib",
                unit: "dB",
                source: "E DIN 45672-3:2023-02 Table A.4, ground floor without basement, mean over \
                    the measured buildings, 4–80 Hz; 4 Hz value held below, 80 Hz value held above \
                    (assumption of this profile)."
                    .into(),
            },
            Provenance {
                component: "C_b4",
                unit: "dB (re 5e-8 m/s to re 2e-5 Pa)",
                source: format!(
                    "FTA Transit Noise and Vibration Impact Assessment Manual (2018) §6.5, radiation \
                     adjustment K_rad = −5 dB for levels in VdB; in the references of this service \
                     20·lg(5e-8/2.54e-8) − 5 = {radiation:.4} dB, flat."
                ),
            },
            Provenance {
                component: "W_m",
                unit: "dB",
                source: "ISO 2631-2:2003 Annex A, filter of ISO 8041-1:2017 Table 3, applied to \
                    velocity (|W_m,acc|·f/f3), at exact band centres."
                    .into(),
            },
            Provenance {
                component: "W_A",
                unit: "dB",
                source: "IEC 61672-1:2013 Annex E, Eq. E.6, at exact band centres.".into(),
            },
            Provenance {
                component: "W_F,1",
                unit: "dB re 5e-8 (m/s)/(N/m^0.5)",
                source: "Paper Eq. 3: TM_L + 146.0206 + C_b^vib + W_m, 1–80 Hz.".into(),
            },
            Provenance {
                component: "W_F,2",
                unit: "dB re 2e-5 Pa/(N/m^0.5)",
                source: "Paper Eq. 4: TM_L + 146.0206 + C_b^vib + C_b4 + W_A, 1–250 Hz.".into(),
            },
        ],
        weighting,
        computation_time: started.elapsed(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nominal_v1_has_20_vibration_and_25_noise_bands() {
        let profile = nominal_v1();
        assert_eq!(profile.weighting.vibration.len(), 20);
        assert_eq!(profile.weighting.noise.len(), 25);
        assert_eq!(profile.bands.len(), 25);
        for band in &profile.bands {
            // Paper Eq. 3: W_F,1 = TM_L + 146.0206 + C_b^vib + W_m.
            if let Some(w1) = band.vibration_weighting_db {
                let sum =
                    band.line_transfer_mobility_db + 146.0206 + band.floor_coupling_db + band.wm_db;
                assert!((w1 - sum).abs() < 1e-3);
            }
            let w2 = band.noise_weighting_db.unwrap();
            let sum = band.line_transfer_mobility_db
                + 146.0206
                + band.floor_coupling_db
                + 0.883
                + band.a_weighting_db;
            assert!((w2 - sum).abs() < 1e-3);
            assert!(w2.is_finite());
        }
    }
}
