//! Lamb's problem: vertical harmonic point load on the surface of a homogeneous visco-elastic
//! half-space (method §6.3).
//!
//! Time convention e^{+iωt}; hysteretic damping enters through complex wave speeds
//! c* = c·√(1 + 2iβ). The vertical surface displacement per unit force is the Hankel integral
//!
//! ```text
//! u_z(r)/Q = 1/(2π G*) ∫₀^∞ k_T² α k / F(k) · J₀(k r) dk,
//! F(k) = (2k² − k_T²)² − 4 k² α β_s,  α = √(k² − k_L²),  β_s = √(k² − k_T²).
//! ```
//!
//! It is evaluated in the dimensionless wavenumber s = k/κ with κ = ω/c_s (real), so that the
//! integrand depends on frequency only through ρ = κ r. Two asymptotic terms are subtracted and
//! added back analytically, which makes the remainder decay like s⁻⁴:
//!
//! - the constant large-s limit C: ∫₀^∞ C J₀(sρ) ds = C/ρ (this alone is the Boussinesq solution);
//! - the s⁻² term D: D·s/(s² + 1)^{3/2}, whose Hankel transform is D·e^{−ρ}.
//!
//! Beyond ρ = `far_field_onset` (many Rayleigh wavelengths) the displacement is the Rayleigh-pole
//! contribution −iπ·Res·H₀⁽²⁾(s_R ρ); body waves there are smaller by a factor ρ^{-3/2}.
//! `docs/ground-model.md` derives both steps; the tests check them against each other.

use crate::domain::readable::readable;

use num_complex::Complex64;

use super::bessel_j0;
use crate::domain::quadrature::{NODES_PER_PANEL, Rule, UniformPanels};

/// Why half-space parameters are not physical.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum HalfSpaceError {
    #[error("{name} must be a finite positive number, got {}", readable(.value))]
    NotPositive { name: &'static str, value: f64 },
    #[error("damping ratio must lie in (0, 0.5), got {}", readable(.0))]
    DampingOutOfRange(f64),
    #[error(
        "P-wave speed {} m/s must exceed √(4/3) × the S-wave speed {} m/s (Poisson's ratio in (−1, 0.5))",
        readable(.p_wave_m_s),
        readable(.s_wave_m_s)
    )]
    PoissonOutOfRange { s_wave_m_s: f64, p_wave_m_s: f64 },
}

/// A homogeneous visco-elastic half-space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HalfSpace {
    s_wave_m_s: f64,
    p_wave_m_s: f64,
    density_kg_m3: f64,
    /// Hysteretic damping ratio β, equal for P and S waves.
    damping_ratio: f64,
}

