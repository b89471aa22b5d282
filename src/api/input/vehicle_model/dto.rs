//! Vehicles, unevenness and force-density predictions as the API describes them: the body and
//! answer of `POST /force-density/predict`, the `model` source of `POST /tvi`, and the presets of
//! `GET /vehicles/presets`.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::api::http::exclusive_fields::{ExclusiveFields, Variant};

/// A vehicle: a preset with any of its parameters overridden. Parameters that do not enter the
/// chosen model are refused (e.g. `secondary_stiffness_n_m` of a `wheelset` model,
/// `bogie_centre_distance_m` of an articulated vehicle). Stiffnesses and dampings are for the
/// whole vehicle width: the primary suspension per axle, the secondary per bogie.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"preset": "intercity", "wheelset_mass_kg": 1800}))]
pub struct VehicleInput {
    /// `intercity` (default; paper T1), `intercity-articulated` (T4) or `freight` (T6), the latest
    /// version (2, calibrated against the paper), or one version: `intercity@1`; see
    /// `GET /vehicles/presets`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// `10-dof` (body and two bogies bounce and pitch, four wheelsets), `3-dof-per-axle` or
    /// `wheelset` (1 DOF per axle); default the preset's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1e3, maximum = 2e5)]
    pub body_mass_kg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1e4, maximum = 1e8)]
    pub body_pitch_inertia_kg_m2: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 200.0, maximum = 2e4)]
    pub bogie_mass_kg: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 100.0, maximum = 1e5)]
    pub bogie_pitch_inertia_kg_m2: Option<f64>,
    /// Unsprung mass of one wheelset.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 200.0, maximum = 1e4)]
    pub wheelset_mass_kg: Option<f64>,
    /// Primary suspension per axle (both sides).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1e4, maximum = 1e10)]
    pub primary_stiffness_n_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0.0, maximum = 1e7)]
    pub primary_damping_n_s_m: Option<f64>,
    /// Secondary suspension per bogie (both sides).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1e4, maximum = 1e10)]
    pub secondary_stiffness_n_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 0.0, maximum = 1e7)]
    pub secondary_damping_n_s_m: Option<f64>,
    /// Bogie vehicles only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 2.0, maximum = 40.0)]
    pub bogie_centre_distance_m: Option<f64>,
    /// Axle spacing within a bogie (the wheelbase).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1.0, maximum = 5.0)]
    pub axle_spacing_m: Option<f64>,
    /// Length of one vehicle over couplers: the train is an endless row of such vehicles.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 5.0, maximum = 50.0)]
    pub vehicle_length_m: Option<f64>,
    /// Static load of one axle, N: the Hertz contact is linearised about half of it per wheel.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1e4, maximum = 5e5)]
    pub static_axle_load_n: Option<f64>,
    /// G of δ = G·P^(2/3) per wheel, m/N^(2/3) (default 5.13e-8).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1e-9, maximum = 1e-6)]
    pub hertz_constant_m_n_2_3: Option<f64>,
}

/// An unevenness spectrum: a preset's name, or the caller's own over wavelength, either as
/// one-third-octave band levels (`levels_db`, dB re 1 µm, centre wavelengths one third of an
/// octave apart without gaps) or as a one-sided PSD (`psd_m3`, m²/(cycle/m), log-log
/// interpolated between the points).
#[derive(Clone, Debug, PartialEq, Serialize, ToSchema)]
#[serde(untagged)]
pub enum UnevennessInput {
    #[schema(example = "ballasted-normal")]
    Preset(String),
    Spectrum(WavelengthSpectrum),
}

impl<'de> Deserialize<'de> for UnevennessInput {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        use crate::api::http::strict_json::NameOr;
        Ok(
            match NameOr::deserialize(deserializer, "a preset name or a wavelength spectrum")? {
                NameOr::Name(preset) => UnevennessInput::Preset(preset),
                NameOr::Object(spectrum) => UnevennessInput::Spectrum(spectrum),
            },
        )
    }
}

