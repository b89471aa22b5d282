//! Frequency weightings for human perception: W_m for vibration, A for noise, KB for DIN 4150-2.

pub mod a_weighting;
pub mod kb;
pub mod wm;
mod wm_convention;

pub use a_weighting::a_weighting_db;
pub use wm_convention::WmConvention;
