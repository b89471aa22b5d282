//! The HTTP edge: JSON shapes, parsing into domain types, errors, routes and the OpenAPI document.

pub mod csv_input;
pub mod csv_output;
pub mod dto;
pub mod examples;
pub mod force_density;
pub mod json_body;
pub mod levels;
pub mod limits;
pub mod line_mobility;
pub mod openapi;
pub mod parse;
pub mod plots;
pub mod predict;
pub mod problem;
pub mod render;
pub mod robustness;
pub mod route_rules;
pub mod routes;
pub mod site;
pub mod strict_json;
pub mod third_octave;
pub mod time_history;
pub mod time_history_body;
pub mod tvi;
pub mod vehicle_model;
