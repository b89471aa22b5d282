//! The shapes `POST /tvi` takes and answers.

pub mod request;
pub mod response;
