//! `POST /levels`: vibration and noise in buildings at sites and distances.

pub mod compute;
pub mod dto;
pub mod report;
pub mod routes;
