//! HTTP routes, one module per resource.

#[cfg(feature = "bench-echo")]
pub mod bench_echo;
pub mod buildings;
pub mod force_density;
pub mod health;
pub mod levels;
pub mod metrics;
pub mod page;
mod pooled;
pub mod profiles;
pub mod spectra;
pub mod studies;
pub mod transfer_mobility;
pub mod tvi;
pub mod vehicles;
