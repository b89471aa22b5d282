//! tvi-service: the track-independent vehicle indicator (TVI) of railway vehicles over HTTP.
//!
//! Four rooms, whose imports point down only:
//!
//! - [`startup`]: the binary's entry: its command line and settings, logging, the model commands
//!   run from a terminal, and the start of the service (its listener, layers and routes);
//! - [`api`]: the HTTP edge: one folder per endpoint, the shapes they take and answer, the
//!   requests' state and access control, and the OpenAPI document;
//! - [`machinery`]: what runs requests and knows no endpoint: the worker pool and its ledger of
//!   model work, the upload buffer, streamed answers, the model cache and its stores, jobs, the
//!   Valkey connection, metrics, and the connection layer under axum;
//! - [`domain`]: the method itself, pure Rust without HTTP.

pub mod api;
pub mod domain;
pub mod machinery;
pub mod startup;
