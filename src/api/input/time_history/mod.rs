//! A recorded passage: its JSON shapes (`dto`), their parse into a record and window (`parse`),
//! and the analysis into band levels (`analysis`).

pub mod analysis;
pub mod dto;
pub mod parse;
