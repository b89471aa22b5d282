//! site: its JSON shapes (`dto`) and their parse into domain types (`parse`).

pub mod dto;
pub mod echo;
pub mod parse;
