//! time_history: its JSON shapes (`dto`) and their parse into domain types (`parse`).

pub mod analysis;
pub mod dto;
pub mod parse;
