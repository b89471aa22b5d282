//! A site's rail receptance for the vehicle model (through the cache) and the force densities
//! predicted with it.

use crate::api::http::limits::{ModelWorkAnswer, RefusalAnswer};
use crate::api::http::problem::ApiError;
use crate::api::http::problem::FieldError;
use crate::api::input::site::echo::site_echo;
use crate::api::input::vehicle_model::parse::ParsedVehicleModel;
use crate::api::model_runs::ModelCost;
use crate::domain::interaction::BandForces;
use crate::domain::interaction::predict_forces;
use crate::domain::profile::SiteModel;
use crate::domain::profile::profile_bands;
use crate::domain::reference::ForceDensity;
use crate::domain::spectrum::BandSpectrum;
use crate::domain::track_ground::DeadlinePassed;
use crate::domain::track_ground::Discretisation;
use crate::domain::track_ground::RailReceptanceTable;
use crate::machinery::model_budget::ModelBudget;
use crate::machinery::model_cache::ModelCache;
use std::sync::Arc;

/// What identical sites are recognised by in the receptance cache.
fn receptance_key(model: &SiteModel) -> String {
    let echo = crate::api::input::site::dto::SiteInput {
        distance_m: None,
        ..site_echo(model, 0.0)
    };
    serde_json::to_string(&echo).expect("site parameters serialise")
}

/// What a site's rail receptance table would cost, nothing when it is cached.
pub(crate) fn uncached_receptance(model: &SiteModel, cache: &ModelCache) -> ModelCost {
    if model.site.track.rail().is_none() || cache.has_rail_receptance(&receptance_key(model)) {
        return ModelCost::NONE;
    }
    ModelCost {
        seconds: model.site.estimated_receptance_seconds(
            &profile_bands(),
            model.averaging,
            &Discretisation::default(),
        ),
        frequencies: model.planned_frequencies(),
    }
}

/// The site's rail receptance table over the profile bands, from the cache or computed within
/// the budget (refused up front when estimated to outlast it), with whether it was cached.
/// `site_pointer` is where a site without a track is reported.
pub fn rail_receptance_table(
    model: &SiteModel,
    cache: &ModelCache,
    budget: &ModelBudget,
    site_pointer: &str,
) -> Result<(Arc<RailReceptanceTable>, bool), ApiError> {
    let bands = profile_bands();
    let disc = Discretisation::default();
    let no_track = || {
        ApiError::invalid(vec![FieldError::new(
            site_pointer,
            "a vehicle needs a track to run on: this site has track `none`",
        )])
    };
    if model.site.track.rail().is_none() {
        return Err(no_track());
    }
    let key = receptance_key(model);
    // A cached table costs nothing: no refusal for it, whatever is left of the budget.
    if let Some(table) = cache.cached_rail_receptance(&key) {
        return Ok((table, true));
    }
    let claim = budget
        .admit(
            model
                .site
                .estimated_receptance_seconds(&bands, model.averaging, &disc),
        )
        .map_err(|refusal| refusal.at(site_pointer, |reason| reason))?;
    let deadline = budget.deadline();
    let (table, hit) = cache.rail_receptance(key, || {
        model
            .site
            .rail_receptance_table(&bands, model.averaging, &disc, budget.threads, deadline)
            .map_err(|DeadlinePassed| budget.timeout())?
            .ok_or_else(no_track)
    })?;
    if !hit {
        claim.completed();
    }
    Ok((table, hit))
}

/// A model's predicted force density on a site's receptance table; a band the model could not
/// make finite is an error at `pointer`, never a NaN in a 200.
pub(crate) fn predicted_force_density(
    model: &ParsedVehicleModel,
    table: &RailReceptanceTable,
    pointer: &str,
) -> Result<BandSpectrum<ForceDensity>, ApiError> {
    let forces = predict_forces(&model.vehicle, model.speed_m_s, &model.unevenness, table)
        .map_err(|e| {
            ApiError::invalid(vec![FieldError::new(
                &model.unevenness_pointer,
                e.to_string(),
            )])
        })?;
    ensure_finite(&forces, pointer)?;
    Ok(BandSpectrum::from_canonical(
        forces.iter().map(|b| (b.band, b.force_density_db)),
    ))
}

/// A finite level in every band, or an error naming the bands that are not (never a NaN in a
/// 200).
pub(crate) fn ensure_finite(forces: &[BandForces], pointer: &str) -> Result<(), ApiError> {
    let bad: Vec<String> = forces
        .iter()
        .filter(|b| {
            !(b.force_density_db.is_finite() && b.axle_force_db.iter().all(|l| l.is_finite()))
        })
        .map(|b| b.band.to_string())
        .collect();
    if bad.is_empty() {
        Ok(())
    } else {
        Err(ApiError::invalid(vec![FieldError::new(
            pointer,
            format!("the model gives no finite force at {}", bad.join(", ")),
        )]))
    }
}
