//! HTTP routes, one module per resource.

pub mod health;
pub mod metrics;
mod pooled;
pub mod profiles;
pub mod spectra;
pub mod transfer_mobility;
pub mod tvi;
