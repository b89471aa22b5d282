//! The track–ground site a profile's TM_L is computed for, and the profile bands (1–250 Hz) it
//! is computed over: below the profile (`super`), which records its site, and the builder, which
//! assembles a profile from it.

use std::time::Instant;

use crate::domain::bands::Band;
use crate::domain::reference::LineTransferMobility;
use crate::domain::spectrum::BandSpectrum;
use crate::domain::track_ground::{BandAveraging, DeadlinePassed, Discretisation, Site};

/// Highest band of W_F,2 (method §5: 1–250 Hz in the nominal profile).
const NOISE_TOP_HZ: f64 = 250.0;

/// The bands of a profile: 1–250 Hz.
pub fn profile_bands() -> Vec<Band> {
    let top = Band::from_frequency(NOISE_TOP_HZ).expect("band");
    Band::all().filter(|&b| b <= top).collect()
}

/// A site of the track–ground model and how its band values are formed.
#[derive(Clone, Debug, PartialEq)]
pub struct SiteModel {
    pub site: Site,
    pub averaging: BandAveraging,
}

impl SiteModel {
    /// TM_L over the profile bands (1–250 Hz) at one receiver distance, in dB re 1 (m/s)/(N/√m).
    pub fn line_transfer_mobility(
        &self,
        distance_m: f64,
        threads: usize,
        deadline: Option<Instant>,
    ) -> Result<BandSpectrum<LineTransferMobility>, DeadlinePassed> {
        let mut at = self.line_transfer_mobilities(&[distance_m], threads, deadline)?;
        Ok(at.remove(0))
    }

    /// TM_L over the profile bands at each of `distances_m`, solved together (one along-track
    /// integral per frequency for all receivers; its adaptive refinement serves them all, so a
    /// distance's values may differ from a single-distance solution within the integration
    /// tolerance).
    pub fn line_transfer_mobilities(
        &self,
        distances_m: &[f64],
        threads: usize,
        deadline: Option<Instant>,
    ) -> Result<Vec<BandSpectrum<LineTransferMobility>>, DeadlinePassed> {
        let prediction = self.site.predict(
            &profile_bands(),
            distances_m,
            self.averaging,
            &Discretisation::default(),
            threads,
            deadline,
        )?;
        Ok((0..distances_m.len())
            .map(|d| {
                BandSpectrum::from_canonical(
                    prediction
                        .band_levels
                        .iter()
                        .map(|(band, levels)| (*band, levels[d])),
                )
            })
            .collect())
    }

    /// The model frequencies of one computation over the profile bands (a profile's TM_L, a rail
    /// receptance table): what its progress counts.
    pub fn planned_frequencies(&self) -> usize {
        profile_bands()
            .into_iter()
            .map(|band| self.averaging.frequencies_hz(band).len())
            .sum()
    }

    /// `Site::estimated_seconds` for a profile at one distance.
    pub fn estimated_seconds(&self, distance_m: f64) -> f64 {
        self.estimated_seconds_at(&[distance_m])
    }

    /// `Site::estimated_seconds` for profiles at `distances_m` solved together.
    pub fn estimated_seconds_at(&self, distances_m: &[f64]) -> f64 {
        self.site.estimated_seconds(
            &profile_bands(),
            distances_m,
            self.averaging,
            &Discretisation::default(),
        )
    }
}
