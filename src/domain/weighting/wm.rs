//! Frequency weighting W_m of ISO 2631-2:2003 Annex A (filter definition in ISO 8041-1:2017
//! Table 3), for whole-body vibration in buildings.
//!
//! W_m is a cascade of a band-limiting high-pass (f1, Q1 = 1/√2), a band-limiting low-pass
//! (f2, Q2 = 1/√2) and an acceleration–velocity transition (f3 = f4, Q4 = 0.5, no upward step).
//! With f3 = f4 and Q4 = 0.5 the transition collapses to a first-order low-pass, so the magnitude
//! has a closed form (method §6.1).

/// f1 = 10^−0.1 Hz (ISO 8041-1 Table 3, W_m row).
pub const HIGH_PASS_CORNER_HZ: f64 = 0.794_328_234_724_281_4;
/// f2 = 100 Hz.
pub const LOW_PASS_CORNER_HZ: f64 = 100.0;
/// f3 = f4 = 1/(0.028·2π) Hz.
pub fn transition_corner_hz() -> f64 {
    1.0 / (0.028 * 2.0 * std::f64::consts::PI)
}

fn band_limiting_squared(frequency_hz: f64) -> f64 {
    // Second-order Butterworth high- and low-pass: |H|² = 1/(1 + (f1/f)^4), 1/(1 + (f/f2)^4).
    1.0 / ((1.0 + (HIGH_PASS_CORNER_HZ / frequency_hz).powi(4))
        * (1.0 + (frequency_hz / LOW_PASS_CORNER_HZ).powi(4)))
}

/// |W_m| applied to acceleration (the factor tabulated in ISO 8041-1 Table B.9).
pub fn acceleration_factor(frequency_hz: f64) -> f64 {
    let transition = 1.0 / (1.0 + (frequency_hz / transition_corner_hz()).powi(2));
    (band_limiting_squared(frequency_hz) * transition).sqrt()
}

/// |W_m| applied to velocity: W_m,acc · 2πf · 1/(2π f3), about 1 between 10 and 50 Hz.
pub fn velocity_factor(frequency_hz: f64) -> f64 {
    let transition = 1.0 / (1.0 + (transition_corner_hz() / frequency_hz).powi(2));
    (band_limiting_squared(frequency_hz) * transition).sqrt()
}

/// W_m for velocity in dB, the form profiles `nominal` v1–v3 add in W_F,1 (`WmConvention`).
pub fn velocity_db(frequency_hz: f64) -> f64 {
    20.0 * velocity_factor(frequency_hz).log10()
}

/// The W_m curve in dB, 20·lg|W_m,acc| (ISO 8041-1 Table B.9 as a level): the form paper Eq. 3
/// adds to velocity levels (`WmConvention::Curve`, profile `nominal` v4 on).
pub fn curve_db(frequency_hz: f64) -> f64 {
    20.0 * acceleration_factor(frequency_hz).log10()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn exact(n: i32) -> f64 {
        10f64.powf(f64::from(n) / 10.0)
    }

    // ISO 8041-1:2017 Table B.9 (W_m), factors at exact base-10 centre frequencies, quoted by the
    // method (§6.1) to 4 significant figures.
    #[test]
    fn acceleration_form_reproduces_iso_8041_table_b9() {
        for (n, factor) in [(0, 0.8329), (10, 0.4941), (19, 0.06036)] {
            let value = acceleration_factor(exact(n));
            assert!(
                (value - factor).abs() / factor < 5e-4,
                "{} Hz: {value}",
                exact(n)
            );
        }
    }

    // Method §6.1: 20·lg|W_m,acc| at 1, 10, 31.5 and 80 Hz (exact centres).
    #[test]
    fn curve_spot_values_of_the_method() {
        for (n, db) in [(0, -1.59), (10, -6.12), (15, -15.09), (19, -24.38)] {
            let value = curve_db(exact(n));
            assert!((value - db).abs() < 0.006, "{} Hz: {value}", exact(n));
        }
    }

    #[test]
    fn velocity_form_spot_values_of_the_method() {
        for (n, db) in [(0, -16.68), (10, -1.22), (15, -0.18), (19, -1.48)] {
            let value = velocity_db(exact(n));
            assert!((value - db).abs() < 0.006, "{} Hz: {value}", exact(n));
        }
    }

    #[test]
    fn velocity_form_is_acceleration_form_times_f_over_f3() {
        for f in [1.0, 5.0, 31.6, 200.0] {
            let ratio = velocity_factor(f) / acceleration_factor(f);
            assert!((ratio - f / transition_corner_hz()).abs() < 1e-12 * ratio);
        }
    }

    #[test]
    fn velocity_form_is_within_1_5_db_of_flat_between_10_and_50_hz() {
        for n in 10..=17 {
            assert!(velocity_db(exact(n)).abs() < 1.5);
        }
    }
}
