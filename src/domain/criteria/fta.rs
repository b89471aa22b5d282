//! FTA ground-borne vibration and noise impact criteria (FTA Transit Noise and Vibration Impact
//! Assessment Manual, 2006 Table 8-1 / 2018 Table 6-3), by land-use category and event frequency.
//!
//! Frequent and infrequent values as quoted from the FTA manual by the City of Ramsey EIS,
//! Table 24.8 (https://weblink.cityoframsey.com/WebLink/0/doc/334801/Page231.aspx); occasional
//! events (30–70 a day, 2006 edition) as recalled in the research notes, not verified.

use super::{CriterionCheck, weighted_overall};
use crate::domain::reference::{Quantity, Velocity};
use crate::domain::spectrum::BandSpectrum;
use crate::domain::units::{METRES_PER_SECOND_PER_MICROINCH_PER_SECOND, amplitude_ratio_db};

/// The FTA's land-use categories.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LandUse {
    /// Category 1: buildings where vibration would interfere with interior operations.
    VibrationSensitive,
    /// Category 2: residences and buildings where people normally sleep.
    Residential,
    /// Category 3: institutional land uses with primarily daytime use.
    Institutional,
}

/// How often events occur.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventFrequency {
    /// More than 70 events a day.
    Frequent,
    /// 30 to 70 events a day (values unverified).
    Occasional,
    /// Fewer than 30 events a day (fewer than 70 where occasional is not used).
    Infrequent,
}

/// One FTA criterion: a land use and an event frequency.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FtaCriterion {
    pub land_use: LandUse,
    pub events: EventFrequency,
}

pub const SOURCE: &str = "FTA Transit Noise and Vibration Impact Assessment Manual, ground-borne \
    vibration and noise impact criteria (2006 Table 8-1, 2018 Table 6-3), frequent and infrequent \
    values as quoted by the City of Ramsey EIS Table 24.8; occasional values recalled, not \
    verified. Single-event levels.";

/// The range the overall vibration is summed over: the range of perception of ISO 14837-1.
pub const VIBRATION_RANGE_HZ: (f64, f64) = (1.0, 80.0);

impl FtaCriterion {
    /// Ground-borne vibration limit in VdB (re 1 µin/s).
    pub fn vibration_limit_vdb(self) -> f64 {
        use EventFrequency::*;
        use LandUse::*;
        match (self.land_use, self.events) {
            (VibrationSensitive, _) => 65.0,
            (Residential, Frequent) => 72.0,
            (Residential, Occasional) => 75.0,
            (Residential, Infrequent) => 80.0,
            (Institutional, Frequent) => 75.0,
            (Institutional, Occasional) => 78.0,
            (Institutional, Infrequent) => 83.0,
        }
    }

    /// Ground-borne noise limit in dB(A); none for category 1 (no noise criterion).
    pub fn noise_limit_dba(self) -> Option<f64> {
        use EventFrequency::*;
        use LandUse::*;
        match (self.land_use, self.events) {
            (VibrationSensitive, _) => None,
            (Residential, Frequent) => Some(35.0),
            (Residential, Occasional) => Some(38.0),
            (Residential, Infrequent) => Some(43.0),
            (Institutional, Frequent) => Some(40.0),
            (Institutional, Occasional) => Some(43.0),
            (Institutional, Infrequent) => Some(48.0),
        }
    }

    fn name(self) -> String {
        let land_use = match self.land_use {
            LandUse::VibrationSensitive => "category 1 (vibration-sensitive)",
            LandUse::Residential => "category 2 (residential)",
            LandUse::Institutional => "category 3 (institutional)",
        };
        let events = match self.events {
            EventFrequency::Frequent => "frequent",
            EventFrequency::Occasional => "occasional",
            EventFrequency::Infrequent => "infrequent",
        };
        format!("FTA {land_use}, {events} events")
    }

    /// The floor's unweighted overall velocity (1–80 Hz) in VdB against the vibration limit, and
    /// the A-weighted room noise against the noise limit where there is one.
    pub fn check(
        self,
        floor_velocity: &BandSpectrum<Velocity>,
        noise_dba: f64,
    ) -> Vec<CriterionCheck> {
        let mut checks = Vec::new();
        // VdB = L_v re 5e-8 m/s + 20·lg(5e-8 / 2.54e-8) = L_v + 5.88 dB.
        let to_vdb = amplitude_ratio_db(
            Velocity::canonical_reference().amplitude_si
                / METRES_PER_SECOND_PER_MICROINCH_PER_SECOND,
        );
        if let Some(overall) = weighted_overall(floor_velocity, VIBRATION_RANGE_HZ, |_| 0.0) {
            checks.push(CriterionCheck::new(
                format!("{}: ground-borne vibration", self.name()),
                "L_v, unweighted, 1–80 Hz",
                "VdB re 1 uin/s",
                overall + to_vdb,
                self.vibration_limit_vdb(),
            ));
        }
        if let Some(limit) = self.noise_limit_dba() {
            checks.push(CriterionCheck::new(
                format!("{}: ground-borne noise", self.name()),
                "L_pA",
                "dB(A) re 2e-5 Pa",
                noise_dba,
                limit,
            ));
        }
        checks
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::bands::Band;

    #[test]
    fn a_residence_with_frequent_events_allows_72_vdb_and_35_dba() {
        let criterion = FtaCriterion {
            land_use: LandUse::Residential,
            events: EventFrequency::Frequent,
        };
        // 66.12 dB re 5e-8 m/s in one band is 72.0 VdB: exactly at the limit, not above.
        let floor = BandSpectrum::<Velocity>::from_canonical([(
            Band::from_frequency(31.5).unwrap(),
            72.0 - 20.0 * (5e-8f64 / 2.54e-8).log10(),
        )]);
        let checks = criterion.check(&floor, 35.5);
        assert!((checks[0].level - 72.0).abs() < 1e-9);
        assert!(!checks[0].exceeded);
        assert_eq!((checks[1].limit, checks[1].exceeded), (35.0, true));
    }

    #[test]
    fn category_1_has_no_noise_criterion_and_bands_above_80_hz_do_not_count() {
        let criterion = FtaCriterion {
            land_use: LandUse::VibrationSensitive,
            events: EventFrequency::Infrequent,
        };
        let floor = BandSpectrum::<Velocity>::from_canonical([
            (Band::from_frequency(40.0).unwrap(), 50.0),
            (Band::from_frequency(100.0).unwrap(), 90.0),
        ]);
        let checks = criterion.check(&floor, 60.0);
        assert_eq!(checks.len(), 1);
        assert!((checks[0].level - 55.88).abs() < 0.01);
        assert_eq!(checks[0].limit, 65.0);
    }
}
