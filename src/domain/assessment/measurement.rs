//! The measurements an assessment takes in, and the warnings it gives about a vehicle's
//! measurements: the assessment (`super`) and its [`super::checks`] both use them.

use crate::domain::bands::Band;
use crate::domain::reference::{LineTransferMobility, Velocity};
use crate::domain::spectrum::BandSpectrum;

/// One passage measured at one receiver: velocity level and line transfer mobility there.
#[derive(Clone, Debug, PartialEq)]
pub struct Measurement {
    pub velocity: BandSpectrum<Velocity>,
    pub transfer_mobility: BandSpectrum<LineTransferMobility>,
    /// Receiver distance of the velocity measurement, if given.
    pub velocity_distance_m: Option<f64>,
    /// Receiver distance of the transfer mobility, if given.
    pub transfer_mobility_distance_m: Option<f64>,
    /// Level below which the transfer mobility is not trusted, if given.
    pub transfer_mobility_noise_floor: Option<BandSpectrum<LineTransferMobility>>,
    /// Added to the measurement's force density band by band, dB: its transposition from the
    /// site it was measured at to another (method §6), L_F,model(to) − L_F,model(site). A band
    /// it lacks is left out of the measurement's force density (it cannot be transposed).
    pub force_density_correction_db: Option<Vec<(Band, f64)>>,
}

impl Measurement {
    /// A measurement without distances or noise floor.
    pub fn new(
        velocity: BandSpectrum<Velocity>,
        transfer_mobility: BandSpectrum<LineTransferMobility>,
    ) -> Self {
        Self {
            velocity,
            transfer_mobility,
            velocity_distance_m: None,
            transfer_mobility_distance_m: None,
            transfer_mobility_noise_floor: None,
            force_density_correction_db: None,
        }
    }
}

/// Something a careful engineer should know about a vehicle's result; never a silent change.
#[derive(Clone, Debug, PartialEq)]
pub enum Warning {
    /// Bands of a measurement's velocity level without transfer mobility, or the reverse: left
    /// out of that measurement's force density.
    UnpairedBands {
        measurement: usize,
        velocity_only: Vec<Band>,
        transfer_mobility_only: Vec<Band>,
    },
    /// Bands some but not all measurements of the vehicle have: left out of its mean.
    BandsNotInEveryMeasurement { bands: Vec<Band> },
    /// A measurement's force density in a band lies more than three standard deviations from the
    /// mean of the vehicle's other measurements there.
    ForceDensityOutlier {
        measurement: usize,
        band: Band,
        level_db: f64,
        others_mean_db: f64,
        others_std_db: f64,
    },
    /// The velocity level and the transfer mobility were measured at different distances.
    DistanceMismatch {
        measurement: usize,
        velocity_distance_m: f64,
        transfer_mobility_distance_m: f64,
    },
    /// Bands where the transfer mobility is below the noise floor the caller gave.
    BelowNoiseFloor {
        measurement: usize,
        bands: Vec<Band>,
    },
}
