//! A vehicle given by its parameters (`model`): its JSON shapes (`dto`) and their parse into
//! the vehicle model and unevenness (`parse`).

pub mod dto;
pub mod parse;
