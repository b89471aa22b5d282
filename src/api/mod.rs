//! The HTTP edge, in tiers whose imports point down only:
//!
//! - one folder per endpoint family (`tvi`, `levels`, `force_density`, `studies`, `ground`,
//!   `transfer_mobility`, `spectra`, `catalogue`, `jobs`, `ops`), each of one anatomy: `routes`
//!   (the router, its handlers and their OpenAPI operations), `dto` (the shapes it takes and
//!   answers), `parse` where it reads its own into domain types, `compute` (the use case; in a
//!   folder of several operations, one file per operation, named after it), and files named by
//!   what they make for the rest (reports, CSV, figures); an endpoint never imports another;
//! - `pooled_work`: a request's body received before it holds a worker's place, its work run on
//!   the worker pool and its answer written from there;
//! - `model_runs`: every use of the model cache;
//! - `input`: the shapes two or more endpoints take, each with its parse into domain types and
//!   its echo;
//! - `state`: what the handlers share;
//! - `http`: what knows no endpoint (problems, bodies, limits, access control, negotiation);
//! - and below them all, `crate::machinery` and `crate::domain`.
//!
//! `openapi` assembles the routers and the document; `examples` holds the documented bodies.

pub mod catalogue;
pub mod examples;
pub mod force_density;
pub mod ground;
pub mod http;
pub mod input;
pub mod jobs;
pub mod levels;
pub mod model_runs;
pub mod openapi;
pub mod ops;
pub mod pooled_work;
pub mod spectra;
pub mod state;
pub mod studies;
pub mod transfer_mobility;
pub mod tvi;
