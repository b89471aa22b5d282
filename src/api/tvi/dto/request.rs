//! The body of `POST /tvi`.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::api::http::negotiation::AnswerFormat;
use crate::api::http::problem::ApiError;
use crate::api::input::assessment::BandPolicy;
use crate::api::input::assessment::Mean;
use crate::api::input::assessment::Thresholds;
use crate::api::input::csv_text::{Decimal, Delimiter};
use crate::api::input::parser::Plausibility;
use crate::api::input::site::dto::SiteInput;
use crate::api::input::spectrum::Spectrum;
use crate::api::input::transposition::dto::{MeasurementSite, TranspositionInput};
use crate::api::input::vehicles::Vehicle;
use std::collections::BTreeMap;

/// Vehicles to compare, each with measurements or a force density, and how to weight them.
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct TviRequest {
    /// At least one vehicle; ids unique.
    pub vehicles: Vec<Vehicle>,
    /// Id of the vehicle the others are compared with; default the first vehicle.
    #[serde(default)]
    pub reference_vehicle: Option<String>,
    /// Weighting profile: `nominal` (its latest version) or `nominal@1`. Default `nominal`.
    /// Not together with `weighting`.
    #[serde(default)]
    #[schema(example = "nominal")]
    pub profile: Option<String>,
    /// Weighting functions supplied by the caller instead of a profile; the response names the
    /// profile `custom`. Each spectrum's bands are that indicator's range.
    #[serde(default)]
    pub weighting: Option<Weighting>,
    /// A site of the caller's own (track, ground, distance, building terms) instead of a named
    /// profile: its profile is computed with the track–ground model on demand (seconds) and
    /// cached; the response names it `site` with the parameters used.
    #[serde(default)]
    pub site: Option<SiteInput>,
    /// The sites where vehicles were measured, by id (1 to 10; each measurement names its
    /// `site`): their tracks, and their grounds given or identified from their TM_L.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sites: Option<BTreeMap<String, MeasurementSite>>,
    /// Compare vehicles measured at different sites as at one (method §6): each measurement's
    /// force density is corrected by L_F,model(to) − L_F,model(its site) of its vehicle's
    /// `transposition_model`; the TVIs, classes and ranks are then the transposed ones, and
    /// `transposition` in the answer gives the TVIs as measured, the corrections and the sites.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transposition: Option<TranspositionInput>,
    #[serde(default)]
    pub band_policy: BandPolicy,
    #[serde(default)]
    pub mean: Mean,
    /// Classification thresholds; defaults 1.0 dB (vibration) and 1.5 dB (noise).
    #[serde(default)]
    pub thresholds_db: Option<Thresholds>,
    /// How much the answer holds (default `full`); also the query parameter `detail`, which
    /// must then agree.
    #[serde(default)]
    pub detail: Option<Detail>,
    /// `refuse` (default): a velocity level, transfer mobility or force density outside its
    /// plausible range (docs/api.md, "Plausible input") is a 422 naming the likely cause;
    /// `warn`: computed, with an `implausible_input` warning.
    #[serde(default)]
    pub plausibility: Plausibility,
    /// For the report (`Accept: text/html`) of a tender or project file: shown under its title
    /// and in its running header; no part of any computation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub project: Option<ProjectInput>,
}

/// Which project or tender a report belongs to: each text at most 200 characters, on one line.
#[derive(Clone, Debug, Default, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ProjectInput {
    /// The project's or tender's name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = "Rolling stock for the S-Bahn Rhein-Ruhr, lot 2")]
    pub name: Option<String>,
    /// The tender's or file's reference.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = "2027/S 014-038217")]
    pub reference: Option<String>,
    /// For whom the report is made.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub client: Option<String>,
    /// Who made it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub prepared_by: Option<String>,
}

impl ProjectInput {
    /// Its texts given, in order: (name in the report, pointer, text).
    pub(crate) fn texts(&self) -> Vec<(&'static str, &'static str, &str)> {
        [
            ("Project", "/project/name", &self.name),
            ("Reference", "/project/reference", &self.reference),
            ("Client", "/project/client", &self.client),
            ("Prepared by", "/project/prepared_by", &self.prepared_by),
        ]
        .into_iter()
        .filter_map(|(name, pointer, text)| Some((name, pointer, text.as_deref()?)))
        .collect()
    }
}

/// `full`: everything. `standard`: everything but the per-band statistics of each vehicle's
/// measurements. `summary`: per vehicle id, label, TVIs, ΔTVI, classes and ranks, and the
/// rankings.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum Detail {
    Summary,
    Standard,
    #[default]
    Full,
}

