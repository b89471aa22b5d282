//! The model runs of a parsed `POST /tvi`: its site profile and its `model` vehicles.

use std::sync::Arc;

use crate::api::http::limits::RefusalAnswer;
use crate::domain::assessment::Vehicle;
use crate::domain::profile::{WeightingProfile, WeightingSet};

use crate::api::http::problem::{ApiError, FieldError};
use crate::api::input::site::dto::SiteInput;
use crate::api::input::vehicle_model::dto::VehicleModelUsed;
use crate::api::input::vehicles::ParsedVehicle;
use crate::api::input::warning::Warning;
use crate::api::model_runs::ModelCost;
use crate::api::model_runs::ProfileSources;
use crate::api::model_runs::receptance::uncached_receptance;
use crate::api::model_runs::site_profile::{site_profile, site_profile_cached};
use crate::api::model_runs::vehicles::vehicles_on_site;
use crate::api::tvi::parse::{AssessmentChoices, PendingTviRequest, PendingWeighting};
use crate::api::tvi::transposition::{TranspositionRun, transpose};
use crate::domain::progress::announced;
use crate::machinery::model_budget::ModelBudget;
use crate::machinery::model_cache::ModelCache;

/// Where the weighting of an assessment comes from.
// One per request: its size does not matter.
#[allow(clippy::large_enum_variant)]
pub(crate) enum WeightingChoice<'p> {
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
pub(crate) struct ParsedTviRequest<'p> {
    pub vehicles: Vec<Vehicle>,
    /// Warnings found while parsing, each with a pointer under `/vehicles/{i}`.
    pub notes: Vec<Warning>,
    pub weighting: WeightingChoice<'p>,
    pub choices: AssessmentChoices,
    /// Per vehicle: the parameters a `model` vehicle's force density was predicted with.
    pub model_parameters: Vec<Option<VehicleModelUsed>>,
    /// With `transposition`: what it did, and the vehicles as measured.
    pub transposition: Option<TranspositionRun>,
}

/// Runs what a parsed `POST /tvi` still needs: the site profile (from the cache, or computed
/// after the site's TM_L and, for model vehicles, its rail receptance are admitted together)
/// and the force density of every `model` vehicle.
pub(crate) fn run_models<'p>(
    pending: PendingTviRequest<'p>,
    sources: ProfileSources<'p>,
) -> Result<ParsedTviRequest<'p>, ApiError> {
    let budget = sources.model_budget;
    let (total, transposing) = uncached_cost(&pending, sources.model_cache);
    let claim = if total.seconds > 0.0 {
        let pointer = if transposing.seconds > 0.0 {
            "/sites"
        } else {
            "/site"
        };
        Some(
            budget
                .admit(total.seconds)
                .map_err(|refusal| refusal.at(pointer, |reason| reason))?,
        )
    } else {
        None
    };
    let budget = &match claim {
        Some(_) => budget.admitted(),
        None => budget.clone(),
    };
    // The whole plan announced before the first stage starts: a job's progress never goes back.
    let parsed = announced(total.frequencies, || run_stages(pending, sources, budget))?;
    if let Some(claim) = claim {
        claim.completed();
    }
    Ok(parsed)
}

/// What a parsed request's model stages would cost now: the site profile (a cached one, in
/// memory or the persistent store, costs milliseconds: neither admitted nor taught to the
/// ledger's pace as if it had been computed), its rail receptance for model vehicles, and the
/// transposition's sites; the whole, and the transposition's part.
fn uncached_cost(pending: &PendingTviRequest<'_>, cache: &ModelCache) -> (ModelCost, ModelCost) {
    let mut total = ModelCost::NONE;
    if let PendingWeighting::Site(site) = &pending.weighting {
        if pending.has_models() {
            total += uncached_receptance(&site.model, cache);
        }
        if !site_profile_cached(site, cache) {
            total += ModelCost {
                seconds: site.model.estimated_seconds(site.distance_m),
                frequencies: site.model.planned_frequencies(),
            };
        }
    }
    if let PendingWeighting::Profile(profile) = &pending.weighting
        && let Some(site) = &profile.site
        && pending.has_models()
    {
        // The named profile's site's receptance is admitted where it runs (its own request
        // when it is the only model work); its frequencies belong to the plan all the same.
        total.frequencies += uncached_receptance(site, cache).frequencies;
    }
    let transposing =
        (pending.transposition.as_ref()).map_or(ModelCost::NONE, |t| t.uncached(cache));
    (total + transposing, transposing)
}

/// The stages in their order: the site profile, the model vehicles, the transposition.
fn run_stages<'p>(
    pending: PendingTviRequest<'p>,
    sources: ProfileSources<'p>,
    budget: &ModelBudget,
) -> Result<ParsedTviRequest<'p>, ApiError> {
    let weighting = match pending.weighting {
        PendingWeighting::Profile(profile) => WeightingChoice::Profile(profile),
        PendingWeighting::Custom(set) => WeightingChoice::Custom(set),
        PendingWeighting::Site(site) => {
            let (profile, echo) = site_profile(&site, "/site", sources.model_cache, budget)?;
            WeightingChoice::Site {
                profile,
                echo: Box::new(echo),
            }
        }
    };
    let mut model_parameters = vec![None; pending.vehicles.len()];
    let mut vehicles = predict_models(
        &pending.vehicles,
        &weighting,
        sources,
        budget,
        &mut model_parameters,
    )?;
    let transposition = match pending.transposition {
        None => None,
        Some(transposition) => Some(transpose(
            transposition,
            &mut vehicles,
            sources.catalogue,
            sources.model_cache,
            budget,
        )?),
    };
    Ok(ParsedTviRequest {
        model_parameters,
        vehicles,
        notes: pending.notes,
        weighting,
        choices: pending.choices,
        transposition,
    })
}

/// The vehicles with every `model` vehicle's force density predicted on the weighting's site
/// (identical models once), or the errors of those that cannot be.
fn predict_models(
    vehicles: &[ParsedVehicle],
    weighting: &WeightingChoice<'_>,
    sources: ProfileSources<'_>,
    budget: &ModelBudget,
    model_parameters: &mut [Option<VehicleModelUsed>],
) -> Result<Vec<Vehicle>, ApiError> {
    let Some(first_model) = vehicles
        .iter()
        .position(|v| matches!(v, ParsedVehicle::Model(_)))
    else {
        return vehicles_on_site(
            vehicles,
            None,
            sources.model_cache,
            budget,
            model_parameters,
        );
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
        vehicles,
        Some((site, &pointer)),
        sources.model_cache,
        budget,
        model_parameters,
    )
}
