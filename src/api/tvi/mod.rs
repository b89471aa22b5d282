//! `POST /tvi`: the request, its parse, the assessment and the answer (JSON, CSV, SVG, HTML).

pub mod answer;
#[cfg(feature = "bench-echo")]
pub mod bench_echo;
pub mod compute;
pub mod csv_answer;
pub mod csv_request;
pub mod dto;
pub mod models;
pub mod parse;
pub mod report;
pub mod report_transposition;
pub mod routes;
pub mod transposition;
pub mod transposition_answer;
