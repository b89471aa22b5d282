//! Assembling a profile from its line transfer mobility and building terms (paper Eqs. 3 and 4),
//! shared by the built-in profiles and by site profiles computed on demand.

use std::time::Instant;

use super::site_model::SiteModel;
use super::{ProfileBand, Provenance, WeightingProfile, WeightingSet};
use crate::domain::bands::Band;
use crate::domain::building::BuildingTerms;
use crate::domain::ground::LineLength;
use crate::domain::reference::LineTransferMobility;
use crate::domain::spectrum::BandSpectrum;
use crate::domain::weighting::{WmConvention, a_weighting_db};

/// Highest band of W_F,1 (paper §3: 1–80 Hz).
const VIBRATION_TOP_HZ: f64 = 80.0;

/// Version of site profiles (the track–ground model's defaults and the W_m convention's); part of
/// their name (`site@4`).
/// 2: a site's coupling defaults to `rigid_strip` (profile `nominal` v3), where it
/// was `average`. 3: W_m defaults to the curve on velocity levels (`wm_curve`,
/// profile `nominal` v4), where it was the velocity form. 4: faster integrals
/// (one k_y panel per pole half-width, product rules beyond the poles) move TM_L by 1e-5 dB at
/// the nominal site and up to 1e-4 dB at 8–32 m on other sites, by 0.02 dB where the field is
/// 100 dB down (100 m/s soil, 250 Hz, 32 m), all within the model's convergence.
pub const SITE_MODEL_VERSION: u32 = 4;

/// The W_m convention of site profiles and of `POST /levels` unless a caller picks one: the
/// paper's (Eq. 3), as profile `nominal` v4.
pub const DEFAULT_WM_CONVENTION: WmConvention = WmConvention::Curve;

/// What names and describes a profile.
pub struct ProfileIdentity {
    pub id: &'static str,
    pub version: u32,
    pub description: &'static str,
    pub limitations: &'static str,
    pub distance_m: f64,
    pub line_length: LineLength,
    /// The track–ground site TM_L was computed for, if it was.
    pub site: Option<SiteModel>,
    /// How W_m enters W_F,1.
    pub wm_convention: WmConvention,
}

/// A band the building terms do not cover.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("the building terms give no C_b^vib for the {0} Hz band")]
pub struct MissingBuildingBand(pub Band);

/// W_F,1 = TM_L + 146.0206 + C_b^vib + W_m (1–80 Hz, W_m in the identity's convention) and W_F,2 = TM_L + 146.0206 + C_b^vib + C_b4
/// + W_A (1–250 Hz), with every component and its provenance.
pub fn assemble(
    identity: ProfileIdentity,
    tm_l: &BandSpectrum<LineTransferMobility>,
    tm_l_source: String,
    building: &BuildingTerms,
    started: Instant,
) -> Result<WeightingProfile, MissingBuildingBand> {
    let vibration_top = Band::from_frequency(VIBRATION_TOP_HZ).expect("band");
    let reference_change_db = super::levels::reference_change_db();
    let radiation = building.room_radiation_db();

    let mut profile_bands = Vec::with_capacity(tm_l.len());
    for (band, tm) in tm_l.iter() {
        let f = band.centre_hz();
        let (coupling, coupling_source) = building
            .floor_coupling_db(band)
            .ok_or(MissingBuildingBand(band))?;
        let wm_db = identity.wm_convention.db(f);
        let a_db = a_weighting_db(f);
        let common = tm + reference_change_db + coupling;
        profile_bands.push(ProfileBand {
            band,
            line_transfer_mobility_db: tm,
            floor_coupling_db: coupling,
            floor_coupling_source: coupling_source,
            room_radiation_db: radiation,
            wm_db,
            a_weighting_db: a_db,
            vibration_weighting_db: (band <= vibration_top).then_some(common + wm_db),
            noise_weighting_db: Some(common + radiation + a_db),
        });
    }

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

    Ok(WeightingProfile {
        id: identity.id,
        version: identity.version,
        description: identity.description,
        limitations: identity.limitations,
        distance_m: identity.distance_m,
        line_length: identity.line_length,
        bands: profile_bands,
        provenance: provenance(tm_l_source, building, radiation, identity.wm_convention),
        weighting,
        site: identity.site,
        wm_convention: identity.wm_convention,
        change_from_previous: None,
        computation_time: started.elapsed(),
        tabulated: None,
    })
}

fn provenance(
    tm_l_source: String,
    building: &BuildingTerms,
    radiation: f64,
    wm_convention: WmConvention,
) -> Vec<Provenance> {
    let (coupling_source, radiation_source) = match building {
        BuildingTerms::NominalGroundFloor => (
            "E DIN 45672-3:2023-02 Table A.4, ground floor without basement, mean over the \
             measured buildings, 4–80 Hz; 4 Hz value held below, 80 Hz value held above \
             (assumption of this profile)."
                .to_string(),
            format!(
                "FTA Transit Noise and Vibration Impact Assessment Manual (2018) §6.5, radiation \
                 adjustment K_rad = −5 dB for levels in VdB; in the references of this service \
                 20·lg(5e-8/2.54e-8) − 5 = {radiation:.4} dB, flat."
            ),
        ),
        BuildingTerms::Catalogued(building) => (
            building
                .components
                .iter()
                .map(|c| format!("{}: {}", c.name, c.source))
                .collect::<Vec<_>>()
                .join(" Plus "),
            building.room_radiation_source.to_string(),
        ),
        BuildingTerms::Given { .. } => (
            "Given by the caller, per band.".to_string(),
            "Given by the caller, flat.".to_string(),
        ),
    };
    vec![
        Provenance {
            component: "TM_L",
            unit: "dB re 1 (m/s)/(N/m^0.5)",
            source: tm_l_source,
        },
        Provenance {
            component: "C_b^vib",
            unit: "dB",
            source: coupling_source,
        },
        Provenance {
            component: "C_b4",
            unit: "dB (re 5e-8 m/s to re 2e-5 Pa)",
            source: radiation_source,
        },
        Provenance {
            component: "W_m",
            unit: "dB",
            source: wm_convention.source().into(),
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
    ]
}
