//! Operations: health, metrics, the page, and the benchmark echo route.

#[cfg(feature = "bench-echo")]
pub mod bench_echo;
pub mod health;
pub mod metrics;
pub mod page;
