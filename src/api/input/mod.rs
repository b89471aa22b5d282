//! Shapes that two or more endpoints take: each its DTO, its parse into domain types and its
//! echo.

pub mod assessment;
pub mod building;
pub mod csv_text;
pub mod ground_identification;
pub mod identifier;
pub mod measurements;
pub mod parser;
pub mod plausibility;
pub mod prediction;
pub mod site;
pub mod spectrum;
pub mod time_history;
pub mod transposition;
pub mod vehicle_model;
pub mod vehicle_source;
pub mod vehicles;
pub mod warning;
