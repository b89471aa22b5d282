//! Physical quantities carried as levels, and the reference values their levels may be given in
//! (method §2). Every level in the domain core is stored re the quantity's canonical reference;
//! other references are converted on the way in and out by exact constants.

use super::units::{
    METRES_PER_INCH, METRES_PER_SECOND_PER_MICROINCH_PER_SECOND, NEWTONS_PER_POUND_FORCE,
    amplitude_ratio_db,
};

/// A reference value a level of some quantity may be expressed in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference {
    /// How callers name it, e.g. `"5e-8 m/s"`.
    pub label: &'static str,
    /// The reference amplitude in SI units of the quantity.
    pub amplitude_si: f64,
}

impl Reference {
    /// The number of dB to add to a level re `self` to express it re `other`: 20·lg(self/other).
    pub fn offset_to_db(self, other: Reference) -> f64 {
        amplitude_ratio_db(self.amplitude_si / other.amplitude_si)
    }
}

/// A quantity expressed as a level. The first of [`Quantity::references`] is canonical: the
/// reference the paper uses, the default of the API, and the one spectra are stored in.
pub trait Quantity: Copy + Send + Sync + 'static {
    /// Name used in messages, e.g. "velocity level".
    const NAME: &'static str;
    /// Symbol of method §2, e.g. "L_v".
    const SYMBOL: &'static str;
    /// SI unit of the underlying amplitude.
    const SI_UNIT: &'static str;
    /// Accepted references, canonical first.
    fn references() -> Vec<Reference>;

    fn canonical_reference() -> Reference {
        Self::references()[0]
    }

    /// The accepted reference with this label.
    fn parse_reference(label: &str) -> Option<Reference> {
        Self::references().into_iter().find(|r| r.label == label)
    }
}

macro_rules! quantity {
    ($(#[$doc:meta])* $name:ident, $display:literal, $symbol:literal, $unit:literal,
     references: [$($reference:expr),+ $(,)?]) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub struct $name;

        impl Quantity for $name {
            const NAME: &'static str = $display;
            const SYMBOL: &'static str = $symbol;
            const SI_UNIT: &'static str = $unit;
            fn references() -> Vec<Reference> {
                vec![$($reference),+]
            }
        }
    };
}

quantity!(
    /// Free-field vibration velocity during a passage, L_v (m/s).
    Velocity, "velocity level", "L_v", "m/s",
    references: [
        // Method §2: the paper's reference for free-field and floor velocity.
        Reference { label: "5e-8 m/s", amplitude_si: 5e-8 },
        // ISO 1683:2015 Table 1 preferred reference for velocity.
        Reference { label: "1e-9 m/s", amplitude_si: 1e-9 },
        // VdB of the FTA manual (2018, §5.1): re 1 micro-inch per second.
        Reference { label: "1 uin/s", amplitude_si: METRES_PER_SECOND_PER_MICROINCH_PER_SECOND },
    ]
);

quantity!(
    /// Line-source transfer mobility, TM_L ((m/s)/(N/√m)).
    LineTransferMobility, "line transfer mobility", "TM_L", "(m/s)/(N/m^0.5)",
    references: [
        Reference { label: "1 (m/s)/(N/m^0.5)", amplitude_si: 1.0 },
        // FTA units: (µin/s)/(lbf/√in).
        Reference {
            label: "1 (uin/s)/(lbf/in^0.5)",
            amplitude_si: METRES_PER_SECOND_PER_MICROINCH_PER_SECOND
                / (NEWTONS_PER_POUND_FORCE / METRES_PER_INCH.sqrt()),
        },
    ]
);

quantity!(
    /// Point-source transfer mobility, TM_P ((m/s)/N), from a hammer impact to a receiver.
    PointTransferMobility, "point transfer mobility", "TM_P", "(m/s)/N",
    references: [
        Reference { label: "1 (m/s)/N", amplitude_si: 1.0 },
        // FTA units: (µin/s)/lbf.
        Reference {
            label: "1 (uin/s)/lbf",
            amplitude_si: METRES_PER_SECOND_PER_MICROINCH_PER_SECOND / NEWTONS_PER_POUND_FORCE,
        },
    ]
);

