//! `GET /vehicles/presets` and `GET /vehicles/presets/{id}`.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use axum::Json;
use axum::extract::Path;
use axum::extract::rejection::PathRejection;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use crate::api::http::problem::{ApiError, Problem, path_rejection};
use crate::api::input::vehicle_model::parse::vehicle_echo;
use crate::api::state::AppState;
use crate::domain::unevenness::{
    PresetInfo, track_preset, track_presets, wheel_preset, wheel_presets,
};
use crate::domain::vehicle::presets::{
    LATEST_PRESET_VERSION, Preset, PresetDefinition, ValueBasis, all_presets, resolve_preset,
};

pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new()
        .routes(routes!(list_presets))
        .routes(routes!(get_preset))
}

/// Units of the numeric parameters, as `VehicleParametersOut` names them.
fn parameter_rows(definition: &PresetDefinition) -> Vec<PresetParameter> {
    let echo = serde_json::to_value(vehicle_echo(&definition.selector(), &definition.parameters))
        .expect("parameters serialise");
    definition
        .sources
        .iter()
        .filter_map(|source| {
            let value = match echo.get(source.parameter)? {
                serde_json::Value::Number(n) => ParameterValue::Number(n.as_f64()?),
                serde_json::Value::String(s) => ParameterValue::Name(s.clone()),
                _ => return None,
            };
            Some(PresetParameter {
                name: source.parameter.to_string(),
                value,
                unit: source.unit.to_string(),
                source: source.source.to_string(),
                basis: match source.basis {
                    ValueBasis::Sourced => ValueBasisOut::Sourced,
                    ValueBasis::Calibrated => ValueBasisOut::Calibrated,
                },
            })
        })
        .chain([PresetParameter {
            name: "layout".into(),
            value: ParameterValue::Name(definition.parameters.layout.name().into()),
            unit: String::new(),
            source: "Paper Table 3 (T4 articulated; the others four-axle bogie vehicles).".into(),
            basis: ValueBasisOut::Sourced,
        }])
        .collect()
}

fn vehicle_preset(definition: &PresetDefinition) -> VehiclePreset {
    VehiclePreset {
        id: definition.id.to_string(),
        version: definition.version,
        selector: definition.selector(),
        latest: definition.version == LATEST_PRESET_VERSION,
        description: definition.description.to_string(),
        paper_case: definition.paper_case.to_string(),
        parameters: parameter_rows(definition),
    }
}

fn unevenness_preset(info: &PresetInfo, range: (f64, f64)) -> UnevennessPreset {
    UnevennessPreset {
        id: info.id.to_string(),
        description: info.description.to_string(),
        source: info.source.to_string(),
        wavelength_range_m: [range.0, range.1],
    }
}

/// Vehicle presets for the paper's cases, and the unevenness and wheel roughness presets, every
/// parameter with its unit and public source.
#[utoipa::path(get, path = "/vehicles/presets", tag = "vehicles",
    responses((status = 200, description = "The presets", body = VehiclePresets, example = json!(crate::api::examples::answers::vehicle_presets()))))]
pub(crate) async fn list_presets() -> Json<VehiclePresets> {
    let range = |u: Option<crate::domain::unevenness::Unevenness>| {
        u.map_or((0.0, 0.0), |u| u.wavelength_range_m())
    };
    Json(VehiclePresets {
        vehicles: all_presets().iter().map(vehicle_preset).collect(),
        track_unevenness: track_presets()
            .iter()
            .map(|info| unevenness_preset(info, range(track_preset(info.id))))
            .collect(),
        wheel_roughness: wheel_presets()
            .iter()
            .map(|info| unevenness_preset(info, range(wheel_preset(info.id))))
            .collect(),
    })
}

/// One vehicle preset, every parameter with its unit and source.
#[utoipa::path(get, path = "/vehicles/presets/{id}", tag = "vehicles",
    params(("id" = String, Path, description = "`intercity`, `intercity-articulated` or `freight` (the latest version), or one version of them: `intercity@1`", example = "intercity")),
    responses(
        (status = 200, description = "The preset", body = VehiclePreset, example = json!(crate::api::examples::answers::vehicle_preset_intercity())),
        (status = 404, description = "No such preset", body = Problem, content_type = "application/problem+json"),
    ))]
pub(crate) async fn get_preset(
    id: Result<Path<String>, PathRejection>,
) -> Result<Json<VehiclePreset>, ApiError> {
    let Path(id) = id.map_err(path_rejection)?;
    let definition = resolve_preset(&id).ok_or_else(|| ApiError::UnknownId {
        path: format!("/vehicles/presets/{id}"),
        what: "vehicle preset",
        known: Preset::ALL
            .iter()
            .map(|p| p.id().to_string())
            .chain(all_presets().iter().map(|d| d.selector()))
            .collect(),
    })?;
    Ok(Json(vehicle_preset(&definition)))
}

/// A parameter's value, unit and source.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
pub(crate) struct PresetParameter {
    pub name: String,
    pub value: ParameterValue,
    pub unit: String,
    pub source: String,
    /// `sourced`: taken from the public source named (or computed from such values);
    /// `calibrated`: chosen against the paper's published results within the range `source`
    /// cites (docs/calc/calibrate_presets.py).
    pub basis: ValueBasisOut,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub(crate) enum ValueBasisOut {
    Sourced,
    Calibrated,
}

/// A number, or a name for `model` and `layout`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(untagged)]
pub(crate) enum ParameterValue {
    Number(f64),
    Name(String),
}

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
pub(crate) struct VehiclePreset {
    /// The name alone (`intercity`) selects the latest version.
    #[schema(example = "intercity")]
    pub id: String,
    pub version: u32,
    /// The name of exactly this version, as `model_parameters` echo it.
    #[schema(example = "intercity@2")]
    pub selector: String,
    /// Whether `id` alone selects this version.
    pub latest: bool,
    pub description: String,
    /// The case of the paper's Table 3 it stands for.
    pub paper_case: String,
    pub parameters: Vec<PresetParameter>,
}

/// An unevenness preset.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
pub(crate) struct UnevennessPreset {
    pub id: String,
    pub description: String,
    pub source: String,
    /// Wavelengths covered, m.
    pub wavelength_range_m: [f64; 2],
}

#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
pub(crate) struct VehiclePresets {
    pub vehicles: Vec<VehiclePreset>,
    pub track_unevenness: Vec<UnevennessPreset>,
    pub wheel_roughness: Vec<UnevennessPreset>,
}
