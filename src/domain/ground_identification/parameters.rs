//! The ground's unknowns: which parameters a model fits, their bounds, and the map between the
//! search's unit box and a [`LayeredGround`]. Speeds, damping and thicknesses are searched in
//! their logarithm (they are known to a factor, not to a difference); Poisson's ratio linearly.

use crate::domain::ground::{HalfSpace, Layer, LayeredGround};

/// What the fitted ground is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GroundModel {
    /// One material: S-wave speed, Poisson's ratio, damping ratio.
    Homogeneous,
    /// `layers` layers over a half-space: a thickness and an S-wave speed per layer, the
    /// half-space's S-wave speed; Poisson's ratio and damping shared by all or `per_layer`.
    Layered { layers: usize, per_layer: bool },
}

/// Which quantity a parameter is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Quantity {
    SWave,
    PoissonRatio,
    DampingRatio,
    Thickness,
    /// A material's S-wave speed over that of the material above it: below the surface layer a
    /// layered ground's speeds are searched as these ratios, so that the bounds say whether the
    /// ground may soften with depth (by default it may not).
    SWaveRatio,
}

impl Quantity {
    /// The parameter's name with its unit.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::SWave => "s_wave_m_s",
            Quantity::PoissonRatio => "poisson_ratio",
            Quantity::DampingRatio => "damping_ratio",
            Quantity::Thickness => "thickness_m",
            Quantity::SWaveRatio => "s_wave_ratio",
        }
    }

    fn logarithmic(self) -> bool {
        !matches!(self, Quantity::PoissonRatio)
    }
}

/// Where a parameter belongs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Part {
    /// Layer `i` from the surface.
    Layer(usize),
    /// The half-space (the only material of a homogeneous ground).
    HalfSpace,
    /// Every material.
    All,
}

/// Lower and upper bounds of each quantity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    pub s_wave_m_s: (f64, f64),
    pub poisson_ratio: (f64, f64),
    pub damping_ratio: (f64, f64),
    pub thickness_m: (f64, f64),
    pub s_wave_ratio: (f64, f64),
}

impl Default for Bounds {
    /// Soils and soft rock near a railway: S waves of 60–800 m/s (ISO/TS 14837-32's range of
    /// sites, soft clay to weathered rock), Poisson's ratio 0.2–0.48 (dry sand to saturated
    /// clay), material damping 1–10 %, layers 0.5–30 m, and each material at least as stiff as
    /// the one above it, at most the model's contrast: the usual profile of soils over stiffer
    /// ground. Without it the misfit of one soft layer (3 m of 120 m/s over 300 m/s) has a
    /// basin of a stiff layer over a soft half-space (14 m of 170 over 64 m/s, rms 3.8 dB) where
    /// the search ended; a site with a stiff crust widens the ratio's bounds below 1.
    fn default() -> Self {
        Self {
            s_wave_m_s: (60.0, 800.0),
            poisson_ratio: (0.2, 0.48),
            damping_ratio: (0.01, 0.1),
            thickness_m: (0.5, 30.0),
            s_wave_ratio: (1.0, MAX_S_WAVE_CONTRAST),
        }
    }
}

impl Bounds {
    pub fn of(&self, quantity: Quantity) -> (f64, f64) {
        match quantity {
            Quantity::SWave => self.s_wave_m_s,
            Quantity::PoissonRatio => self.poisson_ratio,
            Quantity::DampingRatio => self.damping_ratio,
            Quantity::Thickness => self.thickness_m,
            Quantity::SWaveRatio => self.s_wave_ratio,
        }
    }
}

/// Values held fixed instead of fitted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fixed {
    /// Density of every material, kg/m³ (it scales TM_L as 1/ρ alone with c_s and cannot be told
    /// apart from it by TM_L).
    pub density_kg_m3: f64,
    pub poisson_ratio: Option<f64>,
    pub damping_ratio: Option<f64>,
}

impl Default for Fixed {
    fn default() -> Self {
        Self {
            density_kg_m3: 1800.0,
            poisson_ratio: None,
            damping_ratio: None,
        }
    }
}

/// One fitted parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parameter {
    pub quantity: Quantity,
    pub part: Part,
    pub bounds: (f64, f64),
}