/// A wavelength spectrum gives band levels or a PSD, not both.
pub(crate) const WAVELENGTH_SPECTRUM_VALUES: ExclusiveFields = ExclusiveFields {
    schema: "WavelengthSpectrum",
    description: "An unevenness or roughness spectrum over wavelength: one-third-octave band \
                  levels or a PSD.",
    variants: &[
        Variant {
            name: "WavelengthBandLevels",
            fields: &["levels_db"],
            description: "One-third-octave band levels over wavelength, dB re 1 µm.",
        },
        Variant {
            name: "WavelengthPsd",
            fields: &["psd_m3"],
            description: "A one-sided PSD over wavenumber in cycles/m, m³, at points of \
                          wavelength.",
        },
    ],
};

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"wavelengths_m": [0.5, 0.4, 0.315, 0.25], "levels_db": [17.0, 13.5, 10.5, 9.0]}))]
pub struct WavelengthSpectrum {
    /// Centre wavelengths (band levels) or points (PSD), m.
    pub wavelengths_m: Vec<f64>,
    /// One-third-octave band levels, dB re 1 µm; exactly one of `levels_db` and `psd_m3`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub levels_db: Option<Vec<f64>>,
    /// One-sided PSD over wavenumber in cycles/m, m³.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub psd_m3: Option<Vec<f64>>,
}

/// The excitation: track unevenness and wheel roughness, combined by adding their PSDs.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ExcitationInput {
    /// Track unevenness: `ballasted-normal` (default), `german-low`, `german-high`, `fra-class-6`,
    /// or a spectrum.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub track: Option<UnevennessInput>,
    /// Wheel roughness: `none` (default), `high` (= `high@2`, EU3 raised by 5 dB, calibrated),
    /// `high@1` (EU3), `composite-block`, `disc-braked`, or a spectrum.
    /// Wheel tables stop at 2.24 m; beyond their range none is added.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheel_roughness: Option<UnevennessInput>,
}

/// A train running over unevenness: what the force density is predicted from.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct VehicleModelInput {
    #[serde(default)]
    pub vehicle: VehicleInput,
    /// Train speed, km/h (5–400).
    #[schema(example = 100, minimum = 5.0, maximum = 400.0)]
    pub speed_km_h: f64,
    #[serde(default)]
    pub unevenness: ExcitationInput,
}

/// Every parameter the prediction used, defaults filled in.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
pub struct VehicleModelUsed {
    /// The vehicle with every parameter (the preset's and the overrides).
    pub vehicle: VehicleParametersOut,
    pub speed_km_h: f64,
    /// What the track unevenness and wheel roughness were (preset names, or `custom`).
    pub unevenness: ExcitationUsed,
}

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
pub struct ExcitationUsed {
    pub track: String,
    pub wheel_roughness: String,
    /// The combined spectrum's description with its sources.
    pub description: String,
    /// Wavelengths the combined spectrum covers, m.
    pub wavelength_range_m: [f64; 2],
}

/// A vehicle's parameters, all of them.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
pub struct VehicleParametersOut {
    /// The preset the parameters started from, with its version (`intercity@2`).
    pub preset: String,
    pub model: String,
    /// `bogies` or `articulated`.
    pub layout: String,
    pub body_mass_kg: f64,
    pub body_pitch_inertia_kg_m2: f64,
    pub bogie_mass_kg: f64,
    pub bogie_pitch_inertia_kg_m2: f64,
    pub wheelset_mass_kg: f64,
    pub primary_stiffness_n_m: f64,
    pub primary_damping_n_s_m: f64,
    pub secondary_stiffness_n_m: f64,
    pub secondary_damping_n_s_m: f64,
    /// Absent for an articulated vehicle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bogie_centre_distance_m: Option<f64>,
    pub axle_spacing_m: f64,
    pub vehicle_length_m: f64,
    pub static_axle_load_n: f64,
    pub hertz_constant_m_n_2_3: f64,
    /// Derived: axle positions from the vehicle's front, m.
    pub axle_positions_m: Vec<f64>,
    /// Derived: axles per metre of train.
    pub axles_per_metre: f64,
    /// Derived: linearised Hertz stiffness of one axle (two wheels), N/m.
    pub contact_stiffness_n_m: f64,
}
