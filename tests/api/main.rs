//! Integration tests over real HTTP on port 0: one binary, one module per concern.

mod access;
mod cli;
mod csv_bodies;
mod docs;
mod errors;
mod figures;
mod hardening;
mod helpers;
mod http2;
mod levels;
mod openapi;
mod openapi_examples;
mod operations;
mod page;
mod paper;
mod predict;
mod profiles;
mod report;
mod shutdown;
mod spectra;
mod studies;
mod time_history;
mod transfer_mobility;
mod tvi;
mod uncertainty;
mod vehicles;
