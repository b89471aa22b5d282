//! A request's work on the worker pool: its body received under its own budget while no worker's
//! place is held ([`receive`]), then its work run on a worker and its answer written from there,
//! whole or streamed ([`respond`]).

pub mod receive;
pub mod respond;
