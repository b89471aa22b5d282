//! Jobs: the model endpoints computed in the background on `Prefer: respond-async` (RFC 7240).
//!
//! [`submit`] is the layer that turns such a request into a job (202 with its `Location`);
//! [`routes`] are the job resources: `GET /jobs/{id}` (state and progress), `GET
//! /jobs/{id}/result` (the answer the request would have had) and `DELETE /jobs/{id}`;
//! [`sharing`] keeps them in the server replicas share (`--cache-url`), where any replica
//! answers them, and [`takeover`] renews this replica's and runs again those of a replica that
//! died; [`stopping`] finishes them when the service stops.

pub mod answer;
pub mod dto;
pub mod preference;
pub mod routes;
pub mod sharing;
pub mod stopping;
pub mod submit;
pub mod takeover;
