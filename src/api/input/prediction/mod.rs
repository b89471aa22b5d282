//! A track–ground prediction (track, ground, distances, bands): its JSON shapes (`dto`) and
//! their parse (`parse`).

pub mod dto;
pub mod parse;
