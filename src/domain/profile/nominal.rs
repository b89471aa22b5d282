//! Profile `nominal` (method §6): version 1 with the soil-only line transfer mobility of the
//! paper's medium soil at 16 m, version 2 with the ballasted track on it (a uniform stress over
//! the ballast's foot), version 3 with the same track coupled as a rigid strip, version 4 with v3's
//! TM_L and W_m as paper Eq. 3 adds it; all with the ground floor of a large building, W_m and
//! A-weighting.

use std::time::Instant;

use super::WeightingProfile;
use super::builder::{ProfileIdentity, assemble};
use super::site_model::{SiteModel, profile_bands};
use crate::domain::bands::Band;
use crate::domain::building::BuildingTerms;
use crate::domain::ground::{
    HalfSpace, LambDiscretisation, LayeredGround, LineLength, SurfaceGreen, line_transfer_mobility,
};
use crate::domain::reference::LineTransferMobility;
use crate::domain::spectrum::BandSpectrum;
use crate::domain::track::{BallastedTrack, Track};
use crate::domain::track_ground::{BandAveraging, Site, StripCoupling};
use crate::domain::weighting::WmConvention;

/// Receiver distance of the nominal situation (paper §3: x_rec = 16 m).
pub const NOMINAL_DISTANCE_M: f64 = 16.0;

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
    nominal_v1_from(
        &nominal_soil_line_transfer_mobility(&profile_bands()),
        started,
    )
}

/// Profile `nominal` v1 around its TM_L, computed or tabulated (`nominal_tables`).
pub(super) fn nominal_v1_from(
    tm_l: &BandSpectrum<LineTransferMobility>,
    started: Instant,
) -> WeightingProfile {
    assemble(
        ProfileIdentity {
            id: "nominal",
            version: 1,
            description: "Nominal situation of the SILVARSTAR TVI (Ntotsios et al.), soil only: medium \
                soil (S 200 m/s, P 400 m/s, 1800 kg/m³, damping ratio 0.025) without a track, \
                receiver at 16 m, ground floor of a large building, W_m (ISO 2631-2) for vibration \
                and A-weighting for noise.",
            limitations: "Version 1 leaves the track out: TM_L is that of the bare soil (vertical \
                point loads on a homogeneous half-space, incoherent infinite line), not of the \
                ballasted track of the paper. Version 2 puts the track in. C_b^vib is held \
                constant below 4 Hz and above 80 Hz.",
            distance_m: NOMINAL_DISTANCE_M,
            line_length: LineLength::Infinite,
            site: None,
            wm_convention: WmConvention::VelocityForm,
        },
        tm_l,
        "Computed by this service: Lamb's problem for a vertical harmonic point load on a \
            homogeneous visco-elastic half-space (Hankel transform, complex wave speeds \
            c·√(1+2iβ)), medium soil of the paper §4, incoherent infinite line source, receiver \
            at 16 m, exact band centres (method §6.3)."
            .into(),
        &BuildingTerms::NominalGroundFloor,
        started,
    )
    .expect("the nominal building covers every band")
}

/// The site of profile `nominal` v2: the ballasted track of paper Table 2 on the medium soil,
/// coupled by a uniform stress averaged over the ballast's foot.
pub fn nominal_v2_site() -> SiteModel {
    SiteModel {
        site: Site {
            track: Track::Ballasted(BallastedTrack::table2()),
            ground: LayeredGround::homogeneous(HalfSpace::medium_soil()),
            coupling: StripCoupling::Average,
        },
        averaging: BandAveraging::default(),
    }
}

/// The site of profile `nominal` v3, the nominal site of the service (the default of site
/// profiles, predictions and the vehicle model): v2's track and soil, the ballast's foot coupled
/// as a rigid strip (docs/ground-model.md §G says why).
pub fn nominal_v3_site() -> SiteModel {
    SiteModel {
        site: Site {
            coupling: StripCoupling::RigidStrip,
            ..nominal_v2_site().site
        },
        averaging: BandAveraging::default(),
    }
}

