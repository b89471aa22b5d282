//! A site's TM_L over the profile bands at a set of distances (`POST /levels`), through the
//! cache, within the request's budget.

use std::sync::Arc;

use crate::api::http::limits::ModelWorkAnswer;
use crate::api::http::problem::{ApiError, FieldError};
use crate::api::input::site::dto::SiteInput;
use crate::api::model_runs::ModelCost;
use crate::domain::profile::SiteModel;
use crate::machinery::model_budget::ModelBudget;
use crate::machinery::model_cache::{ModelCache, SiteLineTransferMobilities};

/// A site, as its model and its echo (which keys it), at distances sorted ascending.
pub(crate) struct SiteAtDistances<'s> {
    pub model: &'s SiteModel,
    pub echo: &'s SiteInput,
    pub sorted_distances_m: &'s [f64],
}

impl SiteAtDistances<'_> {
    /// The cache's key: the site as used and its distances.
    pub(crate) fn cache_key(&self) -> String {
        serde_json::to_string(&(self.echo, self.sorted_distances_m))
            .expect("site parameters serialise")
    }

    /// What computing these TM_L would cost now: nothing once cached.
    pub(crate) fn uncached_cost(&self, cache: &ModelCache) -> ModelCost {
        if cache.has_line_transfer_mobilities(&self.cache_key()) {
            return ModelCost::NONE;
        }
        ModelCost {
            seconds: self.model.estimated_seconds_at(self.sorted_distances_m),
            frequencies: self.model.planned_frequencies(),
        }
    }

    /// The TM_L at each distance, from the cache or computed within the budget, and whether
    /// they were cached; a level that is not finite is an error at `site_pointer` (and is not
    /// cached).
    pub fn line_transfer_mobilities(
        &self,
        site_pointer: &str,
        cache: &ModelCache,
        budget: &ModelBudget,
    ) -> Result<(Arc<SiteLineTransferMobilities>, bool), ApiError> {
        let deadline = budget.deadline();
        cache.line_transfer_mobilities(self.cache_key(), || {
            let spectra = self
                .model
                .line_transfer_mobilities(self.sorted_distances_m, budget.threads, deadline)
                .map_err(|_| budget.timeout())?;
            if spectra
                .iter()
                .any(|s| s.iter().any(|(_, l)| !l.is_finite()))
            {
                return Err(ApiError::invalid(vec![FieldError::new(
                    site_pointer,
                    "the track–ground model gave a TM_L that is not finite for this site",
                )]));
            }
            Ok(spectra)
        })
    }
}
