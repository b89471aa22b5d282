//! State shared by the request handlers.

use std::sync::Arc;

use crate::domain::profile::ProfileCatalog;
use crate::worker_pool::WorkerPool;

#[derive(Clone, Debug)]
pub struct AppState {
    pub catalog: Arc<ProfileCatalog>,
    pub pool: WorkerPool,
}