/// The nominal site of the latest version of profile `nominal` (v4 shares v3's).
pub fn nominal_site() -> SiteModel {
    nominal_v3_site()
}

/// Computes profile `nominal` v2: the track–ground model with the ballasted track of paper
/// Table 2 on the medium soil at 16 m, band values as energy means over five frequencies; the same
/// building terms and weightings as v1. Takes a few seconds on two cores.
pub fn nominal_v2() -> WeightingProfile {
    let started = Instant::now();
    nominal_v2_from(&track_line_transfer_mobility(&nominal_v2_site()), started)
}

/// Profile `nominal` v2 around its TM_L, computed or tabulated (`nominal_tables`).
pub(super) fn nominal_v2_from(
    tm_l: &BandSpectrum<LineTransferMobility>,
    started: Instant,
) -> WeightingProfile {
    track_profile(
        ProfileText {
            version: 2,
            model: nominal_v2_site(),
            description: "Nominal situation of the SILVARSTAR TVI (Ntotsios et al.): the ballasted track of the \
                paper's Table 2 on the medium soil (S 200 m/s, P 400 m/s, 1800 kg/m³, damping ratio \
                0.025) under a uniform stress over the ballast's foot, receiver at 16 m, ground floor \
                of a large building, W_m (ISO 2631-2) for vibration and A-weighting for noise.",
            limitations: "TM_L comes from this service's 2.5-D track–ground model (rails as one beam at the \
                track centre, smeared sleepers, a uniform stress across the ballast's foot), not from \
                the paper's database, so absolute TVIs differ from the paper's; differences between \
                vehicles are what the method relies on. Superseded by version 3 (a rigid strip). \
                C_b^vib is held constant below 4 Hz and above 80 Hz.",
            coupling: "strip coupling averaged over the ballast's 3.6 m foot",
        },
        tm_l,
        started,
    )
}

/// Computes profile `nominal` v3: as v2 with the ballast's foot coupled to the ground as a rigid
/// strip, its contact stress solved. Takes a few seconds on two cores.
pub fn nominal_v3() -> WeightingProfile {
    let started = Instant::now();
    nominal_v3_from(&track_line_transfer_mobility(&nominal_v3_site()), started)
}

/// Profile `nominal` v3 around its TM_L, computed or tabulated (`nominal_tables`).
pub(super) fn nominal_v3_from(
    tm_l: &BandSpectrum<LineTransferMobility>,
    started: Instant,
) -> WeightingProfile {
    track_profile(
        ProfileText {
            version: 3,
            model: nominal_v3_site(),
            description: "Nominal situation of the SILVARSTAR TVI (Ntotsios et al.): the ballasted track of the \
                paper's Table 2 on the medium soil (S 200 m/s, P 400 m/s, 1800 kg/m³, damping ratio \
                0.025), the ballast's foot moving as a rigid strip, receiver at 16 m, ground floor of \
                a large building, W_m (ISO 2631-2) for vibration and A-weighting for noise.",
            limitations: "TM_L comes from this service's 2.5-D track–ground model (rails as one beam at the \
                track centre, smeared sleepers, the ballast's 3.6 m foot as a rigid strip whose \
                contact stress is solved), not from the paper's database, so absolute TVIs differ \
                from the paper's; differences between vehicles are what the method relies on. The \
                interface is the least certain part: no interface studied reproduces the paper's \
                soil trend (Table 6: +7.6 dB on the soft soil, here +1.4 dB; docs/ground-model.md \
                §G). C_b^vib is held constant below 4 Hz and above 80 Hz.",
            coupling: "the ballast's 3.6 m foot as a rigid strip, its contact stress solved on Chebyshev \
                shapes (T_2n/√(1 − y²/a²))",
        },
        tm_l,
        started,
    )
}

