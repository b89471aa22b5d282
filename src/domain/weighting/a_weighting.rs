//! A-weighting of IEC 61672-1:2013 Annex E (Eq. E.6 with the pole frequencies of E.3 and E.4).

/// Pole frequencies f1…f4 in Hz (IEC 61672-1 Annex E.4.1 / E.3.1).
const F1_HZ: f64 = 20.598_997;
const F2_HZ: f64 = 107.652_65;
const F3_HZ: f64 = 737.862_23;
const F4_HZ: f64 = 12_194.217;
/// Normalisation A_1000 so that A(1000 Hz) = 0 dB (IEC 61672-1 E.4.3: −2.000 dB to 3 decimals).
const A_1000_DB: f64 = -1.999_7;

/// A-weighting in dB at a frequency in Hz.
pub fn a_weighting_db(frequency_hz: f64) -> f64 {
    let f2 = frequency_hz * frequency_hz;
    let response = F4_HZ.powi(2) * f2 * f2
        / ((f2 + F1_HZ.powi(2))
            * (f2 + F2_HZ.powi(2)).sqrt()
            * (f2 + F3_HZ.powi(2)).sqrt()
            * (f2 + F4_HZ.powi(2)));
    20.0 * response.log10() - A_1000_DB
}

#[cfg(test)]
mod tests {
    use super::*;

    // IEC 61672-1:2013 Table 3: A-weightings at nominal frequencies 10–315 Hz, rounded to 0.1 dB
    // from the formula evaluated at the exact base-10 frequencies.
    const IEC_61672_TABLE_3: [(i32, f64); 16] = [
        (10, -70.4),
        (11, -63.4),
        (12, -56.7),
        (13, -50.5),
        (14, -44.7),
        (15, -39.4),
        (16, -34.6),
        (17, -30.2),
        (18, -26.2),
        (19, -22.5),
        (20, -19.1),
        (21, -16.1),
        (22, -13.4),
        (23, -10.9),
        (24, -8.6),
        (25, -6.6),
    ];

    #[test]
    fn reproduces_the_iec_61672_table_to_its_rounding() {
        for (n, tabulated) in IEC_61672_TABLE_3 {
            let value = a_weighting_db(10f64.powf(f64::from(n) / 10.0));
            assert!((value - tabulated).abs() <= 0.05 + 1e-9, "n {n}: {value}");
        }
    }

    #[test]
    fn is_zero_at_1_khz_and_matches_the_method_spot_values() {
        assert!(a_weighting_db(1000.0).abs() < 1e-3);
        for (n, db) in [(10, -70.43), (15, -39.44), (20, -19.14), (24, -8.63)] {
            let value = a_weighting_db(10f64.powf(f64::from(n) / 10.0));
            assert!((value - db).abs() < 0.006, "n {n}: {value}");
        }
    }
}