/// The query parameters of `POST /tvi`. Besides `detail`, they are the options of a `text/csv`
/// body (which has no room for them); a JSON body gives them in itself.
#[derive(Clone, Debug, Default, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub(crate) struct TviQuery {
    /// How much the answer holds: `summary`, `standard` or `full` (default).
    pub detail: Option<Detail>,
    /// With `Accept: image/svg+xml`: `force_densities` (default, the paper's Figure 4) or
    /// `weightings`, the W_F,1 and W_F,2 the vehicles were weighted with (its Figure 1) — the
    /// only picture of a `site` profile or a custom `weighting`, which `GET /profiles/{id}`
    /// does not know.
    #[param(inline)]
    pub figure: Option<Figure>,
    /// CSV bodies only: the weighting profile, e.g. `nominal@1` (default `nominal`).
    pub profile: Option<String>,
    /// CSV bodies only: the id of the reference vehicle (default the first).
    pub reference_vehicle: Option<String>,
    /// CSV bodies only: `strict` (default) or `common`.
    pub band_policy: Option<BandPolicy>,
    /// CSV bodies only: `arithmetic` (default) or `energetic`.
    pub mean: Option<Mean>,
    /// CSV bodies only: rows of bands outside 1–315 Hz (analysers export 0.8–20,000 Hz) are
    /// `refuse`d (default: 422 at their line) or `ignore`d (left out, and said so in `notes`).
    #[param(inline)]
    pub outside_bands: Option<OutsideBands>,
    /// CSV bodies only: `refuse` (default) or `warn` for spectra outside their plausible ranges.
    #[param(inline)]
    pub plausibility: Option<Plausibility>,
    /// CSV bodies only: `comma`, `semicolon` or `tab` between cells (default: the one the
    /// header line uses most of).
    #[param(inline)]
    pub delimiter: Option<Delimiter>,
    /// CSV bodies only: `point` or `comma` (default: a point, and also a comma when cells are
    /// not separated by commas, as European spreadsheets write them).
    #[param(inline)]
    pub decimal: Option<Decimal>,
    /// CSV bodies only: the report's `project.name` (a JSON body gives `project` in itself).
    pub project_name: Option<String>,
    /// CSV bodies only: the report's `project.reference`.
    pub project_reference: Option<String>,
}

impl TviQuery {
    /// A 400 at `/query/{name}` for an option of CSV bodies given with a JSON body (which gives
    /// it in itself), or for `figure` with an answer that is no picture: refused before any
    /// work (a job's included).
    pub fn check(&self, csv_body: bool, format: AnswerFormat) -> Result<(), ApiError> {
        if self.figure.is_some() && format != AnswerFormat::Svg {
            return Err(ApiError::WrongType {
                detail: "query parameter figure chooses the picture of Accept: image/svg+xml"
                    .into(),
                pointer: "/query/figure".into(),
            });
        }
        match self.csv_only_parameter() {
            Some(name) if !csv_body => Err(ApiError::WrongType {
                detail: format!(
                    "query parameter {name} is an option of text/csv bodies; a JSON body gives it in itself"
                ),
                pointer: format!("/query/{name}"),
            }),
            _ => Ok(()),
        }
    }

    /// The first parameter given that only a CSV body may take.
    pub(crate) fn csv_only_parameter(&self) -> Option<&'static str> {
        [
            ("profile", self.profile.is_some()),
            ("reference_vehicle", self.reference_vehicle.is_some()),
            ("band_policy", self.band_policy.is_some()),
            ("mean", self.mean.is_some()),
            ("outside_bands", self.outside_bands.is_some()),
            ("plausibility", self.plausibility.is_some()),
            ("delimiter", self.delimiter.is_some()),
            ("decimal", self.decimal.is_some()),
            ("project_name", self.project_name.is_some()),
            ("project_reference", self.project_reference.is_some()),
        ]
        .into_iter()
        .find_map(|(name, given)| given.then_some(name))
    }
}

/// Which figure an `Accept: image/svg+xml` answer draws.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub(crate) enum Figure {
    #[default]
    ForceDensities,
    Weightings,
}

/// What to do with CSV rows of bands outside the service's 1–315 Hz.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub(crate) enum OutsideBands {
    #[default]
    Refuse,
    Ignore,
}

/// W_F,1 and W_F,2 in the references of the method (§2).
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Weighting {
    /// W_F,1 in dB re 5e-8 (m/s)/(N/m^0.5).
    pub vibration: Spectrum,
    /// W_F,2 in dB re 2e-5 Pa/(N/m^0.5).
    pub noise: Spectrum,
}
