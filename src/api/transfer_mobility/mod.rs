//! `POST /transfer-mobility/line` and `/transfer-mobility/predict`.

pub mod dto;
pub mod line;
pub mod predict;
pub mod routes;
