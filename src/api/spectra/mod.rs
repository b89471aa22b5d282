//! `POST /spectra/third-octave` and `/spectra/time-history`.

pub mod dto;
pub mod routes;
pub mod samples_body;
pub mod third_octave;
pub mod time_history;
