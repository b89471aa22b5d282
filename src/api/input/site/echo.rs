//! A site's parameters as used, every default filled in: what answers echo and what cache keys
//! are made of.

use crate::api::input::site::dto::BandAveragingInput;
use crate::api::input::site::dto::CouplingInput;
use crate::api::input::site::dto::GroundInput;
use crate::api::input::site::dto::LayerInput;
use crate::api::input::site::dto::Material;
use crate::api::input::site::dto::SiteInput;
use crate::api::input::site::dto::TrackInput;
use crate::api::input::site::dto::TrackType;
use crate::api::input::site::dto::WmConventionInput;
use crate::domain::ground::HalfSpace;
use crate::domain::ground::LayeredGround;
use crate::domain::profile::SiteModel;
use crate::domain::track::Rail;
use crate::domain::track::Track;
use crate::domain::track_ground::BandAveraging;
use crate::domain::track_ground::StripCoupling;
use crate::domain::weighting::WmConvention;

/// Every parameter of a track, as the API names them.
pub(crate) fn track_echo(track: &Track) -> TrackInput {
    let rail = |r: &Rail| TrackInput {
        rail_bending_stiffness_n_m2: Some(r.bending_stiffness_n_m2),
        rail_mass_kg_m: Some(r.mass_kg_m),
        rail_loss_factor: Some(r.loss_factor),
        ..TrackInput::default()
    };
    match track {
        Track::None => TrackInput {
            kind: TrackType::None,
            ..TrackInput::default()
        },
        Track::Ballasted(t) => TrackInput {
            kind: TrackType::Ballasted,
            railpad_stiffness_n_m: Some(t.railpad_stiffness_n_m),
            railpad_loss_factor: Some(t.railpad_loss_factor),
            sleeper_spacing_m: Some(t.sleeper_spacing_m),
            sleeper_mass_kg: Some(t.sleeper_mass_kg),
            ballast_mass_kg_m: Some(t.ballast_mass_kg_m),
            ballast_stiffness_n_m: Some(t.ballast_stiffness_n_m),
            ballast_loss_factor: Some(t.ballast_loss_factor),
            ballast_bottom_width_m: Some(t.ballast_bottom_width_m),
            sleeper_length_m: Some(t.sleeper_length_m),
            rail_seat_spacing_m: Some(t.rail_seat_spacing_m),
            ballast_height_m: Some(t.ballast_height_m),
            load_spread_slope: Some(t.load_spread_slope),
            ..rail(&t.rail)
        },
        Track::Slab(t) => TrackInput {
            kind: TrackType::Slab,
            fastener_stiffness_n_m: Some(t.fastener_stiffness_n_m),
            fastener_loss_factor: Some(t.fastener_loss_factor),
            fastener_spacing_m: Some(t.fastener_spacing_m),
            slab_mass_kg_m: Some(t.slab_mass_kg_m),
            slab_width_m: Some(t.slab_width_m),
            slab_bending_stiffness_n_m2: Some(t.slab_bending_stiffness_n_m2),
            slab_loss_factor: Some(t.slab_loss_factor),
            ..rail(&t.rail)
        },
    }
}

pub(crate) fn wm_convention_echo(convention: WmConvention) -> WmConventionInput {
    match convention {
        WmConvention::Curve => WmConventionInput::WmCurve,
        WmConvention::VelocityForm => WmConventionInput::WmVelocity,
    }
}

fn material_echo(soil: &HalfSpace) -> Material {
    Material {
        s_wave_m_s: Some(soil.s_wave_m_s()),
        p_wave_m_s: Some(soil.p_wave_m_s()),
        density_kg_m3: Some(soil.density_kg_m3()),
        damping_ratio: Some(soil.damping_ratio()),
    }
}

/// A ground as the API names it.
pub(crate) fn ground_echo(ground: &LayeredGround) -> GroundInput {
    if ground.layers().is_empty() {
        let m = material_echo(ground.halfspace());
        return GroundInput {
            s_wave_m_s: m.s_wave_m_s,
            p_wave_m_s: m.p_wave_m_s,
            density_kg_m3: m.density_kg_m3,
            damping_ratio: m.damping_ratio,
            ..GroundInput::default()
        };
    }
    GroundInput {
        layers: Some(
            ground
                .layers()
                .iter()
                .map(|l| {
                    let m = material_echo(&l.soil);
                    LayerInput {
                        thickness_m: l.thickness_m,
                        s_wave_m_s: m.s_wave_m_s,
                        p_wave_m_s: m.p_wave_m_s,
                        density_kg_m3: m.density_kg_m3,
                        damping_ratio: m.damping_ratio,
                    }
                })
                .collect(),
        ),
        halfspace: Some(material_echo(ground.halfspace())),
        ..GroundInput::default()
    }
}

/// Band averaging as the API names it: the kind and, for `energy`, the frequencies per band.
pub(crate) fn averaging_echo(averaging: BandAveraging) -> (BandAveragingInput, Option<usize>) {
    match averaging {
        BandAveraging::Centre => (BandAveragingInput::Centre, None),
        BandAveraging::Energy {
            frequencies_per_band,
        } => (BandAveragingInput::Energy, Some(frequencies_per_band)),
    }
}

pub(crate) fn coupling_echo(coupling: StripCoupling) -> CouplingInput {
    match coupling {
        StripCoupling::Average => CouplingInput::Average,
        StripCoupling::Centre => CouplingInput::Centre,
        StripCoupling::RigidStrip => CouplingInput::RigidStrip,
        StripCoupling::BallastSpread => CouplingInput::BallastSpread,
    }
}

/// A site model at a distance as the API names it (building terms not included): what the
/// responses echo, and what identical requests are recognised by.
pub(crate) fn site_echo(model: &SiteModel, distance_m: f64) -> SiteInput {
    let (band_averaging, frequencies_per_band) = averaging_echo(model.averaging);
    SiteInput {
        track: Some(track_echo(&model.site.track)),
        ground: Some(ground_echo(&model.site.ground)),
        distance_m: Some(distance_m),
        coupling: Some(coupling_echo(model.site.coupling)),
        band_averaging: Some(band_averaging),
        frequencies_per_band,
        building: None,
        vibration_weighting: None,
    }
}
