//! Vertical surface compliance of horizontally layered ground over a homogeneous half-space, in
//! the wavenumber domain: the stiffness-matrix method (Kausel & Roësset, Bull. Seism. Soc. Am. 71,
//! 1981), with every exponential written so that it decays, which keeps thick layers and large
//! wavenumbers stable.
//!
//! For a vertical surface load the problem at radial wavenumber k is plane-strain P–SV; the
//! vertical surface displacement per unit vertical traction (2-D transforms of both) is the
//! compliance H(k) in m³/N. Time convention e^{+iωt}; z points down; complex moduli
//! G* = ρc_s²(1 + 2iβ), λ* + 2G* = ρc_p²(1 + 2iβ) as in profile v1. `docs/ground-model.md` §B
//! derives the matrices.

use crate::domain::readable::readable;

use nalgebra::{Matrix2, Matrix4, Vector2};
use num_complex::Complex64;

use super::halfspace::HalfSpace;

/// Most layers a ground may have: enough for any site description, and a bound on the cost.
pub const MAX_LAYERS: usize = 10;

/// Why a layered ground is not usable.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GroundError {
    #[error("layer {index}: thickness must be a finite positive number of metres, got {}", readable(.value))]
    Thickness { index: usize, value: f64 },
    #[error("at most {MAX_LAYERS} layers are supported, got {0}")]
    TooManyLayers(usize),
}

/// One horizontal layer: its thickness and the material it is made of, described by the same four
/// numbers as a half-space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layer {
    pub thickness_m: f64,
    pub soil: HalfSpace,
}

/// Layers from the surface down, over a half-space.
#[derive(Clone, Debug, PartialEq)]
pub struct LayeredGround {
    layers: Vec<Layer>,
    halfspace: HalfSpace,
}

impl LayeredGround {
    pub fn new(layers: Vec<Layer>, halfspace: HalfSpace) -> Result<Self, GroundError> {
        if layers.len() > MAX_LAYERS {
            return Err(GroundError::TooManyLayers(layers.len()));
        }
        for (index, layer) in layers.iter().enumerate() {
            if !(layer.thickness_m.is_finite() && layer.thickness_m > 0.0) {
                return Err(GroundError::Thickness {
                    index,
                    value: layer.thickness_m,
                });
            }
        }
        Ok(Self { layers, halfspace })
    }

    /// A homogeneous half-space, no layers.
    pub fn homogeneous(halfspace: HalfSpace) -> Self {
        Self {
            layers: Vec::new(),
            halfspace,
        }
    }

    pub fn layers(&self) -> &[Layer] {
        &self.layers
    }

    pub fn halfspace(&self) -> &HalfSpace {
        &self.halfspace
    }

    /// The material at the surface, which governs the compliance at large wavenumbers.
    pub fn surface_soil(&self) -> &HalfSpace {
        self.layers.first().map_or(&self.halfspace, |l| &l.soil)
    }

    fn materials(&self) -> impl Iterator<Item = &HalfSpace> {
        self.layers
            .iter()
            .map(|l| &l.soil)
            .chain(std::iter::once(&self.halfspace))
    }

    /// Slowest S-wave speed of all materials: it sets the largest wavenumber of surface waves.
    pub fn slowest_s_wave_m_s(&self) -> f64 {
        self.materials()
            .map(HalfSpace::s_wave_m_s)
            .fold(f64::INFINITY, f64::min)
    }

    /// Largest damping ratio of all materials.
    pub fn largest_damping_ratio(&self) -> f64 {
        self.materials()
            .map(HalfSpace::damping_ratio)
            .fold(0.0, f64::max)
    }

    /// Fastest S-wave speed of all materials: it sets the smallest wavenumber of surface waves.
    pub fn fastest_s_wave_m_s(&self) -> f64 {
        self.materials()
            .map(HalfSpace::s_wave_m_s)
            .fold(0.0, f64::max)
    }