impl Parameter {
    /// The physical value at the unit-box coordinate `x`.
    pub fn value(&self, x: f64) -> f64 {
        let (low, high) = self.bounds;
        if self.quantity.logarithmic() {
            (low.ln() + x * (high.ln() - low.ln())).exp()
        } else {
            low + x * (high - low)
        }
    }

    /// The unit-box coordinate of a physical value (outside [0, 1] beyond the bounds).
    pub fn coordinate(&self, value: f64) -> f64 {
        let (low, high) = self.bounds;
        if self.quantity.logarithmic() {
            (value.ln() - low.ln()) / (high.ln() - low.ln())
        } else {
            (value - low) / (high - low)
        }
    }
}

/// The parameters of a model in the search's order, and how they make a ground.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameterisation {
    pub model: GroundModel,
    pub fixed: Fixed,
    pub parameters: Vec<Parameter>,
}

/// Why a ground cannot be made from the parameters (the search counts it as a bad fit).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Unphysical;

/// The layered ground model allows the fastest S wave at most this many times the slowest.
pub const MAX_S_WAVE_CONTRAST: f64 = 6.0;

impl Parameterisation {
    pub fn new(model: GroundModel, fixed: Fixed, bounds: &Bounds) -> Self {
        let mut parameters = Vec::new();
        let mut push = |quantity, part| {
            parameters.push(Parameter {
                quantity,
                part,
                bounds: bounds.of(quantity),
            })
        };
        let (layers, per_layer) = match model {
            GroundModel::Homogeneous => (0, false),
            GroundModel::Layered { layers, per_layer } => (layers, per_layer),
        };
        for i in 0..layers {
            push(Quantity::Thickness, Part::Layer(i));
        }
        // The surface material's speed, then each deeper one's ratio to the one above it.
        if layers == 0 {
            push(Quantity::SWave, Part::HalfSpace);
        } else {
            push(Quantity::SWave, Part::Layer(0));
            for i in 1..layers {
                push(Quantity::SWaveRatio, Part::Layer(i));
            }
            push(Quantity::SWaveRatio, Part::HalfSpace);
        }
        for (quantity, fixed_value) in [
            (Quantity::PoissonRatio, fixed.poisson_ratio),
            (Quantity::DampingRatio, fixed.damping_ratio),
        ] {
            if fixed_value.is_some() {
                continue;
            }
            if per_layer {
                for i in 0..layers {
                    push(quantity, Part::Layer(i));
                }
                push(quantity, Part::HalfSpace);
            } else {
                push(quantity, Part::All);
            }
        }
        Self {
            model,
            fixed,
            parameters,
        }
    }

    pub fn dimension(&self) -> usize {
        self.parameters.len()
    }

    pub fn layers(&self) -> usize {
        match self.model {
            GroundModel::Homogeneous => 0,
            GroundModel::Layered { layers, .. } => layers,
        }
    }

    /// The parameter's value at `x` for `quantity` of `part` (a shared one, or the fixed value).
    fn lookup(&self, x: &[f64], quantity: Quantity, part: Part) -> f64 {
        let found = self
            .parameters
            .iter()
            .zip(x)
            .find(|(p, _)| p.quantity == quantity && (p.part == part || p.part == Part::All));
        match (found, quantity) {
            (Some((parameter, &coordinate)), _) => parameter.value(coordinate),
            (None, Quantity::PoissonRatio) => self.fixed.poisson_ratio.unwrap_or(1.0 / 3.0),
            (None, Quantity::DampingRatio) => self.fixed.damping_ratio.unwrap_or(0.025),
            (None, _) => f64::NAN,
        }
    }

    /// The S-wave speed of `part`: the surface material's, or the one above it times its ratio.
    fn s_wave(&self, x: &[f64], part: Part) -> f64 {
        let above = match (part, self.layers()) {
            (Part::HalfSpace, 0) | (Part::Layer(0), _) | (Part::All, _) => None,
            (Part::HalfSpace, layers) => Some(Part::Layer(layers - 1)),
            (Part::Layer(i), _) => Some(Part::Layer(i - 1)),
        };
        match above {
            None => self.lookup(x, Quantity::SWave, part),
            Some(above) => self.s_wave(x, above) * self.lookup(x, Quantity::SWaveRatio, part),
        }
    }

