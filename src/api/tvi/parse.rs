//! Parsing API requests into validated domain types, collecting every offending field with its
//! JSON pointer (parse, don't validate).

use std::sync::Arc;

use crate::domain::assessment::{BandPolicy, Vehicle};
use crate::domain::classification::Threshold;
use crate::domain::force_density::MeanKind;
use crate::domain::indicator::PerIndicator;
use crate::domain::profile::{SiteProfileError, WeightingProfile, WeightingSet, site_profile};

use crate::api::http::limits::{BudgetRefusal, ModelBudget, RequestLimits};
use crate::api::http::problem::{ApiError, FieldError};
use crate::api::input::parser::Parser;
use crate::api::input::site::dto::SiteInput;
use crate::api::input::vehicle_model::dto::VehicleModelUsed;
use crate::api::input::vehicles::ParsedVehicle;
use crate::api::input::warning::Warning;
use crate::api::model_runs::ProfileSources;
use crate::api::model_runs::receptance::uncached_receptance_seconds;
use crate::api::model_runs::vehicles::vehicles_on_site;
use crate::api::tvi::request::TviRequest;

/// Where the weighting of an assessment comes from.
// One per request: its size does not matter.
#[allow(clippy::large_enum_variant)]
pub enum WeightingChoice<'p> {
    Profile(&'p WeightingProfile),
    Custom(WeightingSet),
    /// A site profile computed (or cached) for the request, with its parameters as used.
    Site {
        profile: Arc<WeightingProfile>,
        echo: Box<SiteInput>,
    },
}

impl WeightingChoice<'_> {
    pub fn weighting(&self) -> &WeightingSet {
        match self {
            WeightingChoice::Profile(profile) => &profile.weighting,
            WeightingChoice::Custom(set) => set,
            WeightingChoice::Site { profile, .. } => &profile.weighting,
        }
    }
}

/// A `POST /tvi` request in domain terms.
pub struct ParsedTviRequest<'p> {
    pub vehicles: Vec<Vehicle>,
    /// Warnings found while parsing, each with a pointer under `/vehicles/{i}`.
    pub notes: Vec<Warning>,
    pub reference_vehicle: usize,
    pub weighting: WeightingChoice<'p>,
    pub band_policy: BandPolicy,
    pub mean: MeanKind,
    pub thresholds: PerIndicator<Threshold>,
    /// Per vehicle: the parameters a `model` vehicle's force density was predicted with.
    pub model_parameters: Vec<Option<VehicleModelUsed>>,
}

/// Most `model` vehicles in one `POST /tvi`: each takes a few milliseconds once the site's
/// receptance is known; identical ones are computed once.
pub const MAX_MODEL_VEHICLES: usize = 200;

/// The vehicles with every `model` vehicle's force density predicted on the weighting's site
/// (identical models once), or the errors of those that cannot be.
fn predict_models(
    vehicles: Vec<Option<ParsedVehicle>>,
    weighting: &WeightingChoice<'_>,
    sources: ProfileSources<'_>,
    budget: &ModelBudget,
    model_parameters: &mut [Option<VehicleModelUsed>],
) -> Result<Option<Vec<Vehicle>>, ApiError> {
    let vehicles: Vec<ParsedVehicle> = match vehicles.into_iter().collect() {
        Some(vehicles) => vehicles,
        None => return Ok(None),
    };
    let Some(first_model) = vehicles
        .iter()
        .position(|v| matches!(v, ParsedVehicle::Model(_)))
    else {
        return vehicles_on_site(
            &vehicles,
            None,
            sources.model_cache,
            budget,
            model_parameters,
        )
        .map(Some);
    };
    let site = match weighting {
        WeightingChoice::Profile(profile) => profile.site.as_ref().ok_or_else(|| {
            format!(
                "profile {}@{} has no track (soil only) to predict a force density on; use \
                 profile nominal (version 4), nominal@3, nominal@2 or a site",
                profile.id, profile.version
            )
        }),
        WeightingChoice::Site { profile, .. } => profile
            .site
            .as_ref()
            .ok_or_else(|| "the site profile has no track model".to_string()),
        WeightingChoice::Custom(_) => Err("a custom weighting has no site to predict a force \
            density on; use a profile with a track (nominal, nominal@2) or a site"
            .to_string()),
    };
    let pointer = format!("/vehicles/{first_model}/model");
    let site = site.map_err(|detail| ApiError::invalid(vec![FieldError::new(&pointer, detail)]))?;
    vehicles_on_site(
        &vehicles,
        Some((site, &pointer)),
        sources.model_cache,
        budget,
        model_parameters,
    )
    .map(Some)
}