    /// Smallest damping ratio: it sets how sharp the surface-wave poles are.
    pub fn least_damping_ratio(&self) -> f64 {
        self.materials()
            .map(HalfSpace::damping_ratio)
            .fold(f64::INFINITY, f64::min)
    }

    pub fn thinnest_layer_m(&self) -> Option<f64> {
        self.layers
            .iter()
            .map(|l| l.thickness_m)
            .min_by(|a, b| a.total_cmp(b))
    }

    /// H(k) in m³/N at radial wavenumber `k_rad_m` ≥ 0 and angular frequency `omega`.
    pub fn surface_compliance(&self, k_rad_m: f64, omega: f64) -> Complex64 {
        let stiffness = self.surface_stiffness(k_rad_m, omega, |soil| soil.damping_ratio());
        // Unit vertical traction at the surface; the displacement's vertical component.
        stiffness
            .lu()
            .solve(&Vector2::new(Complex64::ZERO, Complex64::ONE))
            .map_or(Complex64::ZERO, |u| u[1])
    }

    /// det K(k, ω) of the elastic ground (damping left out), K the 2 × 2 stiffness of the free
    /// surface (u_x, u_z): zero where a free wave, a surface wave mode, travels at ω/k. Real for
    /// an elastic ground (K's diagonal is real, its off-diagonal imaginary).
    pub fn elastic_secular_function(&self, k_rad_m: f64, omega: f64) -> f64 {
        self.surface_stiffness(k_rad_m, omega, |_| 0.0)
            .determinant()
            .re
    }

    /// The ground's stiffness at its free surface, each material with `damping(soil)`.
    fn surface_stiffness(
        &self,
        k_rad_m: f64,
        omega: f64,
        damping: impl Fn(&HalfSpace) -> f64,
    ) -> Matrix2<Complex64> {
        let at = |soil: &HalfSpace| MaterialAt::with_damping(soil, omega, damping(soil));
        let mut below = at(&self.halfspace).halfspace_stiffness(k_rad_m);
        // Static condensation from the bottom up: the layer's bottom degrees of freedom are
        // eliminated against the stiffness of everything below them.
        for layer in self.layers.iter().rev() {
            let k = at(&layer.soil).layer_stiffness(k_rad_m, layer.thickness_m);
            let k11 = k.fixed_view::<2, 2>(0, 0).into_owned();
            let k12 = k.fixed_view::<2, 2>(0, 2).into_owned();
            let k21 = k.fixed_view::<2, 2>(2, 0).into_owned();
            let k22 = k.fixed_view::<2, 2>(2, 2).into_owned();
            let inner = (k22 + below).try_inverse().unwrap_or_else(Matrix2::zeros);
            below = k11 - k12 * inner * k21;
        }
        below
    }
}

/// Closed-form compliance of a homogeneous half-space, H(k) = −k_T² α / (G* F(k)), the kernel of
/// profile v1's Hankel integral (docs/ground-model.md §A); independent of the stiffness method,
/// which the tests compare it with.
pub fn halfspace_surface_compliance(soil: &HalfSpace, k_rad_m: f64, omega: f64) -> Complex64 {
    let m = MaterialAt::new(soil, omega);
    let k = Complex64::new(k_rad_m, 0.0);
    let alpha = (k * k - m.kp2).sqrt();
    let beta = (k * k - m.ks2).sqrt();
    let b = 2.0 * k * k - m.ks2;
    let rayleigh = b * b - 4.0 * k * k * alpha * beta;
    -m.ks2 * alpha / (m.shear * rayleigh)
}

/// A material's complex moduli and wavenumbers at one angular frequency.
struct MaterialAt {
    /// G* in Pa.
    shear: Complex64,
    /// λ* in Pa.
    lame: Complex64,
    /// k_P² and k_S² in rad²/m².
    kp2: Complex64,
    ks2: Complex64,
}

impl MaterialAt {
    fn new(soil: &HalfSpace, omega: f64) -> Self {
        Self::with_damping(soil, omega, soil.damping_ratio())
    }

