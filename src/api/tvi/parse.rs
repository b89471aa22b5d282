//! `POST /tvi` parsed into domain terms, every offending field collected with its JSON pointer;
//! the models it needs run later (`models`).

use crate::domain::assessment::BandPolicy;
use crate::domain::classification::Threshold;
use crate::domain::force_density::MeanKind;
use crate::domain::indicator::PerIndicator;
use crate::domain::profile::{ProfileCatalogue, WeightingProfile, WeightingSet};

use crate::api::http::limits::RequestLimits;
use crate::api::http::problem::ApiError;
use crate::api::input::parser::Parser;
use crate::api::input::site::parse::{self as site, ParsedSite};
use crate::api::input::vehicles::ParsedVehicle;
use crate::api::input::warning::Warning;
use crate::api::tvi::dto::request::TviRequest;
use crate::api::tvi::transposition::{PendingTransposition, parse_transposition};
use crate::machinery::model_budget::ModelBudget;

/// Most `model` vehicles in one `POST /tvi`: each takes a few milliseconds once the site's
/// receptance is known; identical ones are computed once.
pub(crate) const MAX_MODEL_VEHICLES: usize = 200;

/// Where the weighting of a parsed request will come from: a site is described here and
/// computed (or taken from the cache) only when the request runs.
// One per request: its size does not matter.
#[allow(clippy::large_enum_variant)]
pub(crate) enum PendingWeighting<'p> {
    Profile(&'p WeightingProfile),
    Custom(WeightingSet),
    Site(Box<ParsedSite>),
}

/// A `POST /tvi` request parsed into domain terms, before any model runs: a site profile and
/// the force densities of `model` vehicles are still to be computed.
pub(crate) struct PendingTviRequest<'p> {
    pub vehicles: Vec<ParsedVehicle>,
    /// Warnings found while parsing, each with a pointer under `/vehicles/{i}`.
    pub notes: Vec<Warning>,
    pub weighting: PendingWeighting<'p>,
    pub choices: AssessmentChoices,
    pub transposition: Option<PendingTransposition>,
}

/// What a request asks of the assessment besides its vehicles and weighting.
pub(crate) struct AssessmentChoices {
    pub reference_vehicle: usize,
    pub band_policy: BandPolicy,
    pub mean: MeanKind,
    pub thresholds: PerIndicator<Threshold>,
}

impl PendingTviRequest<'_> {
    pub(crate) fn has_models(&self) -> bool {
        self.vehicles
            .iter()
            .any(|v| matches!(v, ParsedVehicle::Model(_)))
    }
}

/// Parses a `POST /tvi` request against `catalogue`, collecting every error at its pointer. No
/// model runs here; time-history records are analysed within `analysis_budget`.
pub(crate) fn parse_tvi_request<'p>(
    request: &TviRequest,
    catalogue: &'p ProfileCatalogue,
    analysis_budget: &ModelBudget,
    limits: RequestLimits,
) -> Result<PendingTviRequest<'p>, ApiError> {
    let mut parser = Parser::with_budget(analysis_budget);
    parser.plausibility = request.plausibility;
    // Limits first: a request over them is refused before any work is done on it.
    check_limits(&mut parser, request, limits);
    if parser.error_count() > 0 {
        return Err(parser.into_error());
    }

    if request.vehicles.is_empty() {
        parser.error("/vehicles", "must hold at least one vehicle");
    }
    parser.unique_ids(request.vehicles.iter().map(|v| v.id.as_str()), "/vehicles");
    parser.bounded_labels(
        request.vehicles.iter().map(|v| v.label.as_deref()),
        "/vehicles",
    );
    for (_, pointer, text) in request.project.iter().flat_map(|p| p.texts()) {
        parser.bounded_text(text, pointer);
    }
    let vehicles: Vec<Option<ParsedVehicle>> = request
        .vehicles
        .iter()
        .enumerate()
        .map(|(index, vehicle)| parser.vehicle(vehicle, &format!("/vehicles/{index}")))
        .collect();
    if let Some(timeout) = parser.timeout() {
        return Err(timeout);
    }

    let reference_vehicle = parser.reference_vehicle(
        request.reference_vehicle.as_deref(),
        request.vehicles.iter().map(|v| v.id.as_str()),
    );
    let weighting = weighting(&mut parser, request, catalogue);
    let thresholds = parser.thresholds(request.thresholds_db);
    let transposition = parse_transposition(&mut parser, request, reference_vehicle);

    // A model vehicle needs a track to run on: say so before computing a site without one.
    let models_given = vehicles
        .iter()
        .any(|v| matches!(v, Some(ParsedVehicle::Model(_))));
    if let Some(PendingWeighting::Site(site)) = &weighting
        && models_given
        && site.model.site.track.rail().is_none()
    {
        parser.error(
            "/site/track",
            "model vehicles need a track to run on: this site has track `none`",
        );
    }

    let vehicles: Option<Vec<ParsedVehicle>> = vehicles.into_iter().collect();
    let parsed = match (vehicles, reference_vehicle, weighting, transposition) {
        (Some(vehicles), Some(reference_vehicle), Some(weighting), Some(transposition)) => {
            Some(PendingTviRequest {
                vehicles,
                notes: std::mem::take(&mut parser.notes),
                weighting,
                transposition,
                choices: AssessmentChoices {
                    reference_vehicle,
                    band_policy: request.band_policy.into(),
                    mean: request.mean.into(),
                    thresholds,
                },
            })
        }
        _ => None,
    };
    parser.finish(parsed)
}