quantity!(
    /// Force density, L_F (N/√m).
    ForceDensity, "force density", "L_F", "N/m^0.5",
    references: [
        Reference { label: "1 N/m^0.5", amplitude_si: 1.0 },
        Reference {
            label: "1 lbf/in^0.5",
            amplitude_si: NEWTONS_PER_POUND_FORCE / METRES_PER_INCH.sqrt(),
        },
    ]
);

quantity!(
    /// Weighting function for vibration, W_F,1 ((m/s)/(N/√m) = m^{3/2} s⁻¹ N⁻¹, W_m-weighted).
    /// Paper Eq. 3: re 5e-8, so that L_F + W_F,1 is a velocity level re 5e-8 m/s.
    VibrationWeighting, "vibration weighting W_F,1", "W_F,1", "(m/s)/(N/m^0.5)",
    references: [Reference { label: "5e-8 (m/s)/(N/m^0.5)", amplitude_si: 5e-8 }]
);

quantity!(
    /// Weighting function for ground-borne noise, W_F,2 (Pa·√m/N, A-weighted).
    /// Paper Eq. 4: re 2e-5, so that L_F + W_F,2 is a sound pressure level re 2e-5 Pa.
    NoiseWeighting, "noise weighting W_F,2", "W_F,2", "Pa/(N/m^0.5)",
    references: [Reference { label: "2e-5 Pa/(N/m^0.5)", amplitude_si: 2e-5 }]
);

quantity!(
    /// Sound pressure in a room, L_p (Pa): ground-borne noise.
    SoundPressure, "sound pressure level", "L_p", "Pa",
    // IEC 61672-1 / ISO 1683:2015: 20 µPa in air.
    references: [Reference { label: "2e-5 Pa", amplitude_si: 2e-5 }]
);

/// Every reference label some quantity accepts, each once, in the order of the quantities: the
/// values a spectrum's `reference` may take (which ones fit depends on the spectrum's quantity).
pub fn all_reference_labels() -> Vec<&'static str> {
    let mut labels: Vec<&'static str> = Vec::new();
    let all = [
        Velocity::references(),
        LineTransferMobility::references(),
        PointTransferMobility::references(),
        ForceDensity::references(),
        VibrationWeighting::references(),
        NoiseWeighting::references(),
        SoundPressure::references(),
    ];
    for reference in all.into_iter().flatten() {
        if !labels.contains(&reference.label) {
            labels.push(reference.label);
        }
    }
    labels
}

#[cfg(test)]
mod tests {
    use super::*;

    fn offset<Q: Quantity>(from: &str) -> f64 {
        Q::parse_reference(from)
            .unwrap()
            .offset_to_db(Q::canonical_reference())
    }

    // The conversion table of method §2, to the precision it is printed with.
    #[test]
    fn conversions_reproduce_the_method_table() {
        assert!((offset::<Velocity>("1e-9 m/s") - -33.979).abs() < 5e-4);
        assert!((offset::<Velocity>("1 uin/s") - -5.883).abs() < 5e-4);
        assert!((offset::<LineTransferMobility>("1 (uin/s)/(lbf/in^0.5)") - -180.819).abs() < 5e-4);
        assert!((offset::<ForceDensity>("1 lbf/in^0.5") - 28.915).abs() < 5e-4);
        assert!((offset::<PointTransferMobility>("1 (uin/s)/lbf") - -164.867).abs() < 5e-4);
        let lbf_per_root_inch = ForceDensity::parse_reference("1 lbf/in^0.5").unwrap();
        assert!((lbf_per_root_inch.amplitude_si - 27.911).abs() < 5e-4);
    }

    #[test]
    fn velocity_re_one_metre_per_second_is_146_db_above_the_paper_reference() {
        let one = Reference {
            label: "1 m/s",
            amplitude_si: 1.0,
        };
        assert!((one.offset_to_db(Velocity::canonical_reference()) - 146.0206).abs() < 1e-4);
    }

    #[test]
    fn canonical_references_are_the_papers_and_convert_to_themselves() {
        assert_eq!(Velocity::canonical_reference().label, "5e-8 m/s");
        assert_eq!(
            LineTransferMobility::canonical_reference().label,
            "1 (m/s)/(N/m^0.5)"
        );
        assert_eq!(ForceDensity::canonical_reference().label, "1 N/m^0.5");
        assert_eq!(offset::<Velocity>("5e-8 m/s"), 0.0);
        assert!(Velocity::parse_reference("5e-8 m/s ").is_none());
    }
}
