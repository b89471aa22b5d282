//! tvi-service: the track-independent vehicle indicator (TVI) of railway vehicles over HTTP.
//!
//! [`domain`] is the method itself, pure Rust without HTTP; [`api`] is the HTTP edge.

pub mod api;
pub mod auth;
pub mod cli;
pub mod configuration;
pub mod domain;
pub mod jobs;
pub mod metrics;
pub mod model_cache;
pub mod model_store;
pub mod progress_bar;
pub mod server;
pub mod startup;
pub mod state;
pub mod streamed_answer;
pub mod telemetry;
pub mod upload_buffer;
pub mod valkey;
pub mod work_ledger;
pub mod worker_pool;
