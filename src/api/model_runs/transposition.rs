//! The model runs of a transposition (method §6): each measurement site's ground (given, or
//! identified from its TM_L through the cache), its rail receptance, and the correction
//! L_F,model(to) − L_F,model(site) of a model vehicle.

use std::sync::Arc;

use crate::domain::bands::Band;
use crate::domain::ground::LayeredGround;
use crate::domain::ground_identification::Identification;
use crate::domain::profile::SiteModel;
use crate::domain::track_ground::{BandAveraging, RailReceptanceTable, Site};
use crate::machinery::model_cache::ModelCache;

use crate::api::http::problem::ApiError;
use crate::api::input::transposition::parse::{GroundSource, ParsedMeasurementSite};
use crate::api::input::vehicle_model::parse::ParsedVehicleModel;
use crate::api::model_runs::ModelCost;
use crate::api::model_runs::ground_identification::{identified, uncached_identification};
use crate::api::model_runs::receptance::{
    predicted_force_density, rail_receptance_table, uncached_receptance,
};
use crate::machinery::model_budget::ModelBudget;

/// A site as the models saw it: its ground, how it was identified, its rail receptance.
pub struct SiteRun {
    pub model: SiteModel,
    /// With whether it came from the cache.
    pub identification: Option<(Arc<Identification>, bool)>,
    pub receptance: Arc<RailReceptanceTable>,
    pub receptance_cached: bool,
}

fn site_model(site: &ParsedMeasurementSite, ground: LayeredGround) -> SiteModel {
    SiteModel {
        site: Site {
            track: site.track,
            ground,
            coupling: site.coupling,
        },
        averaging: BandAveraging::default(),
    }
}

/// What a site would cost now: its identification and its rail receptance (for a ground still
/// to identify, estimated on the ground at the middle of the bounds), nothing for what is cached.
pub(crate) fn uncached_site(site: &ParsedMeasurementSite, cache: &ModelCache) -> ModelCost {
    match &site.ground {
        GroundSource::Given(ground) => {
            uncached_receptance(&site_model(site, ground.clone()), cache)
        }
        GroundSource::Identify(parsed) => {
            let identification = uncached_identification(parsed, cache);
            let middle = vec![0.5; parsed.problem.parameterisation.dimension()];
            let receptance = match parsed.problem.parameterisation.ground(&middle) {
                Ok(ground) if identification.frequencies > 0 => {
                    uncached_receptance(&site_model(site, ground), cache)
                }
                _ => ModelCost::NONE,
            };
            identification + receptance
        }
    }
}

/// The site's ground and rail receptance, from the cache or computed within `budget`.
pub(crate) fn run_site(
    site: &ParsedMeasurementSite,
    cache: &ModelCache,
    budget: &ModelBudget,
) -> Result<SiteRun, ApiError> {
    let (ground, identification) = match &site.ground {
        GroundSource::Given(ground) => (ground.clone(), None),
        GroundSource::Identify(parsed) => {
            let pointer = format!("{}/line_transfer_mobilities", site.pointer);
            let (found, cached) = identified(parsed, cache, budget, &pointer)?;
            (found.ground.clone(), Some((found, cached)))
        }
    };
    let model = site_model(site, ground);
    let (receptance, receptance_cached) =
        rail_receptance_table(&model, cache, budget, &format!("{}/track", site.pointer))?;
    Ok(SiteRun {
        model,
        identification,
        receptance,
        receptance_cached,
    })
}

/// L_F,model(to) − L_F,model(at) per band, dB: what a force density measured at `at` is
/// corrected by to stand for `to`.
pub(crate) fn correction(
    model: &ParsedVehicleModel,
    at: &RailReceptanceTable,
    to: &RailReceptanceTable,
    pointer: &str,
) -> Result<Vec<(Band, f64)>, ApiError> {
    let at_site = predicted_force_density(model, at, pointer)?;
    let at_target = predicted_force_density(model, to, pointer)?;
    Ok(at_target
        .iter()
        .filter_map(|(band, level)| Some((band, level - at_site.get(band)?)))
        .collect())
}
