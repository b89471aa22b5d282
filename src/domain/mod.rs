//! The domain core of the TVI method: pure computation, no HTTP.

pub mod assessment;
pub mod bands;
pub mod building;
pub mod classification;
pub mod criteria;
pub mod force_density;
pub mod ground;
pub mod indicator;
pub mod interaction;
pub mod level;
pub mod line_transfer_mobility;
pub mod narrowband;
pub mod profile;
pub mod progress;
pub mod quadrature;
pub mod readable;
pub mod reference;
pub mod spectrum;
pub mod statistics;
pub mod time_history;
pub mod track;
pub mod track_ground;
pub mod unevenness;
pub mod units;
pub mod vehicle;
pub mod weighting;
