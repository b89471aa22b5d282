//! DIN 4150-2:1999 (vibration in buildings, effects on people), Table 1 and its procedure, with
//! the railway passage rules of E DIN 4150-2:2023 and the prediction route of E DIN 45672-3:2023.
//!
//! Sources, as transcribed in jmrplens/phonometry (the standards themselves were not seen):
//! Table 1 and the procedure in `vibration/immission/people.py` @2641e9f7; KB_Fmax = 1.5·KB_FTm
//! per passage (E DIN 4150-2:2023 Formula 7) in `train_categories.py` @249bd8e5; KB_FTm from a
//! predicted spectrum, c_T1 = 1, v0 = 5e-5 mm/s (E DIN 45672-3) in `railway_prediction.py`
//! @249bd8e5.

use super::{CriterionCheck, weighted_overall};
use crate::domain::reference::Velocity;
use crate::domain::spectrum::BandSpectrum;
use crate::domain::weighting::kb::kb_db;

/// The area categories of DIN 4150-2 Table 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Area {
    Industrial,
    Commercial,
    /// Core, village and mixed areas.
    Mixed,
    Residential,
    /// Hospitals, spas and similar.
    Sensitive,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Period {
    /// 6–22 h: 16 hours, 1920 clock intervals of 30 s.
    Day,
    /// 22–6 h: 8 hours, 960 clock intervals of 30 s.
    Night,
}

impl Period {
    /// Clock intervals (Takte) of 30 s in the assessment period.
    pub fn clock_intervals(self) -> f64 {
        match self {
            Period::Day => 1920.0,
            Period::Night => 960.0,
        }
    }
}

/// A_u, A_o and A_r of DIN 4150-2:1999 Table 1 (dimensionless KB values).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    pub lower: f64,
    pub upper: f64,
    pub rating: f64,
}

/// DIN 4150-2:1999 Table 1.
pub fn limits(area: Area, period: Period) -> Limits {
    let (lower, upper, rating) = match (area, period) {
        (Area::Industrial, Period::Day) => (0.4, 6.0, 0.2),
        (Area::Industrial, Period::Night) => (0.3, 0.6, 0.15),
        (Area::Commercial, Period::Day) => (0.3, 6.0, 0.15),
        (Area::Commercial, Period::Night) => (0.2, 0.4, 0.1),
        (Area::Mixed, Period::Day) => (0.2, 5.0, 0.1),
        (Area::Mixed, Period::Night) => (0.15, 0.3, 0.07),
        (Area::Residential, Period::Day) => (0.15, 3.0, 0.07),
        (Area::Residential, Period::Night) => (0.1, 0.2, 0.05),
        (Area::Sensitive, Period::Day) => (0.1, 3.0, 0.05),
        (Area::Sensitive, Period::Night) => (0.1, 0.15, 0.05),
    };
    Limits {
        lower,
        upper,
        rating,
    }
}

/// The range of the KB sum of a predicted spectrum (E DIN 45672-3: 4–80 Hz).
pub const KB_RANGE_HZ: (f64, f64) = (4.0, 80.0);
/// KB is velocity in mm/s: v0 = 5e-8 m/s = 5e-5 mm/s.
const REFERENCE_MM_S: f64 = 5e-5;
/// E DIN 4150-2:2023 Formula 7: the maximum of a passage from its clock-interval value.
const MAX_TO_CLOCK_INTERVAL: f64 = 1.5;

/// One assessment: an area, a period, and optionally the passages in it (for KB_FTr).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DinCriterion {
    pub area: Area,
    pub period: Period,
    pub passages: Option<u32>,
}

/// What the procedure concludes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// KB_Fmax ≤ A_u, or A_u < KB_Fmax ≤ A_o and KB_FTr ≤ A_r.
    Met,
    /// KB_Fmax > A_o, or KB_FTr > A_r.
    NotMet,
    /// A_u < KB_Fmax ≤ A_o and no passage count to form KB_FTr.
    NeedsPassages,
}

pub const SOURCE: &str = "DIN 4150-2:1999 Table 1 (A_u, A_o, A_r) and procedure; KB_FTm = v0·10^(L_KB/20), \
    v0 = 5e-5 mm/s, c_T1 = 1 (E DIN 45672-3:2023); KB_Fmax = 1.5·KB_FTm (E DIN 4150-2:2023 \
    Formula 7); KB_FTr = KB_FTm·√(n/N) with N = 1920 (day) or 960 (night) and the train factor α = 1; \
    transcribed in jmrplens/phonometry.";

impl DinCriterion {
    fn name(self) -> String {
        let area = match self.area {
            Area::Industrial => "industrial",
            Area::Commercial => "commercial",
            Area::Mixed => "mixed",
            Area::Residential => "residential",
            Area::Sensitive => "sensitive",
        };
        let period = match self.period {
            Period::Day => "day",
            Period::Night => "night",
        };
        format!("DIN 4150-2 {area} area, {period}")
    }