impl HalfSpace {
    pub fn new(
        s_wave_m_s: f64,
        p_wave_m_s: f64,
        density_kg_m3: f64,
        damping_ratio: f64,
    ) -> Result<Self, HalfSpaceError> {
        for (name, value) in [
            ("S-wave speed", s_wave_m_s),
            ("P-wave speed", p_wave_m_s),
            ("density", density_kg_m3),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(HalfSpaceError::NotPositive { name, value });
            }
        }
        // Without damping the Rayleigh pole lies on the real axis and the real-axis quadrature
        // does not converge; above 0.5 the complex-speed model is meaningless.
        if !(damping_ratio > 0.0 && damping_ratio < 0.5) {
            return Err(HalfSpaceError::DampingOutOfRange(damping_ratio));
        }
        if p_wave_m_s * p_wave_m_s <= 4.0 / 3.0 * s_wave_m_s * s_wave_m_s {
            return Err(HalfSpaceError::PoissonOutOfRange {
                s_wave_m_s,
                p_wave_m_s,
            });
        }
        Ok(Self {
            s_wave_m_s,
            p_wave_m_s,
            density_kg_m3,
            damping_ratio,
        })
    }

    /// The medium soil of the paper (§4): S 200 m/s, P 400 m/s, 1800 kg/m³, damping ratio 0.025.
    pub fn medium_soil() -> Self {
        Self::new(200.0, 400.0, 1800.0, 0.025).expect("paper parameters are physical")
    }

    pub fn s_wave_m_s(&self) -> f64 {
        self.s_wave_m_s
    }
    pub fn p_wave_m_s(&self) -> f64 {
        self.p_wave_m_s
    }
    pub fn density_kg_m3(&self) -> f64 {
        self.density_kg_m3
    }
    pub fn damping_ratio(&self) -> f64 {
        self.damping_ratio
    }

    /// Poisson's ratio from the wave speeds: ν = (c_p² − 2c_s²) / (2(c_p² − c_s²)).
    pub fn poisson_ratio(&self) -> f64 {
        let (p2, s2) = (self.p_wave_m_s.powi(2), self.s_wave_m_s.powi(2));
        (p2 - 2.0 * s2) / (2.0 * (p2 - s2))
    }

    /// Shear modulus G = ρ c_s² in Pa (undamped).
    pub fn shear_modulus_pa(&self) -> f64 {
        self.density_kg_m3 * self.s_wave_m_s.powi(2)
    }

    /// Complex shear modulus G* = ρ c_s² (1 + 2iβ).
    pub fn complex_shear_modulus_pa(&self) -> Complex64 {
        self.shear_modulus_pa() * Complex64::new(1.0, 2.0 * self.damping_ratio)
    }

    /// Speed of the undamped Rayleigh wave, root of the Rayleigh equation
    /// (2 − ξ²)² = 4 √(1 − ξ² c_s²/c_p²) √(1 − ξ²), ξ = c_R/c_s, by bisection.
    pub fn rayleigh_wave_m_s(&self) -> f64 {
        let ratio2 = (self.s_wave_m_s / self.p_wave_m_s).powi(2);
        let rayleigh = |xi: f64| {
            let x2 = xi * xi;
            (2.0 - x2).powi(2) - 4.0 * (1.0 - x2 * ratio2).sqrt() * (1.0 - x2).sqrt()
        };
        // Besides the trivial root at 0, the function is negative just above 0 and positive at 1.
        let (mut low, mut high) = (1e-3, 1.0);
        for _ in 0..200 {
            let mid = 0.5 * (low + high);
            if rayleigh(mid) < 0.0 {
                low = mid
            } else {
                high = mid
            }
        }
        0.5 * (low + high) * self.s_wave_m_s
    }
}

/// Discretisation of the Hankel integral. The defaults converge the line transfer mobility to
/// better than 0.05 dB (tested against a refined discretisation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LambDiscretisation {
    /// ρ = κr beyond which only the Rayleigh pole is kept.
    pub far_field_onset: f64,
    /// Upper limit of the wavenumber integral, in s = k/κ.
    pub max_wavenumber: f64,
    /// Panel width near branch points and pole, as a fraction of the pole's half-width Im(s_R).
    pub pole_panel_fraction: f64,
    /// Panel width elsewhere, in half periods of J₀(sρ) at ρ = `far_field_onset`.
    pub oscillation_panel_fraction: f64,
}

impl Default for LambDiscretisation {
    fn default() -> Self {
        Self {
            far_field_onset: 150.0,
            max_wavenumber: 6.0,
            pole_panel_fraction: 0.33,
            oscillation_panel_fraction: 2.0,
        }
    }
}

impl LambDiscretisation {
    /// Twice as fine in every respect and with the far field pushed beyond ρ = 400, for
    /// convergence checks.
    pub fn refined(self) -> Self {
        Self {
            far_field_onset: (2.0 * self.far_field_onset).max(400.0),
            max_wavenumber: 2.0 * self.max_wavenumber,
            pole_panel_fraction: 0.5 * self.pole_panel_fraction,
            oscillation_panel_fraction: 0.5 * self.oscillation_panel_fraction,
        }
    }
}

/// Dimensionless wavenumbers of the P and S waves, t = k/κ, with damping.
#[derive(Clone, Copy, Debug)]
struct Wavenumbers {
    /// (k_L/κ)²
    l2: Complex64,
    /// (k_T/κ)²
    t2: Complex64,
}

