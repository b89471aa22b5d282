//! Frequency weightings for human perception: W_m for vibration, A for noise.

pub mod a_weighting;
pub mod wm;

pub use a_weighting::a_weighting_db;
