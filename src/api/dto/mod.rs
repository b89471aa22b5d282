//! Data transfer objects: the JSON shapes of the API, parsed into domain types at the edge.

pub mod profile;
pub mod spectrum;
pub mod tvi_request;
pub mod tvi_response;