impl Wavenumbers {
    fn alpha(&self, s: Complex64) -> Complex64 {
        // Principal square root: non-negative real part, waves decaying with depth.
        (s * s - self.l2).sqrt()
    }
    fn beta(&self, s: Complex64) -> Complex64 {
        (s * s - self.t2).sqrt()
    }
    /// Rayleigh denominator F(s) = (2s² − t_T²)² − 4 s² α β.
    fn rayleigh_denominator(&self, s: Complex64) -> Complex64 {
        let b = 2.0 * s * s - self.t2;
        b * b - 4.0 * s * s * self.alpha(s) * self.beta(s)
    }
    /// dF/ds.
    fn rayleigh_denominator_derivative(&self, s: Complex64) -> Complex64 {
        let (a, b) = (self.alpha(s), self.beta(s));
        let c = 2.0 * s * s - self.t2;
        8.0 * s * c - 8.0 * s * a * b - 4.0 * s * s * (s / a * b + a * s / b)
    }
    /// Integrand numerator t_T² α s.
    fn numerator(&self, s: Complex64) -> Complex64 {
        self.t2 * self.alpha(s) * s
    }
    /// Integrand t_T² α s / F(s).
    fn integrand(&self, s: f64) -> Complex64 {
        let s = Complex64::new(s, 0.0);
        self.numerator(s) / self.rayleigh_denominator(s)
    }
    /// Large-s limit C = t_T² / (2 (t_L² − t_T²)); real and equal to −(1 − ν).
    fn limit(&self) -> Complex64 {
        self.t2 / (2.0 * (self.l2 - self.t2))
    }
    /// Coefficient D of the s⁻² term: integrand = C + D/s² + O(s⁻⁴).
    fn second_order(&self) -> Complex64 {
        let (p, q) = (self.l2, self.t2);
        let e = q * q + (p - q) * (p - q) / 2.0;
        -self.limit() * (p / 2.0 + e / (2.0 * (p - q)))
    }
}

/// Coefficients (c₁, c₃) of the large-wavenumber expansion of the dimensionless vertical surface
/// compliance h(s) = G*·κ·H(k) = c₁/s + c₃/s³ + O(s⁻⁵), s = k/κ, κ = ω/c_s: the Hankel
/// integrand's terms C and D above, divided by s and with the sign of a compliance (the
/// track–ground model subtracts them and adds their transforms back in closed form).
pub(crate) fn compliance_asymptote(half_space: &HalfSpace) -> (Complex64, Complex64) {
    let damping = Complex64::new(1.0, 2.0 * half_space.damping_ratio);
    let wavenumbers = Wavenumbers {
        l2: (half_space.s_wave_m_s / half_space.p_wave_m_s).powi(2) / damping,
        t2: 1.0 / damping,
    };
    (-wavenumbers.limit(), -wavenumbers.second_order())
}

/// The surface Green's function of a half-space at one frequency: vertical displacement per unit
/// vertical force at any distance, evaluated from precomputed quadrature nodes.
#[derive(Clone, Debug)]
pub struct SurfaceGreen {
    angular_frequency: f64,
    /// κ = ω/c_s in rad/m.
    shear_wavenumber: f64,
    /// 1/(2π G*) in 1/Pa.
    prefactor: Complex64,
    limit: Complex64,
    second_order: Complex64,
    /// Nodes s_j and weights w_j·(integrand − subtracted terms)(s_j), laid out in `intervals`.
    nodes: Vec<f64>,
    weighted_remainder: Vec<Complex64>,
    intervals: Vec<UniformPanels>,
    rayleigh_pole: Complex64,
    rayleigh_residue: Complex64,
    far_field_onset: f64,
}

impl SurfaceGreen {
    pub fn new(half_space: &HalfSpace, frequency_hz: f64, disc: LambDiscretisation) -> Self {
        let omega = 2.0 * std::f64::consts::PI * frequency_hz;
        let kappa = omega / half_space.s_wave_m_s;
        let damping = Complex64::new(1.0, 2.0 * half_space.damping_ratio);
        let speed_ratio2 = (half_space.s_wave_m_s / half_space.p_wave_m_s).powi(2);
        let wavenumbers = Wavenumbers {
            l2: speed_ratio2 / damping,
            t2: 1.0 / damping,
        };
        let limit = wavenumbers.limit();
        let second_order = wavenumbers.second_order();

        // Damped Rayleigh pole: the undamped root scaled by t_T (equal damping of P and S scales
        // every wavenumber alike), polished by Newton's method.
        let undamped = half_space.s_wave_m_s / half_space.rayleigh_wave_m_s();
        let mut pole = undamped * wavenumbers.t2.sqrt();
        for _ in 0..20 {
            let step = wavenumbers.rayleigh_denominator(pole)
                / wavenumbers.rayleigh_denominator_derivative(pole);
            pole -= step;
            if step.norm() < 1e-15 {
                break;
            }
        }
        let residue =
            wavenumbers.numerator(pole) / wavenumbers.rayleigh_denominator_derivative(pole);

        let rule = Self::wavenumber_rule(&wavenumbers, pole, disc);
        let weighted_remainder = rule
            .nodes
            .iter()
            .zip(&rule.weights)
            .map(|(&s, &w)| {
                let subtracted = limit + second_order * s / (s * s + 1.0).powf(1.5);
                w * (wavenumbers.integrand(s) - subtracted)
            })
            .collect();

        Self {
            angular_frequency: omega,
            shear_wavenumber: kappa,
            prefactor: 1.0 / (2.0 * std::f64::consts::PI * half_space.complex_shear_modulus_pa()),
            limit,
            second_order,
            nodes: rule.nodes,
            weighted_remainder,
            intervals: rule.intervals,
            rayleigh_pole: pole,
            rayleigh_residue: residue,
            far_field_onset: disc.far_field_onset,
        }
    }

