//! State shared by the request handlers.

use std::sync::{Arc, OnceLock};

use crate::api::http::auth::ApiKeys;
use crate::api::http::limits::RequestLimits;
use crate::api::http::problem::ApiError;
use crate::domain::profile::ProfileCatalogue;
use crate::machinery::jobs::{JobContext, JobRegistry};
use crate::machinery::metrics::Metrics;
use crate::machinery::model_budget::ModelBudget;
use crate::machinery::model_cache::ModelCache;
use crate::machinery::upload_buffer::UploadBuffer;
use crate::machinery::worker_pool::WorkerPool;

/// What every handler and layer shares, behind one `Arc`: a request clones the state once per
/// layer that takes it and once for its handler, which is then one reference count, not one per
/// field.
#[derive(Clone, Debug)]
pub struct AppState(Arc<SharedState>);

impl AppState {
    pub fn new(shared: SharedState) -> Self {
        Self(Arc::new(shared))
    }
}

impl std::ops::Deref for AppState {
    type Target = SharedState;
    fn deref(&self) -> &SharedState {
        &self.0
    }
}

#[derive(Debug)]
pub struct SharedState {
    /// The built-in profiles, once computed (the service listens while it computes them).
    pub catalogue: Arc<OnceLock<Arc<ProfileCatalogue>>>,
    pub pool: WorkerPool,
    /// Room for the request bodies being received.
    pub uploads: UploadBuffer,
    pub limits: RequestLimits,
    pub metrics: Arc<Metrics>,
    /// Keys for access control; empty: off.
    pub api_keys: ApiKeys,
    /// Results of the track–ground model, by their parameters.
    pub model_cache: Arc<ModelCache>,
    /// Requests computed in the background (`Prefer: respond-async`).
    pub jobs: Arc<JobRegistry>,
}

impl SharedState {
    /// What one request's track–ground computation may use: every worker's thread (a model
    /// request holds one place in the pool), the request timeout and the pool's ledger of model
    /// work. Call it when the request arrives: its timeout counts from then.
    /// A job's request takes the job time limit for the request timeout.
    pub fn model_budget(&self, request: &axum::extract::Request) -> ModelBudget {
        let budget = self.synchronous_model_budget();
        match request.extensions().get::<JobContext>() {
            Some(job) => ModelBudget {
                time_limit: Some(job.time_limit),
                job: true,
                ..budget
            },
            None => budget,
        }
    }

    /// [`SharedState::model_budget`] of a request that is not a job.
    pub(crate) fn synchronous_model_budget(&self) -> ModelBudget {
        ModelBudget::new(
            self.pool.workers(),
            self.limits.request_timeout,
            self.pool.ledger().clone(),
        )
    }

    /// The profiles, or 503 while they are still being computed at start-up.
    pub fn catalogue(&self) -> Result<Arc<ProfileCatalogue>, ApiError> {
        self.catalogue.get().cloned().ok_or(ApiError::NotReady)
    }
}
