//! The phase velocity of the fundamental Rayleigh mode of a layered ground: what SASW and MASW
//! surveys measure (ISO/TS 14837-32:2015 §6.3), for the identification of a site's ground.
//!
//! The mode is a root of the elastic ground's secular function det K(ω/c, ω) (the free-surface
//! stiffness of [`LayeredGround::elastic_secular_function`], the stiffness-matrix method of
//! Kausel & Roësset 1981), searched between 0.8 times the slowest S-wave speed (a half-space's
//! Rayleigh wave travels at 0.87–0.96 of its S-wave speed) and the half-space's S-wave speed,
//! above which a mode leaks into the half-space. Material damping is left out, as dispersion
//! analyses do.

use std::f64::consts::PI;

use super::LayeredGround;

/// Phase velocities scanned for the first sign change of the secular function: log-spaced.
const SCAN_POINTS: usize = 600;
/// Bisections of a bracketing pair (the bracket shrinks to 2⁻⁶⁰ of a scan step).
const BISECTIONS: usize = 60;

/// The fundamental Rayleigh mode's phase velocity at `frequency_hz`, m/s; none where the mode
/// does not travel slower than the half-space's S waves (it leaks, or the ground softens with
/// depth so that no mode is trapped).
pub fn fundamental_rayleigh_phase_velocity_m_s(
    ground: &LayeredGround,
    frequency_hz: f64,
) -> Option<f64> {
    let omega = 2.0 * PI * frequency_hz;
    let secular = |c: f64| ground.elastic_secular_function(omega / c, omega);
    let low = 0.8 * ground.slowest_s_wave_m_s();
    let high = ground.halfspace().s_wave_m_s() * (1.0 - 1e-9);
    if low >= high || low.is_nan() || high.is_nan() {
        return None;
    }
    let ratio = (high / low).powf(1.0 / (SCAN_POINTS - 1) as f64);
    let mut previous = (low, secular(low));
    for i in 1..SCAN_POINTS {
        let c = if i == SCAN_POINTS - 1 {
            high
        } else {
            low * ratio.powi(i as i32)
        };
        let value = secular(c);
        if previous.1.signum() != value.signum()
            && let Some(root) = root_between(&secular, previous, (c, value))
        {
            return Some(root);
        }
        previous = (c, value);
    }
    None
}

/// The root of `f` in the bracket `a`–`b` (whose values differ in sign), or none when the sign
/// changes through a pole (the secular function has poles at the layers' own resonances): at a
/// pole |f| grows as the bracket shrinks, at a root it falls.
fn root_between(f: &impl Fn(f64) -> f64, a: (f64, f64), b: (f64, f64)) -> Option<f64> {
    let (mut a, mut b) = (a, b);
    let start = a.1.abs().min(b.1.abs());
    for _ in 0..BISECTIONS {
        let middle = 0.5 * (a.0 + b.0);
        let value = f(middle);
        if value == 0.0 {
            return Some(middle);
        }
        if value.signum() == a.1.signum() {
            a = (middle, value);
        } else {
            b = (middle, value);
        }
    }
    let end = a.1.abs().min(b.1.abs());
    (end.is_finite() && end < start).then_some(0.5 * (a.0 + b.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::ground::{HalfSpace, Layer};

    fn soil(s_wave_m_s: f64, poisson: f64) -> HalfSpace {
        let p = s_wave_m_s * ((2.0 - 2.0 * poisson) / (1.0 - 2.0 * poisson)).sqrt();
        HalfSpace::new(s_wave_m_s, p, 1800.0, 0.03).unwrap()
    }

    /// A homogeneous half-space does not disperse: its one mode is the Rayleigh wave, at the
    /// speed of the closed-form Rayleigh equation, at every frequency.
    #[test]
    fn a_half_space_carries_its_rayleigh_wave_at_every_frequency() {
        for (s_wave, poisson) in [(100.0, 0.25), (250.0, 0.33), (400.0, 0.45)] {
            let half_space = soil(s_wave, poisson);
            let ground = LayeredGround::homogeneous(half_space);
            for f in [2.0, 10.0, 63.0, 200.0] {
                let c = fundamental_rayleigh_phase_velocity_m_s(&ground, f).unwrap();
                let expected = half_space.rayleigh_wave_m_s();
                assert!(
                    (c / expected - 1.0).abs() < 1e-6,
                    "{f} Hz: {c} vs {expected}"
                );
            }
        }
    }

    /// Soft layers over a stiff half-space against `disba` 0.7.0 (BSD-3, Python registry; its
    /// fast delta-matrix method, an independent formulation), `scripts/disba_oracle.py`, which
    /// printed these values; they agree within 3e-5.
    #[test]
    fn layered_grounds_disperse_as_disba_computes() {
        let one_layer = LayeredGround::new(
            vec![Layer {
                thickness_m: 3.0,
                soil: soil(120.0, 0.3),
            }],
            soil(300.0, 0.3),
        )
        .unwrap();
        let two_layers = LayeredGround::new(
            vec![
                Layer {
                    thickness_m: 2.0,
                    soil: soil(100.0, 0.35),
                },
                Layer {
                    thickness_m: 6.0,
                    soil: soil(200.0, 0.3),
                },
            ],
            soil(400.0, 0.25),
        )
        .unwrap();
        for (ground, oracle) in [
            (&one_layer, &ONE_LAYER_DISBA),
            (&two_layers, &TWO_LAYERS_DISBA),
        ] {
            for &(f, expected) in oracle.iter() {
                let c = fundamental_rayleigh_phase_velocity_m_s(ground, f).unwrap();
                assert!(
                    (c / expected - 1.0).abs() < 3e-5,
                    "{f} Hz: {c} vs disba {expected}"
                );
            }
        }
    }

    const ONE_LAYER_DISBA: [(f64, f64); 12] = [
        (2.0, 271.3543),
        (4.0, 263.5782),
        (5.0, 259.2965),
        (8.0, 244.9248),
        (10.0, 234.5137),
        (16.0, 180.9495),
        (20.0, 133.6656),
        (31.5, 113.9513),
        (40.0, 112.0737),
        (63.0, 111.3283),
        (80.0, 111.2940),
        (125.0, 111.2896),
    ];
    const TWO_LAYERS_DISBA: [(f64, f64); 12] = [
        (2.0, 348.2893),
        (4.0, 325.5484),
        (5.0, 313.1224),
        (8.0, 269.0396),
        (10.0, 222.5232),
        (16.0, 159.0256),
        (20.0, 136.1010),
        (31.5, 99.7745),
        (40.0, 95.6470),
        (63.0, 93.6913),
        (80.0, 93.5376),
        (125.0, 93.5017),
    ];
}
