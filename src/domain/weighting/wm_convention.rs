//! How W_m enters W_F,1 (paper Eq. 3): a named, versioned choice of every profile.
//!
//! Eq. 3 writes W_F,1 = TM_L + 146.0206 + C_b^vib + W_m, all velocity-level terms, and names "the
//! W_m weighting curve … according to ISO 2631-2:2003". Two readings exist, and both are kept:
//!
//! - [`WmConvention::Curve`], the curve as ISO 8041-1:2017 Table B.9 tabulates it (the factor for
//!   acceleration, 20·lg|W_m,acc|), added to the velocity levels as printed. This is Eq. 3 read
//!   literally, and it reproduces the paper's structure: with the service's own model train T1
//!   (version-1 presets) it gives TVI_1 ≈ 50 dB (paper 51.0–53.5), the weighted peak at 16–50 Hz
//!   the paper describes, and Table 6's soil and distance trends (method §6.1).
//!   Profile `nominal` v4 on.
//! - [`WmConvention::VelocityForm`], |W_m,acc|·f/f3: the same filter re-expressed for velocity, so
//!   that a velocity level weighted with it equals the W_m-weighted acceleration level of ISO
//!   2631-2 up to the constant 20·lg(2π f3). Physically consistent with an acceleration
//!   evaluation, but not the paper's TVI: it weights each band by 20·lg(f/f3) more than the curve
//!   does (10.9 dB at 20 Hz, 22.9 dB at 80 Hz). Profiles `nominal` v1–v3 use it, and keep it.

use super::wm;

/// Which form of W_m a profile adds to the velocity-level terms of W_F,1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum WmConvention {
    /// 20·lg|W_m,acc|: the curve of ISO 8041-1 Table B.9 on velocity levels (paper Eq. 3).
    Curve,
    /// 20·lg(|W_m,acc|·f/f3): W_m converted to a velocity weighting.
    VelocityForm,
}

impl WmConvention {
    pub const ALL: [WmConvention; 2] = [WmConvention::Curve, WmConvention::VelocityForm];

    /// The name callers use.
    pub fn id(self) -> &'static str {
        match self {
            WmConvention::Curve => "wm_curve",
            WmConvention::VelocityForm => "wm_velocity",
        }
    }

    pub fn from_id(id: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.id() == id)
    }

    /// The weighting in dB at `frequency_hz`, to be added to a velocity level.
    pub fn db(self, frequency_hz: f64) -> f64 {
        match self {
            WmConvention::Curve => wm::curve_db(frequency_hz),
            WmConvention::VelocityForm => wm::velocity_db(frequency_hz),
        }
    }

    /// Where the values come from and how they are applied, for a profile's provenance.
    pub fn source(self) -> &'static str {
        match self {
            WmConvention::Curve => {
                "ISO 2631-2:2003 Annex A, filter of ISO 8041-1:2017 Table 3: the W_m curve as \
                 ISO 8041-1 Table B.9 tabulates it (20·lg|W_m,acc|), added to the velocity levels \
                 as paper Eq. 3 writes it (convention `wm_curve`), at exact band centres."
            }
            WmConvention::VelocityForm => {
                "ISO 2631-2:2003 Annex A, filter of ISO 8041-1:2017 Table 3, applied to velocity \
                 (|W_m,acc|·f/f3, convention `wm_velocity`), at exact band centres."
            }
        }
    }

    /// One sentence on what the convention is for.
    pub fn description(self) -> &'static str {
        match self {
            WmConvention::Curve => {
                "The W_m curve of ISO 2631-2 (ISO 8041-1 Table B.9) added to velocity levels, as \
                 paper Eq. 3 reads: the paper's convention (profile nominal v4 on)."
            }
            WmConvention::VelocityForm => {
                "W_m converted to a velocity weighting (|W_m,acc|·f/f3, about flat from 10 to \
                 50 Hz): the level an ISO 2631-2 acceleration evaluation gives, up to a constant; \
                 profiles nominal v1–v3."
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn exact(n: i32) -> f64 {
        10f64.powf(f64::from(n) / 10.0)
    }

    #[test]
    fn an_id_names_its_convention() {
        for c in WmConvention::ALL {
            assert_eq!(WmConvention::from_id(c.id()), Some(c));
        }
        assert_eq!(WmConvention::from_id("wm"), None);
    }

    // The two forms differ by 20·lg(f/f3) exactly: 0 dB at f3 = 5.68 Hz, −15.0 dB at 31.6 Hz.
    #[test]
    fn the_forms_differ_by_twenty_lg_f_over_f3() {
        for n in 0..=24 {
            let f = exact(n);
            let change = WmConvention::Curve.db(f) - WmConvention::VelocityForm.db(f);
            let expected = -20.0 * (f / wm::transition_corner_hz()).log10();
            assert!((change - expected).abs() < 1e-9, "{f} Hz: {change}");
        }
    }
}