/// Profile `nominal` v4 (the default): v3's site, TM_L and building, with the W_m curve added to
/// the velocity levels as paper Eq. 3 writes it (`WmConvention::Curve`), where v1–v3 add W_m
/// converted to a velocity weighting. Assembled from `v3`, so it costs nothing.
pub fn nominal_v4(v3: &WeightingProfile) -> WeightingProfile {
    let started = Instant::now();
    let tm_l = BandSpectrum::<LineTransferMobility>::from_canonical(
        v3.bands
            .iter()
            .map(|b| (b.band, b.line_transfer_mobility_db)),
    );
    let tm_l_source = v3
        .provenance
        .iter()
        .find(|p| p.component == "TM_L")
        .map_or_else(String::new, |p| p.source.clone());
    assemble(
        ProfileIdentity {
            id: "nominal",
            version: 4,
            description: "Nominal situation of the SILVARSTAR TVI (Ntotsios et al.): the ballasted \
                track of the paper's Table 2 on the medium soil (S 200 m/s, P 400 m/s, 1800 kg/m³, \
                damping ratio 0.025), the ballast's foot moving as a rigid strip, receiver at \
                16 m, ground floor of a large building, the W_m curve of ISO 2631-2 added to the \
                velocity levels as paper Eq. 3 writes it, A-weighting for noise.",
            limitations: "TM_L is version 3's, from this service's 2.5-D track–ground model (rails \
                as one beam at the track centre, smeared sleepers, the ballast's 3.6 m foot as a \
                rigid strip), not from the paper's database. W_m is the curve as ISO 8041-1 \
                Table B.9 tabulates it, on velocity levels (convention `wm_curve`): the \
                paper's convention, not an ISO 2631-2 acceleration evaluation (for \
                that, `wm_velocity`, as in versions 1–3). C_b^vib is held constant below 4 Hz \
                and above 80 Hz.",
            distance_m: v3.distance_m,
            line_length: v3.line_length,
            site: v3.site.clone(),
            wm_convention: WmConvention::Curve,
        },
        &tm_l,
        tm_l_source,
        &BuildingTerms::NominalGroundFloor,
        started,
    )
    .expect("the nominal building covers every band")
}

/// What names and describes a version of profile `nominal` on the track–ground model.
struct ProfileText {
    version: u32,
    model: SiteModel,
    description: &'static str,
    limitations: &'static str,
    /// How the strip is coupled, as the provenance of TM_L says it.
    coupling: &'static str,
}

/// TM_L of `model`'s site at the nominal distance over the profile bands, on every core.
fn track_line_transfer_mobility(model: &SiteModel) -> BandSpectrum<LineTransferMobility> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    model
        .line_transfer_mobility(NOMINAL_DISTANCE_M, threads, None)
        .expect("no deadline")
}

