//! Every use of the model cache: site profiles, rail receptances, predictions, TM_L sets and
//! ground identifications; each estimated before it runs and run within the request's budget.

use crate::domain::profile::ProfileCatalogue;
use crate::machinery::model_budget::ModelBudget;
use crate::machinery::model_cache::ModelCache;

pub mod ground_identification;
pub mod line_transfer_mobilities;
pub mod prediction;
pub mod receptance;
pub mod site_profile;
pub mod transposition;
pub mod vehicles;

/// What model work still to do costs: single-thread seconds, which admission weighs against the
/// request's time limit, and model frequencies, which a job's progress announces before its first
/// stage starts (so that what it shows planned never grows under a watcher).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ModelCost {
    pub seconds: f64,
    pub frequencies: usize,
}

impl ModelCost {
    /// Nothing to compute: all of it cached.
    pub(crate) const NONE: ModelCost = ModelCost {
        seconds: 0.0,
        frequencies: 0,
    };
}

impl std::ops::Add for ModelCost {
    type Output = ModelCost;
    fn add(self, other: ModelCost) -> ModelCost {
        ModelCost {
            seconds: self.seconds + other.seconds,
            frequencies: self.frequencies + other.frequencies,
        }
    }
}

impl std::ops::AddAssign for ModelCost {
    fn add_assign(&mut self, other: ModelCost) {
        *self = *self + other;
    }
}

impl std::iter::Sum for ModelCost {
    fn sum<I: Iterator<Item = ModelCost>>(costs: I) -> ModelCost {
        costs.fold(ModelCost::NONE, |sum, cost| sum + cost)
    }
}

/// Where the profiles of `POST /tvi` come from: the built-in catalogue, and the track–ground
/// model (through its cache) for site profiles.
#[derive(Clone, Copy)]
pub struct ProfileSources<'p> {
    pub catalogue: &'p ProfileCatalogue,
    pub model_cache: &'p ModelCache,
    /// What a site profile's computation may use.
    pub model_budget: &'p ModelBudget,
}
