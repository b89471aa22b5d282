//! `POST /ground/identify`: a site's ground from its measured line transfer mobilities.

pub mod identify;
pub mod routes;