    /// Panels: fine around the branch points k_L, k_T and the Rayleigh pole, where the integrand
    /// varies on the scale of the damping; elsewhere fine enough for J₀(sρ) up to the far field.
    fn wavenumber_rule(
        wavenumbers: &Wavenumbers,
        pole: Complex64,
        disc: LambDiscretisation,
    ) -> Rule {
        let half_width = pole.im.abs();
        let fine = disc.pole_panel_fraction * half_width;
        let coarse = (disc.oscillation_panel_fraction * std::f64::consts::PI
            / disc.far_field_onset)
            .max(fine);
        let fine_start = 0.5 * wavenumbers.l2.sqrt().re;
        let fine_end = (pole.re + 30.0 * half_width).min(disc.max_wavenumber);
        let mut rule = Rule::default();
        rule.add_interval(0.0, fine_start, coarse);
        rule.add_interval(fine_start, fine_end, fine);
        rule.add_interval(fine_end, disc.max_wavenumber, coarse);
        rule
    }

    pub fn angular_frequency(&self) -> f64 {
        self.angular_frequency
    }

    /// κ = ω/c_s in rad/m.
    pub fn shear_wavenumber_rad_m(&self) -> f64 {
        self.shear_wavenumber
    }

    /// Im of the Rayleigh wavenumber in 1/m (amplitude attenuation rate of the Rayleigh wave).
    pub fn rayleigh_attenuation_per_m(&self) -> f64 {
        self.rayleigh_pole.im.abs() * self.shear_wavenumber
    }

    /// ρ beyond which the far-field (Rayleigh) form is used, in metres.
    pub fn far_field_onset_m(&self) -> f64 {
        self.far_field_onset / self.shear_wavenumber
    }

    /// Vertical surface displacement per unit vertical force at distance `r_m`, in m/N.
    pub fn displacement_m_per_n(&self, r_m: f64) -> Complex64 {
        let rho = self.shear_wavenumber * r_m;
        if rho > self.far_field_onset {
            return self.rayleigh_displacement_m_per_n(r_m);
        }
        let remainder = self.remainder(rho);
        let integral = self.limit / rho + self.second_order * (-rho).exp() + remainder;
        self.prefactor * self.shear_wavenumber * integral
    }

    /// Σ_j w_j·(integrand − subtracted terms)(s_j)·J₀(s_j ρ): nearly all the time of a profile.
    /// The same node of consecutive panels is a fixed step apart, so sin and cos of s_j ρ are
    /// stepped by rotation (re-seeded every [`RESEED_PANELS`] panels, which keeps their drift
    /// near 1e-14) and J₀ of large arguments is its Hankel expansion given them.
    fn remainder(&self, rho: f64) -> Complex64 {
        let mut total = Complex64::new(0.0, 0.0);
        for interval in &self.intervals {
            let (step_sin, step_cos) = (interval.width * rho).sin_cos();
            for node in 0..NODES_PER_PANEL {
                let (mut sin, mut cos) = (0.0, 0.0);
                for panel in 0..interval.panels {
                    let index = interval.first_node + panel * NODES_PER_PANEL + node;
                    let x = self.nodes[index] * rho;
                    if panel % RESEED_PANELS == 0 {
                        (sin, cos) = x.sin_cos();
                    }
                    let j0 = if x < bessel_j0::ASYMPTOTIC_FROM {
                        libm::j0(x)
                    } else {
                        bessel_j0::j0_asymptotic(x, sin, cos)
                    };
                    total += self.weighted_remainder[index] * j0;
                    (sin, cos) = (
                        sin * step_cos + cos * step_sin,
                        cos * step_cos - sin * step_sin,
                    );
                }
            }
        }
        total
    }

