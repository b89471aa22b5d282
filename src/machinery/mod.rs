//! The service's machinery: what runs requests, whatever the endpoint. It knows HTTP where it
//! must (the connection layer, a job's request) but no route, and it keeps domain types only.

pub mod jobs;
pub mod metrics;
pub mod model_budget;
pub mod model_cache;
pub mod model_store;
pub mod server;
pub mod streamed_answer;
pub mod upload_buffer;
pub mod valkey_connection;
pub mod work_ledger;
pub mod worker_pool;
