//! Operations: health, metrics and the page.

pub mod health;
pub mod metrics;
pub mod page;
