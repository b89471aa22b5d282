//! `POST /force-density/predict`: a force density from vehicle parameters.

pub mod compute;
pub mod dto;
pub mod routes;