/// The request's limits on vehicles, model vehicles and measurements.
fn check_limits(parser: &mut Parser, request: &TviRequest, limits: RequestLimits) {
    let measurements: usize = request
        .vehicles
        .iter()
        .map(|v| v.measurements.as_ref().map_or(0, Vec::len))
        .sum();
    if request.vehicles.len() > limits.max_vehicles {
        parser.error(
            "/vehicles",
            format!(
                "{} vehicles exceed the limit of {} per request (--max-vehicles)",
                request.vehicles.len(),
                limits.max_vehicles
            ),
        );
    }
    let models = request
        .vehicles
        .iter()
        .filter(|v| v.model.is_some())
        .count();
    if models > MAX_MODEL_VEHICLES {
        parser.error(
            "/vehicles",
            format!("{models} model vehicles exceed the limit of {MAX_MODEL_VEHICLES} per request"),
        );
    }
    if measurements > limits.max_measurements {
        parser.error(
            "/vehicles",
            format!("{measurements} measurements exceed the limit of {} per request (--max-measurements)", limits.max_measurements),
        );
    }
}

/// The weighting the request names: a profile of `catalogue` (nominal when none is given), a
/// custom weighting, or a site to compute.
fn weighting<'p>(
    parser: &mut Parser,
    request: &TviRequest,
    catalogue: &'p ProfileCatalogue,
) -> Option<PendingWeighting<'p>> {
    let alternatives = [
        request.profile.is_some(),
        request.weighting.is_some(),
        request.site.is_some(),
    ];
    match (&request.profile, &request.weighting) {
        _ if alternatives.iter().filter(|&&given| given).count() > 1 => {
            let pointer = if request.site.is_some() {
                "/site"
            } else {
                "/weighting"
            };
            parser.error(
                pointer,
                "profile, weighting and site are alternatives: give one of them",
            );
            None
        }
        _ if request.site.is_some() => request
            .site
            .as_ref()
            .and_then(|given| site::site(parser, given, "/site"))
            .map(|site| PendingWeighting::Site(Box::new(site))),
        (_, Some(weighting)) => {
            let vibration = parser.spectrum(&weighting.vibration, "/weighting/vibration");
            let noise = parser.spectrum(&weighting.noise, "/weighting/noise");
            match (vibration, noise) {
                (Some(vibration), Some(noise)) => {
                    Some(PendingWeighting::Custom(WeightingSet { vibration, noise }))
                }
                _ => None,
            }
        }
        (selector, None) => {
            let selector = selector.as_deref().unwrap_or("nominal");
            let profile = catalogue.resolve(selector);
            if profile.is_none() {
                parser.error(
                    "/profile",
                    format!(
                        "unknown profile \"{selector}\"; known: {}",
                        catalogue.selectors().join(", ")
                    ),
                );
            }
            profile.map(PendingWeighting::Profile)
        }
    }
}
