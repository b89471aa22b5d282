//! Line-source transfer mobility of incoherent point sources along a straight track
//! (method §6.3): |TM_L(d)|² = ∫ TM_P(√(d² + x²))² dx over the struck line, receiver opposite
//! its middle at perpendicular distance d.

use super::halfspace::SurfaceGreen;
use crate::domain::quadrature::Rule;

/// Length of the line of sources.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LineLength {
    /// Integrated until material damping has made the tail negligible (profile v1).
    Infinite,
    /// A struck line of this length in metres, centred on the receiver.
    Finite(f64),
}

/// The tail beyond the integration limit of an infinite line is below this fraction of the power.
const TAIL_FRACTION: f64 = 1e-6;

/// |TM_L| in (m/s)/(N/√m) at perpendicular distance `distance_m`.
pub fn line_transfer_mobility(green: &SurfaceGreen, distance_m: f64, line: LineLength) -> f64 {
    let kappa = green.shear_wavenumber_rad_m();
    // Along-track extent: the Rayleigh power decays like e^{−2γr}/r beyond the far field.
    let attenuation = green.rayleigh_attenuation_per_m();
    let damped_extent = -TAIL_FRACTION.ln() / (2.0 * attenuation);
    let far_onset = green.far_field_onset_m();
    let infinite_end = far_onset.max(distance_m) + damped_extent;
    let half_length = match line {
        LineLength::Infinite => infinite_end,
        LineLength::Finite(length) => (0.5 * length).min(infinite_end),
    };

    // Near field: panels of a Rayleigh wavelength (8 nodes), resolving the interference of body
    // and Rayleigh waves, whose beat is about 1.8 wavelengths long. Far field: smooth Rayleigh decay, panels a fraction of its decay length.
    let wavelength = 2.0 * std::f64::consts::PI / kappa;
    let near_end = if far_onset > distance_m {
        (far_onset * far_onset - distance_m * distance_m)
            .sqrt()
            .min(half_length)
    } else {
        0.0
    };
    let mut rule = Rule::default();
    rule.add_interval(0.0, near_end, wavelength);
    rule.add_interval(
        near_end,
        half_length,
        (0.25 / attenuation).min(distance_m.max(wavelength)),
    );
    let power = 2.0
        * rule.integrate(|x| {
            let r = (distance_m * distance_m + x * x).sqrt();
            green.point_mobility(r).powi(2)
        });
    power.sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::ground::halfspace::{HalfSpace, LambDiscretisation};

    fn tm_l_db(
        frequency_hz: f64,
        distance_m: f64,
        line: LineLength,
        disc: LambDiscretisation,
    ) -> f64 {
        let green = SurfaceGreen::new(&HalfSpace::medium_soil(), frequency_hz, disc);
        20.0 * line_transfer_mobility(&green, distance_m, line).log10()
    }

    // Method §6.3 spot values at 16 m, dB re 1 (m/s)/(N/√m), at the exact band centres.
    #[test]
    fn nominal_soil_reproduces_the_method_spot_values() {
        let d = LambDiscretisation::default();
        for (band_hz, expected) in [
            (10.0, -146.0),
            (10f64.powf(1.6), -133.7),
            (10f64.powf(1.9), -130.1),
        ] {
            let value = tm_l_db(band_hz, 16.0, LineLength::Infinite, d);
            assert!((value - expected).abs() < 0.15, "{band_hz} Hz: {value} dB");
        }
    }

    // Against a discretisation finer in every respect whose far-field onset lies beyond every
    // distance that matters, so that the pole-only far field is itself checked.
    #[test]
    fn quadrature_is_converged_to_better_than_0_05_db() {
        let d = LambDiscretisation::default();
        for n in [0, 6, 16, 20, 21, 23, 24] {
            let band_hz = 10f64.powf(f64::from(n) / 10.0);
            let coarse = tm_l_db(band_hz, 16.0, LineLength::Infinite, d);
            let fine = tm_l_db(band_hz, 16.0, LineLength::Infinite, d.refined());
            assert!(
                (coarse - fine).abs() < 0.05,
                "{band_hz} Hz: {coarse} vs {fine}"
            );
        }
    }

    // Method §6.3: for this soil a 200 m line gives up to 0.7 dB less than the infinite one below
    // 16 Hz, a 100 m line up to 1.3 dB less, and no difference above about 30 Hz.
    #[test]
    fn finite_lines_lose_low_frequency_power_only() {
        let d = LambDiscretisation::default();
        let loss = |f: f64, length: f64| {
            tm_l_db(f, 16.0, LineLength::Infinite, d)
                - tm_l_db(f, 16.0, LineLength::Finite(length), d)
        };
        let at_1hz_200 = loss(1.0, 200.0);
        let at_1hz_100 = loss(1.0, 100.0);
        assert!(at_1hz_100 > at_1hz_200 && at_1hz_200 > 0.0);
        assert!((0.4..=1.0).contains(&at_1hz_200), "{at_1hz_200}");
        assert!((0.9..=1.6).contains(&at_1hz_100), "{at_1hz_100}");
        let at_63hz_100 = loss(10f64.powf(1.8), 100.0);
        assert!(at_63hz_100 < 0.05, "{at_63hz_100}");
    }

    #[test]
    fn line_mobility_falls_with_distance() {
        let d = LambDiscretisation::default();
        for f in [4.0, 31.6, 100.0] {
            let values: Vec<f64> = [8.0, 12.0, 16.0, 32.0]
                .iter()
                .map(|&r| tm_l_db(f, r, LineLength::Infinite, d))
                .collect();
            assert!(values.windows(2).all(|w| w[1] < w[0]), "{f} Hz: {values:?}");
        }
    }
}