/// Parses a `POST /tvi` request against the profiles of `sources`; a site profile is computed
/// (or taken from the cache) only once everything else in the request is valid.
pub fn parse_tvi_request<'p>(
    request: &TviRequest,
    sources: ProfileSources<'p>,
    limits: RequestLimits,
) -> Result<ParsedTviRequest<'p>, ApiError> {
    let catalog = sources.catalog;
    let mut parser = Parser::with_budget(sources.model_budget);
    // Limits first: a request over them is refused before any work is done on it.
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
    if parser.error_count() > 0 {
        return Err(parser.finish::<()>(None).unwrap_err());
    }

    if request.vehicles.is_empty() {
        parser.error("/vehicles", "must hold at least one vehicle");
    }
    parser.unique_ids(request.vehicles.iter().map(|v| v.id.as_str()), "/vehicles");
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

    let alternatives = [
        request.profile.is_some(),
        request.weighting.is_some(),
        request.site.is_some(),
    ];
    let mut pending_site = None;
    let weighting = match (&request.profile, &request.weighting) {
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
        _ if request.site.is_some() => {
            pending_site = request.site.as_ref().and_then(|given| {
                crate::api::input::site::parse::site(&mut parser, given, "/site")
            });
            None
        }
        (_, Some(weighting)) => {
            let vibration = parser.spectrum(&weighting.vibration, "/weighting/vibration");
            let noise = parser.spectrum(&weighting.noise, "/weighting/noise");
            match (vibration, noise) {
                (Some(vibration), Some(noise)) => {
                    Some(WeightingChoice::Custom(WeightingSet { vibration, noise }))
                }
                _ => None,
            }
        }
        (selector, None) => {
            let selector = selector.as_deref().unwrap_or("nominal");
            let profile = catalog.resolve(selector);
            if profile.is_none() {
                parser.error(
                    "/profile",
                    format!(
                        "unknown profile \"{selector}\"; known: {}",
                        catalog.selectors().join(", ")
                    ),
                );
            }
            profile.map(WeightingChoice::Profile)
        }
    };

    let thresholds = parser.thresholds(request.thresholds_db);

    // A model vehicle needs a track to run on: say so before computing a site without one.
    let models_given = vehicles
        .iter()
        .any(|v| matches!(v, Some(ParsedVehicle::Model(_))));
    if models_given
        && pending_site
            .as_ref()
            .is_some_and(|site| site.model.site.track.rail().is_none())
    {
        parser.error(
            "/site/track",
            "model vehicles need a track to run on: this site has track `none`",
        );
    }

    // The costly part last, and only for an otherwise valid request that fits its budget: the
    // site's TM_L and, for model vehicles, its rail receptance, admitted together.
    let budget = sources.model_budget;
    let mut claim = None;
    if let Some(site) = pending_site.as_ref().filter(|_| parser.error_count() == 0) {
        let receptance = if models_given {
            uncached_receptance_seconds(&site.model, sources.model_cache)
        } else {
            0.0
        };
        match budget.admit(site.model.estimated_seconds(site.distance_m) + receptance) {
            Ok(admitted) => claim = Some(admitted),
            Err(BudgetRefusal::TooLong(reason)) => parser.error("/site", reason),
            Err(busy) => return Err(busy.at("/site", |reason| reason)),
        }
    }
    let budget = &match claim {
        Some(_) => budget.admitted(),
        None => budget.clone(),
    };
    let weighting = match pending_site {
        Some(site) if parser.error_count() == 0 => {
            let echo = site.profile_echo();
            let key = serde_json::to_string(&echo).expect("site parameters serialise");
            let deadline = budget.deadline();
            let computed = sources.model_cache.site_profile(key, || {
                site_profile(
                    &site.model,
                    site.distance_m,
                    &site.building,
                    site.wm_convention,
                    budget.threads,
                    deadline,
                )
            });
            match computed {
                Ok(profile) => Some(WeightingChoice::Site {
                    profile,
                    echo: Box::new(echo),
                }),
                Err(SiteProfileError::DeadlinePassed(_)) => return Err(budget.timeout()),
                Err(error) => {
                    parser.error("/site/building", error.to_string());
                    None
                }
            }
        }
        _ => weighting,
    };

    let mut model_parameters = vec![None; request.vehicles.len()];
    let vehicles = match (&weighting, parser.error_count()) {
        (Some(weighting), 0) => {
            predict_models(vehicles, weighting, sources, budget, &mut model_parameters)?
        }
        _ => None,
    };
    if let Some(claim) = claim {
        claim.completed();
    }
    let parsed = match (vehicles, reference_vehicle, weighting) {
        (Some(vehicles), Some(reference_vehicle), Some(weighting)) => Some(ParsedTviRequest {
            model_parameters,
            vehicles,
            notes: std::mem::take(&mut parser.notes),
            reference_vehicle,
            weighting,
            band_policy: request.band_policy.into(),
            mean: request.mean.into(),
            thresholds,
        }),
        _ => None,
    };
    parser.finish(parsed)
}
