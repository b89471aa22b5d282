//! Every use of the model cache: site profiles, rail receptances, predictions; each estimated
//! before it runs and run within the request's budget.

use crate::api::http::limits::ModelBudget;
use crate::domain::profile::ProfileCatalog;
use crate::model_cache::ModelCache;

pub mod ground_identification;
pub mod prediction;
pub mod receptance;
pub mod site_profile;
pub mod transposition;
pub mod vehicles;

/// Where the profiles of `POST /tvi` come from: the built-in catalogue, and the track–ground
/// model (through its cache) for site profiles.
#[derive(Clone, Copy)]
pub struct ProfileSources<'p> {
    pub catalog: &'p ProfileCatalog,
    pub model_cache: &'p ModelCache,
    /// What a site profile's computation may use.
    pub model_budget: &'p ModelBudget,
}
