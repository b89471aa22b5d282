//! `POST /ground/identify`: a site's ground from its measured line transfer mobilities.

pub mod compute;
pub mod routes;
