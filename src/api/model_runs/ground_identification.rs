//! Grounds identified from measured TM_L, through the cache, within the request's budget.

use std::sync::Arc;

use crate::api::http::limits::{ModelWorkAnswer, RefusalAnswer};
use crate::domain::ground_identification::{
    Identification, IdentifyFailure, estimated_seconds, identify, plan,
};

use crate::api::http::problem::{ApiError, FieldError};
use crate::api::input::ground_identification::parse::ParsedIdentify;
use crate::api::model_runs::ModelCost;
use crate::machinery::model_budget::ModelBudget;
use crate::machinery::model_cache::ModelCache;

/// What identifying `parsed` would cost now: nothing when it is cached.
pub(crate) fn uncached_identification(parsed: &ParsedIdentify, cache: &ModelCache) -> ModelCost {
    if cache.has_ground_identification(&parsed.cache_key) {
        ModelCost::NONE
    } else {
        ModelCost {
            seconds: estimated_seconds(&parsed.problem),
            frequencies: plan(&parsed.problem).2,
        }
    }
}

/// The identification of `parsed` from the cache, or computed within `budget` (admitted
/// here, `pointer` naming where the site was given): a passed deadline is a timeout, a best fit
/// whose band average the model cannot compute a 422 at `pointer`.
pub fn identified(
    parsed: &ParsedIdentify,
    cache: &ModelCache,
    budget: &ModelBudget,
    pointer: &str,
) -> Result<(Arc<Identification>, bool), ApiError> {
    let estimate = uncached_identification(parsed, cache).seconds;
    let claim = budget.admit(estimate).map_err(|refusal| {
        refusal.at(pointer, |reason| {
            format!(
                "identifying this ground: {reason}; send it as a job (`Prefer: respond-async`), \
                 whose time limit is its own"
            )
        })
    })?;
    let (found, hit) = cache.ground_identification(parsed.cache_key.clone(), || {
        identify(&parsed.problem, budget.threads, budget.deadline()).map_err(
            |failure| match failure {
                IdentifyFailure::Stopped => budget.timeout(),
                IdentifyFailure::FitNotComputable => ApiError::invalid(vec![FieldError::new(
                    pointer,
                    "the best-fitting ground's band-averaged TM_L is not finite, though its \
                 centre-frequency TM_L is: narrow `bounds` away from the extremes, or leave out \
                 the highest bands",
                )]),
            },
        )
    })?;
    if !hit {
        claim.completed();
    }
    Ok((found, hit))
}
