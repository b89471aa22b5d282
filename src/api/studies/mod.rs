//! `POST /studies/robustness`: the paper's robustness study across sites.

pub mod compute;
pub mod dto;
pub mod routes;
