//! A site as the API describes it: track, ground, coupling and band averaging. Used by
//! `POST /transfer-mobility/predict` and by site profiles in `POST /tvi`; on output, the same types
//! echo the parameters used with every default filled in.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::api::input::spectrum::Spectrum;

/// The track: its type and any Table 2 parameter overridden. Parameters that do not belong to the
/// type are refused. Rail values are per rail (the model puts both rails together).
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"type": "ballasted", "railpad_stiffness_n_m": 40e6}))]
pub struct TrackInput {
    /// `ballasted` (default), `slab`, or `none` (a vertical load on the bare ground surface).
    #[serde(rename = "type", default)]
    pub kind: TrackType,
    /// Rail bending stiffness EI per rail, N·m² (Table 2: 6.4e6).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1e5, maximum = 1e8)]
    pub rail_bending_stiffness_n_m2: Option<f64>,
    /// Rail mass per rail, kg/m (Table 2: 60).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 10.0, maximum = 200.0)]
    pub rail_mass_kg_m: Option<f64>,
    /// Rail loss factor (Table 2: 0.01).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0.001, maximum = 1.0)]
    pub rail_loss_factor: Option<f64>,
    /// Ballasted: stiffness of one railpad, N/m (Table 2: 150e6; site S2 of the paper: 40e6).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1e6, maximum = 1e10)]
    pub railpad_stiffness_n_m: Option<f64>,
    /// Ballasted: railpad loss factor (Table 2: 0.3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0.001, maximum = 1.0)]
    pub railpad_loss_factor: Option<f64>,
    /// Ballasted: sleeper and fastener spacing, m (Table 2: 0.6).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0.3, maximum = 1.0)]
    pub sleeper_spacing_m: Option<f64>,
    /// Ballasted: mass of one sleeper, kg (Table 2: 325).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 20.0, maximum = 1000.0)]
    pub sleeper_mass_kg: Option<f64>,
    /// Ballasted: ballast mass per metre of track, kg/m (Table 2: 1485).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 50.0, maximum = 10000.0)]
    pub ballast_mass_kg_m: Option<f64>,
    /// Ballasted: ballast stiffness per sleeper, N/m (Table 2: 500e6).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1e6, maximum = 1e10)]
    pub ballast_stiffness_n_m: Option<f64>,
    /// Ballasted: ballast loss factor (Table 2: 0.15).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0.001, maximum = 1.0)]
    pub ballast_loss_factor: Option<f64>,
    /// Ballasted: width of the ballast's foot, the loaded strip of ground, m (Table 2: 3.6).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0.5, maximum = 10.0)]
    pub ballast_bottom_width_m: Option<f64>,
    /// Ballasted: sleeper length across the track, m (Table 2: 2.6); enters coupling
    /// `ballast_spread` only. At least `rail_seat_spacing_m` + 0.2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1.0, maximum = 3.5)]
    pub sleeper_length_m: Option<f64>,
    /// Ballasted: distance between the rails' centres, m (Table 2's gauge: 1.5); enters coupling
    /// `ballast_spread` only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0.8, maximum = 2.0)]
    pub rail_seat_spacing_m: Option<f64>,
    /// Ballasted: ballast depth under the sleepers, m (Table 2: 0.3); enters coupling
    /// `ballast_spread` only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0.1, maximum = 1.0)]
    pub ballast_height_m: Option<f64>,
    /// Ballasted: sideways spread of the load per metre of ballast depth, each side (default 0.5,
    /// 2V:1H; Eurocode EN 1991-2's 4:1 is 0.25, 45° is 1); enters coupling `ballast_spread` only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0.0, maximum = 1.0)]
    pub load_spread_slope: Option<f64>,
    /// Slab: stiffness of one fastener, N/m (Table 2: 120e6).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1e6, maximum = 1e10)]
    pub fastener_stiffness_n_m: Option<f64>,
    /// Slab: fastener loss factor (Table 2: 0.15).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0.001, maximum = 1.0)]
    pub fastener_loss_factor: Option<f64>,
    /// Slab: fastener spacing, m (Table 2: 0.6).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0.3, maximum = 1.0)]
    pub fastener_spacing_m: Option<f64>,
    /// Slab: mass per metre, kg/m (Table 2: 3720).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 200.0, maximum = 20000.0)]
    pub slab_mass_kg_m: Option<f64>,
    /// Slab: width, the loaded strip of ground, m (Table 2: 3.4).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0.5, maximum = 10.0)]
    pub slab_width_m: Option<f64>,
    /// Slab: bending stiffness, N·m² (Table 2: 233e6).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1e6, maximum = 1e11)]
    pub slab_bending_stiffness_n_m2: Option<f64>,
    /// Slab: loss factor (Table 2: 0.015).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0.001, maximum = 1.0)]
    pub slab_loss_factor: Option<f64>,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum TrackType {
    #[default]
    Ballasted,
    Slab,
    None,
}

/// A struct with a homogeneous visco-elastic material's four fields, their words and their bounds
/// written once: the fields `before`, the material, the fields `after`. A half-space, the ground
/// (a half-space given by its own fields) and a layer share them; `#[serde(flatten)]` would too,
/// but not with `deny_unknown_fields`.
macro_rules! with_material {
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident {
            $($(#[$before_meta:meta])* pub $before:ident: $before_type:ty,)*
            ..material..
            $($(#[$after_meta:meta])* pub $after:ident: $after_type:ty,)*
        }
    ) => {
        $(#[$meta])*
        $vis struct $name {
            $($(#[$before_meta])* pub $before: $before_type,)*
            /// S-wave speed, m/s (50–2000).
            #[serde(default, skip_serializing_if = "Option::is_none")]
            #[schema(minimum = 50.0, maximum = 2000.0)]
            pub s_wave_m_s: Option<f64>,
            /// P-wave speed, m/s: above √(4/3) and at most 20 times the S-wave speed, at most 10,000;
            /// default twice the S-wave speed (the medium soil's ratio).
            #[serde(default, skip_serializing_if = "Option::is_none")]
            #[schema(exclusive_minimum = 0.0, maximum = 10000.0)]
            pub p_wave_m_s: Option<f64>,
            /// Density, kg/m³ (1000–3000).
            #[serde(default, skip_serializing_if = "Option::is_none")]
            #[schema(minimum = 1000.0, maximum = 3000.0)]
            pub density_kg_m3: Option<f64>,
            /// Hysteretic damping ratio of P and S waves (0.01–0.3).
            #[serde(default, skip_serializing_if = "Option::is_none")]
            #[schema(minimum = 0.01, maximum = 0.3)]
            pub damping_ratio: Option<f64>,
            $($(#[$after_meta])* pub $after: $after_type,)*
        }
    };
}

with_material! {
    /// A homogeneous visco-elastic material. Omitted fields take the paper's medium soil values.
    #[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize, Serialize, ToSchema)]
    #[serde(deny_unknown_fields)]
    #[schema(example = json!({"s_wave_m_s": 200, "p_wave_m_s": 400, "density_kg_m3": 1800, "damping_ratio": 0.025}))]
    pub struct Material {
        ..material..
    }
}

with_material! {
    /// The ground: a homogeneous half-space (the four material fields), or `layers` over a
    /// `halfspace`, with the fastest S wave at most 6 times the slowest. Default: the paper's medium
    /// soil.
    #[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize, ToSchema)]
    #[serde(deny_unknown_fields)]
    #[schema(example = json!({"layers": [{"thickness_m": 2.0, "s_wave_m_s": 150, "p_wave_m_s": 300}], "halfspace": {"s_wave_m_s": 300, "p_wave_m_s": 600}}))]
    pub struct GroundInput {
        ..material..
        /// Layers from the surface down (at most 10).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        #[schema(max_items = 10)]
        pub layers: Option<Vec<LayerInput>>,
        /// The half-space under the layers.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub halfspace: Option<Material>,
    }
}

with_material! {
    #[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
    #[serde(deny_unknown_fields)]
    pub struct LayerInput {
        /// Thickness, m (0.5–100).
        #[schema(minimum = 0.5, maximum = 100.0)]
        pub thickness_m: f64,
        ..material..
    }
}

/// `energy` (default): each band is the mean of |TM_L|² over `frequencies_per_band` frequencies
/// at the midpoints of equal parts of its width (the band level of a white excitation). `centre`: the exact centre frequency only.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum BandAveragingInput {
    #[default]
    Energy,
    Centre,
}

/// How the track and the ground move together (docs/ground-model.md §D, §G): a `rigid_strip`
/// whose contact stress is solved (the default, as in profile `nominal` v3); a uniform stress
/// over the strip with the displacement matched as its width `average` (the displacement the
/// stress does work on; profile v2) or at the `centre` line (Sheng et al. 1999); or `ballast_spread`, the load spread from the rail seats through the
/// ballast (two strips under the rails, from `sleeper_length_m`, `rail_seat_spacing_m`,
/// `ballast_height_m` and `load_spread_slope`; ballasted tracks only).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum CouplingInput {
    Average,
    Centre,
    /// The default since profile `nominal` v3.
    #[default]
    RigidStrip,
    BallastSpread,
}

/// Building terms of a site profile. Omitted: the nominal building (ground floor of a large
/// building, E DIN 45672-3 Table A.4, and C_b4 = +0.883 dB).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct BuildingInput {
    /// C_b^vib in dB for every band from 1 to 250 Hz, without a `reference` (a level difference).
    /// Also accepted under its former name `floor_coupling`.
    #[serde(alias = "floor_coupling")]
    pub floor_coupling_db: Spectrum,
    /// C_b4 in dB: floor velocity re 5e-8 m/s to room sound pressure re 2e-5 Pa.
    #[schema(minimum = -100.0, maximum = 100.0, example = 0.883)]
    pub room_radiation_db: f64,
}

/// A site profile for `POST /tvi`: computed with the track–ground model on demand and cached.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"track": {"type": "slab"}, "ground": {"s_wave_m_s": 100, "p_wave_m_s": 200}, "distance_m": 16}))]
pub struct SiteInput {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub track: Option<TrackInput>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ground: Option<GroundInput>,
    /// Receiver distance from the track centre line, m (1–100; default 16).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1.0, maximum = 100.0)]
    pub distance_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coupling: Option<CouplingInput>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band_averaging: Option<BandAveragingInput>,
    /// With `energy` averaging: 1–16, default 5.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1, maximum = 16)]
    pub frequencies_per_band: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub building: Option<BuildingInput>,
    /// How W_m enters the site profile's W_F,1: `wm_curve` (default since `site@3`, as paper
    /// Eq. 3 and profile `nominal` v4) or `wm_velocity` (as `site@2` and `nominal` v1–v3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vibration_weighting: Option<crate::api::input::site::dto::WmConventionInput>,
}

/// How W_m enters the vibration weighting W_F,1 (paper Eq. 3). `wm_curve`: the W_m curve of
/// ISO 2631-2 as ISO 8041-1 Table B.9 tabulates it, added to velocity levels as the paper writes
/// it; the paper's convention (profile `nominal` v4 on, the default). `wm_velocity`: W_m
/// converted to a velocity weighting (|W_m,acc|·f/f3), the level an ISO 2631-2 acceleration
/// evaluation gives up to a constant; profiles `nominal` v1–v3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum WmConventionInput {
    WmCurve,
    WmVelocity,
}

/// A profile's W_m convention, with what it means.
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub(crate) struct WmConventionUsed {
    pub id: WmConventionInput,
    pub description: String,
}
