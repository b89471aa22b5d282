//! A site (track, ground, coupling, band averaging, building): its JSON shapes (`dto`), their
//! parse into domain types with defaults from the domain (`parse`), and the parameters as used
//! (`echo`).

pub mod dto;
pub mod echo;
pub mod parse;