    fn with_damping(soil: &HalfSpace, omega: f64, damping_ratio: f64) -> Self {
        let damping = Complex64::new(1.0, 2.0 * damping_ratio);
        let rho = soil.density_kg_m3();
        let shear = rho * soil.s_wave_m_s().powi(2) * damping;
        let p_modulus = rho * soil.p_wave_m_s().powi(2) * damping;
        Self {
            shear,
            lame: p_modulus - 2.0 * shear,
            kp2: rho * omega * omega / p_modulus,
            ks2: rho * omega * omega / shear,
        }
    }

    /// (u_x, u_z, σ_xz, σ_zz) of the P potential e^{λz} at its reference depth; u_x carries the
    /// factor of e^{−ikx}.
    fn p_mode(&self, k: f64, lambda: Complex64) -> [Complex64; 4] {
        let ik = Complex64::new(0.0, k);
        [
            -ik,
            lambda,
            -2.0 * self.shear * ik * lambda,
            -self.lame * self.kp2 + 2.0 * self.shear * lambda * lambda,
        ]
    }

    /// The same for the SV potential e^{μz}.
    fn sv_mode(&self, k: f64, mu: Complex64) -> [Complex64; 4] {
        let ik = Complex64::new(0.0, k);
        [
            -mu,
            -ik,
            -self.shear * (mu * mu + k * k),
            -2.0 * self.shear * ik * mu,
        ]
    }

    fn vertical_exponents(&self, k: f64) -> (Complex64, Complex64) {
        let k2 = Complex64::new(k * k, 0.0);
        // Principal roots: non-negative real parts, so e^{−αz} decays with depth.
        ((k2 - self.kp2).sqrt(), (k2 - self.ks2).sqrt())
    }

    /// Layer stiffness: forces on the faces (top u_x, u_z, bottom u_x, u_z) per displacement.
    /// Down-going waves are referred to the top, up-going to the bottom, so no factor exceeds 1.
    fn layer_stiffness(&self, k: f64, thickness: f64) -> Matrix4<Complex64> {
        let (alpha, beta) = self.vertical_exponents(k);
        let decay_p = (-alpha * thickness).exp();
        let decay_s = (-beta * thickness).exp();
        // Each mode: its field vector and its factors at the top and at the bottom.
        let modes = [
            (self.p_mode(k, -alpha), Complex64::ONE, decay_p),
            (self.sv_mode(k, -beta), Complex64::ONE, decay_s),
            (self.p_mode(k, alpha), decay_p, Complex64::ONE),
            (self.sv_mode(k, beta), decay_s, Complex64::ONE),
        ];
        let mut displacement = Matrix4::zeros();
        let mut force = Matrix4::zeros();
        for (column, (field, top, bottom)) in modes.iter().enumerate() {
            displacement[(0, column)] = field[0] * top;
            displacement[(1, column)] = field[1] * top;
            displacement[(2, column)] = field[0] * bottom;
            displacement[(3, column)] = field[1] * bottom;
            // Traction on a face is σ·n: n = −e_z on the top face, +e_z on the bottom face.
            force[(0, column)] = -field[2] * top;
            force[(1, column)] = -field[3] * top;
            force[(2, column)] = field[2] * bottom;
            force[(3, column)] = field[3] * bottom;
        }
        force * displacement.try_inverse().unwrap_or_else(Matrix4::zeros)
    }

    /// Half-space stiffness at its surface: down-going waves only.
    fn halfspace_stiffness(&self, k: f64) -> Matrix2<Complex64> {
        let (alpha, beta) = self.vertical_exponents(k);
        let p = self.p_mode(k, -alpha);
        let s = self.sv_mode(k, -beta);
        let displacement = Matrix2::new(p[0], s[0], p[1], s[1]);
        let force = Matrix2::new(-p[2], -s[2], -p[3], -s[3]);
        force * displacement.try_inverse().unwrap_or_else(Matrix2::zeros)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Complex64, b: Complex64, tolerance: f64) -> bool {
        (a - b).norm() <= tolerance * b.norm()
    }

