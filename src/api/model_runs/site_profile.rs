//! Site profiles: the weighting of a site given in a request, from the cache or computed.

use std::sync::Arc;

use crate::api::http::limits::ModelWorkAnswer;
use crate::domain::profile::{
    SiteProfileError, WeightingProfile, site_profile as compute_site_profile,
};

use crate::api::http::problem::{ApiError, FieldError};
use crate::api::input::site::dto::SiteInput;
use crate::api::input::site::parse::ParsedSite;
use crate::machinery::model_budget::ModelBudget;
use crate::machinery::model_cache::ModelCache;

/// What identical site profiles are recognised by in the cache.
fn profile_key(echo: &SiteInput) -> String {
    serde_json::to_string(echo).expect("site parameters serialise")
}

/// Whether the profile of `site` is cached, in memory or (by a look, not a read) in the store.
pub(crate) fn site_profile_cached(site: &ParsedSite, cache: &ModelCache) -> bool {
    cache.has_site_profile(&profile_key(&site.profile_echo()))
}

/// The weighting profile of `site` (given at `pointer`) with its parameters as used, from the
/// cache or computed within `budget`'s deadline: the deadline passed is a timeout, a building
/// the site cannot weight an error at `{pointer}/building`.
pub fn site_profile(
    site: &ParsedSite,
    pointer: &str,
    cache: &ModelCache,
    budget: &ModelBudget,
) -> Result<(Arc<WeightingProfile>, SiteInput), ApiError> {
    let echo = site.profile_echo();
    let key = profile_key(&echo);
    let deadline = budget.deadline();
    let computed = cache.site_profile(key, &site.model, || {
        compute_site_profile(
            &site.model,
            site.distance_m,
            &site.building,
            site.wm_convention,
            budget.threads,
            deadline,
        )
    });
    match computed {
        Ok(profile) => Ok((profile, echo)),
        Err(SiteProfileError::DeadlinePassed(_)) => Err(budget.timeout()),
        Err(error) => Err(ApiError::invalid(vec![FieldError::new(
            format!("{pointer}/building"),
            error.to_string(),
        )])),
    }
}