    /// The Rayleigh-pole contribution alone, −iπ·Res·H₀⁽²⁾(s_R ρ), in m/N.
    pub fn rayleigh_displacement_m_per_n(&self, r_m: f64) -> Complex64 {
        let rho = self.shear_wavenumber * r_m;
        let hankel = hankel2_zero_large_argument(self.rayleigh_pole * rho);
        let integral = Complex64::new(0.0, -std::f64::consts::PI) * self.rayleigh_residue * hankel;
        self.prefactor * self.shear_wavenumber * integral
    }

    /// Point transfer mobility |v_z/Q| = ω |u_z/Q| in (m/s)/N.
    pub fn point_mobility(&self, r_m: f64) -> f64 {
        self.angular_frequency * self.displacement_m_per_n(r_m).norm()
    }
}

/// Panels between fresh evaluations of sin and cos in [`SurfaceGreen::remainder`].
const RESEED_PANELS: usize = 32;

/// H₀⁽²⁾(z) by its Hankel asymptotic expansion (Abramowitz & Stegun 9.2.8), accurate to about
/// 1e-8 for |z| ≥ 20 with the terms kept here.
fn hankel2_zero_large_argument(z: Complex64) -> Complex64 {
    let inv = 1.0 / z;
    let inv2 = inv * inv;
    // P(0, z) and Q(0, z) of A&S 9.2.9 and 9.2.10 with μ = 0.
    let p = 1.0 - 9.0 / 128.0 * inv2 + 3675.0 / 32768.0 * inv2 * inv2;
    let q = -inv / 8.0 + 75.0 / 1024.0 * inv * inv2 - 59535.0 / 262_144.0 * inv * inv2 * inv2;
    let phase = z - std::f64::consts::FRAC_PI_4;
    (2.0 / (std::f64::consts::PI * z)).sqrt()
        * (Complex64::new(0.0, -1.0) * phase).exp()
        * (p - Complex64::i() * q)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn db(ratio: f64) -> f64 {
        20.0 * ratio.log10()
    }

    #[test]
    fn medium_soil_has_poisson_ratio_one_third_and_rayleigh_speed_near_0_93_cs() {
        let soil = HalfSpace::medium_soil();
        assert!((soil.poisson_ratio() - 1.0 / 3.0).abs() < 1e-12);
        // Viktorov's approximation c_R/c_s ≈ (0.87 + 1.12ν)/(1 + ν) = 0.9325 for ν = 1/3.
        let ratio = soil.rayleigh_wave_m_s() / soil.s_wave_m_s();
        assert!((ratio - 0.9325).abs() < 1e-3, "{ratio}");
    }

    #[test]
    fn unphysical_soils_are_refused() {
        assert!(HalfSpace::new(200.0, 200.0, 1800.0, 0.025).is_err());
        assert!(HalfSpace::new(-1.0, 400.0, 1800.0, 0.025).is_err());
        assert!(HalfSpace::new(200.0, 400.0, 1800.0, 0.0).is_err());
        assert!(HalfSpace::new(200.0, 400.0, f64::NAN, 0.025).is_err());
    }

    #[test]
    fn integrand_has_the_asymptotic_terms_that_are_subtracted() {
        let soil = HalfSpace::medium_soil();
        let damping = Complex64::new(1.0, 2.0 * soil.damping_ratio());
        let w = Wavenumbers {
            l2: 0.25 / damping,
            t2: 1.0 / damping,
        };
        // C = −(1 − ν): the static (Boussinesq) constant.
        assert!((w.limit() - Complex64::new(-2.0 / 3.0, 0.0)).norm() < 1e-12);
        for s in [30.0, 60.0] {
            let d_estimate = (w.integrand(s) - w.limit()) * s * s;
            assert!(
                (d_estimate - w.second_order()).norm() < 2.0 / (s * s),
                "{s}"
            );
        }
    }

    // Boussinesq (1885): static vertical displacement under a surface point load,
    // u_z = Q (1 − ν) / (2π G r); at low frequency with the complex modulus G*.
    #[test]
    fn static_limit_is_boussinesq() {
        let soil = HalfSpace::medium_soil();
        let green = SurfaceGreen::new(&soil, 0.01, LambDiscretisation::default());
        for r in [1.0, 5.0] {
            let numeric = green.displacement_m_per_n(r).norm();
            let boussinesq = (1.0 - soil.poisson_ratio())
                / (2.0 * std::f64::consts::PI * soil.complex_shear_modulus_pa().norm() * r);
            assert!(
                (numeric / boussinesq - 1.0).abs() < 2e-3,
                "r {r}: {numeric} vs {boussinesq}"
            );
        }
    }

    // Near the load u_z·2πG*/κ = C/ρ + K + O(ρ), with K = ∫₀^∞ (I(s) − C) ds. K is computed here
    // independently (no Bessel function, no subtracted D term, a far longer range) and checks the
    // remainder quadrature, which the Boussinesq term alone does not.
    #[test]
    fn near_field_constant_matches_an_independent_integral() {
        let soil = HalfSpace::medium_soil();
        let green = SurfaceGreen::new(&soil, 1.0, LambDiscretisation::default());
        let damping = Complex64::new(1.0, 2.0 * soil.damping_ratio());
        let w = Wavenumbers {
            l2: 0.25 / damping,
            t2: 1.0 / damping,
        };
        let mut rule = Rule::default();
        rule.add_interval(0.0, 3.0, 1e-3);
        rule.add_interval(3.0, 400.0, 0.05);
        let integrand =
            |part: fn(Complex64) -> f64| rule.integrate(|s| part(w.integrand(s) - w.limit()));
        // Beyond s = 400 the integrand is D/s² to 1e-6; its tail is D/400.
        let independent =
            Complex64::new(integrand(|z| z.re), integrand(|z| z.im)) + w.second_order() / 400.0;
        let rho = 1e-3;
        let r = rho / green.shear_wavenumber_rad_m();
        let numeric = green.displacement_m_per_n(r) / (green.prefactor * green.shear_wavenumber)
            - w.limit() / rho;
        let misfit = (numeric - independent).norm() / independent.norm();
        assert!(
            misfit < 5e-3,
            "numeric {numeric}, independent {independent}"
        );
    }

    // Far from the load the Rayleigh wave dominates: body waves decay like r⁻² along the surface,
    // the Rayleigh wave like r^-1/2.
    #[test]
    fn far_field_tends_to_the_rayleigh_pole_contribution() {
        let soil = HalfSpace::medium_soil();
        let disc = LambDiscretisation {
            far_field_onset: 200.0,
            ..LambDiscretisation::default()
        };
        let green = SurfaceGreen::new(&soil, 20.0, disc);
        let kappa = green.shear_wavenumber_rad_m();
        let misfit =
            |rho: f64| {
                let r = rho / kappa;
                db(green.displacement_m_per_n(r).norm()
                    / green.rayleigh_displacement_m_per_n(r).norm())
                .abs()
            };
        // Near the load the body waves interfere with the Rayleigh wave by up to about 1 dB; many
        // wavelengths out only the more slowly damped surface P wave is left, at a fifth of that.
        let worst = |from: f64, to: f64| {
            (0..=40)
                .map(|i| misfit(from + (to - from) * f64::from(i) / 40.0))
                .fold(0.0, f64::max)
        };
        let (near, far) = (worst(10.0, 30.0), worst(80.0, 130.0));
        assert!(near > 0.5, "{near}");
        assert!(
            far < 0.3 && far < near / 4.0,
            "near {near} dB, far {far} dB"
        );
    }

    #[test]
    fn hankel_expansion_matches_bessel_functions_on_the_real_axis() {
        for x in [20.0, 37.5, 100.0] {
            let h = hankel2_zero_large_argument(Complex64::new(x, 0.0));
            assert!((h.re - libm::j0(x)).abs() < 1e-8);
            assert!((h.im + libm::y0(x)).abs() < 1e-8);
        }
    }

    #[test]
    fn point_mobility_falls_with_distance() {
        let soil = HalfSpace::medium_soil();
        let green = SurfaceGreen::new(&soil, 16.0, LambDiscretisation::default());
        let mobilities: Vec<f64> = [4.0, 8.0, 16.0, 32.0, 64.0]
            .iter()
            .map(|&r| green.point_mobility(r))
            .collect();
        assert!(mobilities.windows(2).all(|w| w[1] < w[0]), "{mobilities:?}");
    }
}