    /// Wavenumbers below the P-wave, between P and S, near the Rayleigh pole and far beyond, at
    /// 5 and 80 Hz.
    fn probe_points(soil: &HalfSpace) -> Vec<(f64, f64)> {
        let mut points = Vec::new();
        for f in [5.0, 80.0] {
            let omega = 2.0 * std::f64::consts::PI * f;
            let kappa = omega / soil.s_wave_m_s();
            for s in [0.0, 0.2, 0.7, 1.0, 1.08, 1.5, 4.0, 40.0] {
                points.push((s * kappa, omega));
            }
        }
        points
    }

    #[test]
    fn stiffness_method_reproduces_the_closed_form_half_space() {
        let soil = HalfSpace::medium_soil();
        let ground = LayeredGround::homogeneous(soil);
        for (k, omega) in probe_points(&soil) {
            let closed = halfspace_surface_compliance(&soil, k, omega);
            let stiffness = ground.surface_compliance(k, omega);
            assert!(
                close(stiffness, closed, 1e-9),
                "k {k}: {stiffness} vs {closed}"
            );
        }
    }

    #[test]
    fn layers_of_the_half_space_material_change_nothing() {
        let soil = HalfSpace::medium_soil();
        let layers = vec![
            Layer {
                thickness_m: 0.5,
                soil
            };
            3
        ]
        .into_iter()
        .chain([Layer {
            thickness_m: 40.0,
            soil,
        }])
        .collect();
        let ground = LayeredGround::new(layers, soil).unwrap();
        for (k, omega) in probe_points(&soil) {
            let closed = halfspace_surface_compliance(&soil, k, omega);
            assert!(close(ground.surface_compliance(k, omega), closed, 1e-8));
        }
    }

    #[test]
    fn static_limit_is_boussinesq_in_the_wavenumber_domain() {
        // The 2-D transform of u_z = Q(1 − ν)/(2πG r) is Q(1 − ν)/(G k).
        let soil = HalfSpace::new(200.0, 400.0, 1800.0, 1e-6).unwrap();
        // k = 1000 κ: far into the static regime, yet F(k) keeps ten significant digits.
        let (omega, k) = (1e-3, 5e-3);
        let expected = (1.0 - soil.poisson_ratio()) / (soil.shear_modulus_pa() * k);
        for h in [
            halfspace_surface_compliance(&soil, k, omega),
            LayeredGround::homogeneous(soil).surface_compliance(k, omega),
        ] {
            assert!(
                (h.re - expected).abs() < 1e-5 * expected,
                "{h} vs {expected}"
            );
            assert!(h.im.abs() < 1e-4 * expected);
        }
    }

    #[test]
    fn a_thick_stiff_layer_behaves_like_the_stiff_half_space_at_short_waves() {
        let soft = HalfSpace::new(100.0, 200.0, 1800.0, 0.025).unwrap();
        let stiff = HalfSpace::new(400.0, 800.0, 2000.0, 0.025).unwrap();
        let ground = LayeredGround::new(
            vec![Layer {
                thickness_m: 30.0,
                soil: stiff,
            }],
            soft,
        )
        .unwrap();
        let omega = 2.0 * std::f64::consts::PI * 50.0;
        let k = 3.0 * omega / 400.0;
        let expected = halfspace_surface_compliance(&stiff, k, omega);
        assert!(close(ground.surface_compliance(k, omega), expected, 1e-6));
    }

    #[test]
    fn layers_must_have_positive_thickness() {
        let soil = HalfSpace::medium_soil();
        let err = LayeredGround::new(
            vec![Layer {
                thickness_m: 0.0,
                soil,
            }],
            soil,
        )
        .unwrap_err();
        assert_eq!(
            err,
            GroundError::Thickness {
                index: 0,
                value: 0.0
            }
        );
    }
}
