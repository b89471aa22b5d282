//! Sites where vehicles were measured, and the transposition of their force densities to one
//! site (method §6): the shapes `POST /tvi` takes, parsed into the sites' models.

pub mod dto;
pub mod parse;