/// A version of profile `nominal` from the track–ground model's TM_L at its site.
fn track_profile(
    text: ProfileText,
    tm_l: &BandSpectrum<LineTransferMobility>,
    started: Instant,
) -> WeightingProfile {
    let coupling = text.coupling;
    assemble(
        ProfileIdentity {
            id: "nominal",
            version: text.version,
            description: text.description,
            limitations: text.limitations,
            distance_m: NOMINAL_DISTANCE_M,
            line_length: LineLength::Infinite,
            site: Some(text.model),
            wm_convention: WmConvention::VelocityForm,
        },
        tm_l,
        format!(
            "Computed by this service: 2.5-D track–ground model (Sheng, Jones & Thompson 1999) \
             with the ballasted track of paper Table 2 on the medium soil of paper §4 \
             (homogeneous half-space), {coupling}, vertical load on the rails, |TM_L|² = \
             (1/2π)∫|ṽ(k_x, 16 m)|²dk_x, energy mean over five frequencies per band \
             (docs/ground-model.md)."
        ),
        &BuildingTerms::NominalGroundFloor,
        started,
    )
    .expect("the nominal building covers every band")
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

    /// Every band of `profile` within 0.001 dB of the TM_L in `golden` (a fixture computed once
    /// before the model's first speed-ups; any later change to the computation must keep to it).
    /// The profiles checked are the ones served, tabulated; `nominal_tables` holds the tables to
    /// what the model computes now.
    fn assert_within_0_001_db_of(profile: &WeightingProfile, golden: &str) {
        let golden: serde_json::Value = serde_json::from_str(golden).unwrap();
        let expected = golden["line_transfer_mobility_db"].as_array().unwrap();
        assert_eq!(profile.bands.len(), expected.len());
        for (band, expected) in profile.bands.iter().zip(expected) {
            let expected = expected.as_f64().unwrap();
            let change = band.line_transfer_mobility_db - expected;
            assert!(
                change.abs() <= 1e-3,
                "{} Hz: {} dB, was {expected} dB",
                band.band.nominal_hz(),
                band.line_transfer_mobility_db
            );
        }
    }

    #[test]
    fn nominal_v1_stays_within_0_001_db_of_its_first_computation() {
        assert_within_0_001_db_of(
            &crate::domain::profile::tabulated_nominal_profiles()[0],
            include_str!("../../../tests/fixtures/nominal-v1-line-transfer-mobility.json"),
        );
    }

    #[test]
    fn nominal_v2_stays_within_0_001_db_of_its_first_computation() {
        assert_within_0_001_db_of(
            &crate::domain::profile::tabulated_nominal_profiles()[1],
            include_str!("../../../tests/fixtures/nominal-v2-line-transfer-mobility.json"),
        );
    }

    #[test]
    fn nominal_v3_stays_within_0_001_db_of_its_first_computation() {
        assert_within_0_001_db_of(
            &crate::domain::profile::tabulated_nominal_profiles()[2],
            include_str!("../../../tests/fixtures/nominal-v3-line-transfer-mobility.json"),
        );
    }

    #[test]
    fn v1_to_v3_keep_the_velocity_form_and_v4_adds_the_curve_to_v3_s_terms() {
        use crate::domain::weighting::wm;
        let v1 = nominal_v1();
        let v3 = nominal_v3();
        let v4 = nominal_v4(&v3);
        // v1–v3 as they were: W_m converted to velocity, |W_m,acc|·f/f3.
        for profile in [&v1, &v3] {
            assert_eq!(profile.wm_convention, WmConvention::VelocityForm);
            for b in &profile.bands {
                assert_eq!(b.wm_db, wm::velocity_db(b.band.centre_hz()));
            }
        }
        assert_eq!(v4.wm_convention, WmConvention::Curve);
        assert_eq!(v4.version, 4);
        assert_eq!(v4.site, v3.site);
        for (old, new) in v3.bands.iter().zip(&v4.bands) {
            // Everything but W_m (and so W_F,1) is v3's to the bit.
            assert_eq!(new.line_transfer_mobility_db, old.line_transfer_mobility_db);
            assert_eq!(new.floor_coupling_db, old.floor_coupling_db);
            assert_eq!(new.noise_weighting_db, old.noise_weighting_db);
            // Paper Eq. 3 with the curve: W_F,1 falls by 20·lg(f/f3) against the velocity form.
            assert_eq!(new.wm_db, wm::curve_db(new.band.centre_hz()));
            if let (Some(w_new), Some(w_old)) =
                (new.vibration_weighting_db, old.vibration_weighting_db)
            {
                let expected = -20.0 * (new.band.centre_hz() / wm::transition_corner_hz()).log10();
                assert!((w_new - w_old - expected).abs() < 1e-9);
            }
        }
        assert_eq!(v4.weighting.noise, v3.weighting.noise);
        assert_eq!(
            v4.weighting.vibration.bands().count(),
            v3.weighting.vibration.bands().count()
        );
    }
}