    /// KB_FTm of one passage from the floor velocity spectrum (KB-weighted sum over 4–80 Hz).
    pub fn clock_interval_value(floor_velocity: &BandSpectrum<Velocity>) -> Option<f64> {
        let level = weighted_overall(floor_velocity, KB_RANGE_HZ, kb_db)?;
        Some(REFERENCE_MM_S * 10f64.powf(level / 20.0))
    }

    /// The checks of the procedure and its verdict; none when no band lies in 4–80 Hz.
    pub fn check(
        self,
        floor_velocity: &BandSpectrum<Velocity>,
    ) -> Option<(Vec<CriterionCheck>, Verdict)> {
        let kb_ftm = Self::clock_interval_value(floor_velocity)?;
        let kb_fmax = MAX_TO_CLOCK_INTERVAL * kb_ftm;
        let limits = limits(self.area, self.period);
        let name = self.name();
        let mut checks = vec![
            CriterionCheck::new(
                format!("{name}: A_u"),
                "KB_Fmax",
                "1",
                kb_fmax,
                limits.lower,
            ),
            CriterionCheck::new(
                format!("{name}: A_o"),
                "KB_Fmax",
                "1",
                kb_fmax,
                limits.upper,
            ),
        ];
        let kb_ftr = self
            .passages
            .map(|n| kb_ftm * (f64::from(n) / self.period.clock_intervals()).sqrt());
        if let Some(kb_ftr) = kb_ftr {
            checks.push(CriterionCheck::new(
                format!("{name}: A_r"),
                "KB_FTr",
                "1",
                kb_ftr,
                limits.rating,
            ));
        }
        let verdict = if kb_fmax <= limits.lower {
            Verdict::Met
        } else if kb_fmax > limits.upper {
            Verdict::NotMet
        } else {
            match kb_ftr {
                None => Verdict::NeedsPassages,
                Some(value) if value <= limits.rating => Verdict::Met,
                Some(_) => Verdict::NotMet,
            }
        };
        Some((checks, verdict))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::bands::Band;

    fn floor_at_31_5(level_db: f64) -> BandSpectrum<Velocity> {
        BandSpectrum::from_canonical([(Band::from_frequency(31.5).unwrap(), level_db)])
    }

    #[test]
    fn kb_ftm_of_one_band_well_above_5_6_hz_is_its_velocity_in_mm_s() {
        // 0.1 mm/s = 5e-5 mm/s · 2000 → 66.02 dB re 5e-8 m/s; KB at 31.5 Hz is −0.134 dB.
        let level = 20.0 * 2000f64.log10();
        let kb = DinCriterion::clock_interval_value(&floor_at_31_5(level)).unwrap();
        let expected =
            0.1 * 10f64.powf(kb_db(Band::from_frequency(31.5).unwrap().centre_hz()) / 20.0);
        assert!((kb - expected).abs() < 1e-12);
    }

    #[test]
    fn the_procedure_follows_table_1_for_a_residential_night() {
        let criterion = |passages| DinCriterion {
            area: Area::Residential,
            period: Period::Night,
            passages,
        };
        // Table 1, residential at night: A_u 0.1, A_o 0.2, A_r 0.05.
        let kb_fmax =
            |level: f64| 1.5 * DinCriterion::clock_interval_value(&floor_at_31_5(level)).unwrap();
        let quiet = 50.0; // KB_Fmax ≈ 0.024
        assert!(kb_fmax(quiet) < 0.1);
        assert_eq!(
            criterion(None).check(&floor_at_31_5(quiet)).unwrap().1,
            Verdict::Met
        );
        let loud = 70.0; // KB_Fmax ≈ 0.24 > A_o
        assert!(kb_fmax(loud) > 0.2);
        assert_eq!(
            criterion(None).check(&floor_at_31_5(loud)).unwrap().1,
            Verdict::NotMet
        );
        let between = 64.0; // KB_Fmax ≈ 0.12
        assert!(kb_fmax(between) > 0.1 && kb_fmax(between) < 0.2);
        let floor = floor_at_31_5(between);
        assert_eq!(
            criterion(None).check(&floor).unwrap().1,
            Verdict::NeedsPassages
        );
        // KB_FTm ≈ 0.08: 10 passages in 960 intervals give KB_FTr ≈ 0.008 ≤ 0.05; 960 give 0.08.
        assert_eq!(criterion(Some(10)).check(&floor).unwrap().1, Verdict::Met);
        let (checks, verdict) = criterion(Some(960)).check(&floor).unwrap();
        assert_eq!(verdict, Verdict::NotMet);
        assert!(checks[2].exceeded);
    }

    #[test]
    fn no_band_in_4_to_80_hz_gives_no_assessment() {
        let floor = BandSpectrum::<Velocity>::from_canonical([(
            Band::from_frequency(160.0).unwrap(),
            90.0,
        )]);
        assert!(
            DinCriterion {
                area: Area::Mixed,
                period: Period::Day,
                passages: None
            }
            .check(&floor)
            .is_none()
        );
    }
}