    fn material(&self, x: &[f64], part: Part) -> Result<HalfSpace, Unphysical> {
        let s_wave = self.s_wave(x, part);
        let poisson = self.lookup(x, Quantity::PoissonRatio, part);
        let damping = self.lookup(x, Quantity::DampingRatio, part);
        HalfSpace::new(
            s_wave,
            p_wave_m_s(s_wave, poisson),
            self.fixed.density_kg_m3,
            damping,
        )
        .map_err(|_| Unphysical)
    }

    /// The ground at the unit-box point `x`; unphysical past the model's S-wave contrast.
    pub fn ground(&self, x: &[f64]) -> Result<LayeredGround, Unphysical> {
        let halfspace = self.material(x, Part::HalfSpace)?;
        let layers = (0..self.layers())
            .map(|i| {
                Ok(Layer {
                    thickness_m: self.lookup(x, Quantity::Thickness, Part::Layer(i)),
                    soil: self.material(x, Part::Layer(i))?,
                })
            })
            .collect::<Result<Vec<_>, Unphysical>>()?;
        let ground = LayeredGround::new(layers, halfspace).map_err(|_| Unphysical)?;
        if ground.fastest_s_wave_m_s() > MAX_S_WAVE_CONTRAST * ground.slowest_s_wave_m_s() {
            return Err(Unphysical);
        }
        Ok(ground)
    }
}

/// c_p from c_s and Poisson's ratio: c_p² = c_s² (2 − 2ν)/(1 − 2ν).
pub fn p_wave_m_s(s_wave_m_s: f64, poisson_ratio: f64) -> f64 {
    s_wave_m_s * ((2.0 - 2.0 * poisson_ratio) / (1.0 - 2.0 * poisson_ratio)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coordinates_and_values_are_inverse_and_the_ground_has_the_values() {
        let bounds = Bounds::default();
        let model = GroundModel::Layered {
            layers: 1,
            per_layer: false,
        };
        let p = Parameterisation::new(model, Fixed::default(), &bounds);
        let names: Vec<_> = p.parameters.iter().map(|q| (q.quantity, q.part)).collect();
        assert_eq!(
            names,
            [
                (Quantity::Thickness, Part::Layer(0)),
                (Quantity::SWave, Part::Layer(0)),
                (Quantity::SWaveRatio, Part::HalfSpace),
                (Quantity::PoissonRatio, Part::All),
                (Quantity::DampingRatio, Part::All),
            ]
        );
        let values = [3.0, 120.0, 2.5, 1.0 / 3.0, 0.04];
        let x: Vec<f64> = p
            .parameters
            .iter()
            .zip(values)
            .map(|(q, v)| q.coordinate(v))
            .collect();
        for (q, (&c, v)) in p.parameters.iter().zip(x.iter().zip(values)) {
            assert!((q.value(c) - v).abs() < 1e-12 * v, "{q:?}");
        }
        let ground = p.ground(&x).unwrap();
        let layer = ground.layers()[0];
        assert!((layer.thickness_m - 3.0).abs() < 1e-12);
        // ν = 1/3: c_p = 2 c_s.
        assert!((layer.soil.p_wave_m_s() - 240.0).abs() < 1e-9);
        assert!((ground.halfspace().damping_ratio() - 0.04).abs() < 1e-15);
        assert!((ground.halfspace().s_wave_m_s() - 300.0).abs() < 1e-9);
    }

    #[test]
    fn fixed_values_are_not_fitted_and_a_contrast_past_the_models_is_unphysical() {
        let fixed = Fixed {
            damping_ratio: Some(0.03),
            ..Fixed::default()
        };
        let p = Parameterisation::new(GroundModel::Homogeneous, fixed, &Bounds::default());
        assert_eq!(p.dimension(), 2);
        let layered = Parameterisation::new(
            GroundModel::Layered {
                layers: 2,
                per_layer: false,
            },
            Fixed::default(),
            &Bounds::default(),
        );
        // 60 m/s, then 6 times, then 6 times again: 36 times.
        assert_eq!(
            layered.ground(&[0.5, 0.5, 0.0, 1.0, 1.0, 0.5, 0.5]),
            Err(Unphysical)
        );
    }
}
