//! Railway vehicles as linear multi-body systems in the frequency domain: their parameters,
//! published presets, and the receptance matrix at the wheels (paper §4: the vehicle's unsprung
//! mass, suspensions, axle spacing and axles per metre are what drive the force density).

use crate::domain::readable::readable;

mod multibody;
pub mod presets;

pub use multibody::{clamped_sprung_eigenfrequencies_hz, vehicle_receptance};

/// Least distance between neighbouring axles, m: below the shortest wheelbases built (about
/// 1.5 m), with room for models of unusual bogies.
pub const MIN_AXLE_GAP_M: f64 = 1.0;

pub use crate::domain::units::STANDARD_GRAVITY_M_S2;

/// How the vehicle's dynamics are represented (paper §4–5: TRAFFIC and MOTIV use 10-DOF
/// vehicles, the SILVARSTAR tool 3 DOF per axle, TRAFFIC's articulated train 1 DOF per axle).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VehicleModel {
    /// The unsprung mass of each wheelset alone, free above (1 DOF per axle).
    Wheelset,
    /// Per axle: wheelset, its share of a bogie and of the body, in series through the primary
    /// and secondary suspensions (3 DOF per axle, no coupling between axles through the vehicle).
    PerAxle3Dof,
    /// Body bounce and pitch, two bogies' bounce and pitch, four wheelsets (10 DOF).
    Full10Dof,
}

impl VehicleModel {
    pub const ALL: [VehicleModel; 3] = [
        VehicleModel::Wheelset,
        VehicleModel::PerAxle3Dof,
        VehicleModel::Full10Dof,
    ];

    pub fn name(self) -> &'static str {
        match self {
            VehicleModel::Wheelset => "wheelset",
            VehicleModel::PerAxle3Dof => "3-dof-per-axle",
            VehicleModel::Full10Dof => "10-dof",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// Where the axles sit in a vehicle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Layout {
    /// Two two-axle bogies per vehicle, `bogie_centre_distance_m` apart.
    Bogies,
    /// Articulated: one two-axle bogie per vehicle, shared at the joint between car bodies
    /// (a two-axle pattern per `vehicle_length_m`).
    Articulated,
}

impl Layout {
    pub fn name(self) -> &'static str {
        match self {
            Layout::Bogies => "bogies",
            Layout::Articulated => "articulated",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        [Layout::Bogies, Layout::Articulated]
            .into_iter()
            .find(|l| l.name() == name)
    }
}

/// The parameters of one vehicle of a train of identical vehicles. Stiffnesses and dampings are
/// for the whole vehicle width (both sides): the primary suspension per axle, the secondary per
/// bogie.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleParameters {
    pub model: VehicleModel,
    pub layout: Layout,
    pub body_mass_kg: f64,
    pub body_pitch_inertia_kg_m2: f64,
    pub bogie_mass_kg: f64,
    pub bogie_pitch_inertia_kg_m2: f64,
    /// The unsprung mass of one wheelset (axle, two wheels, axle-mounted parts).
    pub wheelset_mass_kg: f64,
    pub primary_stiffness_n_m: f64,
    pub primary_damping_n_s_m: f64,
    pub secondary_stiffness_n_m: f64,
    pub secondary_damping_n_s_m: f64,
    /// Distance between the two bogie centres of a vehicle (layout `bogies`).
    pub bogie_centre_distance_m: f64,
    /// Axle spacing within a bogie (the wheelbase).
    pub axle_spacing_m: f64,
    /// Length of one vehicle over couplers: the period of the train.
    pub vehicle_length_m: f64,
    /// Static load of one axle on the rails, N: the load the Hertz contact is linearised about.
    pub static_axle_load_n: f64,
    /// Hertz constant G of δ = G·P^(2/3) for one wheel, m/N^(2/3).
    pub hertz_constant_m_n_2_3: f64,
}

/// Physical ranges of the vehicle parameters: light rail to heavy haul, with room either side.
pub mod ranges {
    pub const BODY_MASS_KG: (f64, f64) = (1e3, 2e5);
    pub const BODY_PITCH_INERTIA_KG_M2: (f64, f64) = (1e4, 1e8);
    pub const BOGIE_MASS_KG: (f64, f64) = (200.0, 2e4);
    pub const BOGIE_PITCH_INERTIA_KG_M2: (f64, f64) = (100.0, 1e5);
    pub const WHEELSET_MASS_KG: (f64, f64) = (200.0, 1e4);
    pub const STIFFNESS_N_M: (f64, f64) = (1e4, 1e10);
    pub const DAMPING_N_S_M: (f64, f64) = (0.0, 1e7);
    pub const BOGIE_CENTRE_DISTANCE_M: (f64, f64) = (2.0, 40.0);
    pub const AXLE_SPACING_M: (f64, f64) = (1.0, 5.0);
    pub const VEHICLE_LENGTH_M: (f64, f64) = (5.0, 50.0);
    pub const STATIC_AXLE_LOAD_N: (f64, f64) = (1e4, 5e5);
    pub const HERTZ_CONSTANT_M_N_2_3: (f64, f64) = (1e-9, 1e-6);
}

/// A vehicle parameter that is not physical, or a geometry that does not fit, named as in the API.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum VehicleError {
    #[error("{parameter} must lie between {min} and {max}, got {}", readable(.value))]
    OutOfRange {
        parameter: &'static str,
        min: f64,
        max: f64,
        value: f64,
    },
    #[error("{parameter}: {reason}")]
    Geometry {
        parameter: &'static str,
        reason: String,
    },
}

fn within(parameter: &'static str, value: f64, (min, max): (f64, f64)) -> Result<(), VehicleError> {
    if value.is_finite() && (min..=max).contains(&value) {
        Ok(())
    } else {
        Err(VehicleError::OutOfRange {
            parameter,
            min,
            max,
            value,
        })
    }
}

impl VehicleParameters {
    /// Checks every parameter against `ranges` and that the axles fit in the vehicle; the first
    /// offending parameter is named.
    pub fn validate(&self) -> Result<(), VehicleError> {
        use ranges::*;
        within("body_mass_kg", self.body_mass_kg, BODY_MASS_KG)?;
        within(
            "body_pitch_inertia_kg_m2",
            self.body_pitch_inertia_kg_m2,
            BODY_PITCH_INERTIA_KG_M2,
        )?;
        within("bogie_mass_kg", self.bogie_mass_kg, BOGIE_MASS_KG)?;
        within(
            "bogie_pitch_inertia_kg_m2",
            self.bogie_pitch_inertia_kg_m2,
            BOGIE_PITCH_INERTIA_KG_M2,
        )?;
        within("wheelset_mass_kg", self.wheelset_mass_kg, WHEELSET_MASS_KG)?;
        within(
            "primary_stiffness_n_m",
            self.primary_stiffness_n_m,
            STIFFNESS_N_M,
        )?;
        within(
            "primary_damping_n_s_m",
            self.primary_damping_n_s_m,
            DAMPING_N_S_M,
        )?;
        within(
            "secondary_stiffness_n_m",
            self.secondary_stiffness_n_m,
            STIFFNESS_N_M,
        )?;
        within(
            "secondary_damping_n_s_m",
            self.secondary_damping_n_s_m,
            DAMPING_N_S_M,
        )?;
        within(
            "bogie_centre_distance_m",
            self.bogie_centre_distance_m,
            BOGIE_CENTRE_DISTANCE_M,
        )?;
        within("axle_spacing_m", self.axle_spacing_m, AXLE_SPACING_M)?;
        within("vehicle_length_m", self.vehicle_length_m, VEHICLE_LENGTH_M)?;
        within(
            "static_axle_load_n",
            self.static_axle_load_n,
            STATIC_AXLE_LOAD_N,
        )?;
        within(
            "hertz_constant_m_n_2_3",
            self.hertz_constant_m_n_2_3,
            HERTZ_CONSTANT_M_N_2_3,
        )?;
        // Neighbouring axles, also across the coupler to the next vehicle, at least
        // MIN_AXLE_GAP_M apart: closer, two wheelsets would share one contact patch's track.
        let axles = self.axle_positions_m();
        let gaps = axles.windows(2).map(|w| w[1] - w[0]).chain(
            axles
                .first()
                .zip(axles.last())
                .map(|(first, last)| first + self.vehicle_length_m - last),
        );
        if let Some(gap) = gaps.fold(None, |least: Option<f64>, g| {
            Some(least.map_or(g, |l| l.min(g)))
        }) && gap < MIN_AXLE_GAP_M
        {
            let parameter = match self.layout {
                Layout::Bogies
                    if self.bogie_centre_distance_m - self.axle_spacing_m < MIN_AXLE_GAP_M =>
                {
                    "bogie_centre_distance_m"
                }
                Layout::Articulated
                    if self.vehicle_length_m - self.axle_spacing_m < MIN_AXLE_GAP_M =>
                {
                    "axle_spacing_m"
                }
                _ => "vehicle_length_m",
            };
            return Err(VehicleError::Geometry {
                parameter,
                reason: format!(
                    "neighbouring axles (also across the coupler) must be at least {MIN_AXLE_GAP_M} m \
                     apart; these are {gap:.3} m apart (axles at {axles:?} m in a {} m vehicle)",
                    self.vehicle_length_m
                ),
            });
        }
        if self.model != VehicleModel::Wheelset && self.layout == Layout::Articulated {
            return Err(VehicleError::Geometry {
                parameter: "model",
                reason: "an articulated vehicle is modelled by its wheelsets (model `wheelset`): \
                    its car bodies share bogies, which the 3- and 10-DOF models do not represent"
                    .into(),
            });
        }
        Ok(())
    }

    /// Axle positions along one vehicle, m, from its front: the period of an infinite train.
    pub fn axle_positions_m(&self) -> Vec<f64> {
        let half_length = 0.5 * self.vehicle_length_m;
        let half_wheelbase = 0.5 * self.axle_spacing_m;
        match self.layout {
            Layout::Bogies => {
                let half_bogies = 0.5 * self.bogie_centre_distance_m;
                vec![
                    half_length - half_bogies - half_wheelbase,
                    half_length - half_bogies + half_wheelbase,
                    half_length + half_bogies - half_wheelbase,
                    half_length + half_bogies + half_wheelbase,
                ]
            }
            // The shared bogie at the joint, which in the period [0, L) sits at the vehicle's
            // front: its axles at ∓a/2 about it, shifted into the period.
            Layout::Articulated => vec![half_wheelbase, self.vehicle_length_m - half_wheelbase],
        }
    }

    /// Axles per metre of train (paper §4: a lower axle density lowers the force density).
    pub fn axles_per_metre(&self) -> f64 {
        self.axle_positions_m().len() as f64 / self.vehicle_length_m
    }

    /// The total mass a bogie vehicle's axles carry: body, two bogies, four wheelsets.
    pub fn bogie_vehicle_mass_kg(&self) -> f64 {
        self.body_mass_kg + 2.0 * self.bogie_mass_kg + 4.0 * self.wheelset_mass_kg
    }

    /// The mass one axle carries to the rails: a bogie vehicle's over its four axles; an
    /// articulated car's body, its one bogie and its two wheelsets over its two axles.
    pub fn carried_mass_per_axle_kg(&self) -> f64 {
        match self.layout {
            Layout::Bogies => self.bogie_vehicle_mass_kg() / 4.0,
            Layout::Articulated => {
                (self.body_mass_kg + self.bogie_mass_kg + 2.0 * self.wheelset_mass_kg) / 2.0
            }
        }
    }

    /// Linearised Hertz contact stiffness of one axle, N/m: both wheels in parallel, each
    /// k_H = dP/dδ = (3/2)·P^(1/3)/G about its static wheel load P (δ = G·P^(2/3)).
    pub fn contact_stiffness_n_m(&self) -> f64 {
        let wheel_load = 0.5 * self.static_axle_load_n;
        2.0 * 1.5 * wheel_load.cbrt() / self.hertz_constant_m_n_2_3
    }
}

#[cfg(test)]
mod tests {
    use super::presets::{Preset, preset};
    use super::*;

    #[test]
    fn presets_are_valid_and_their_axles_fit() {
        for id in Preset::ALL {
            let p = preset(id).parameters;
            p.validate().unwrap_or_else(|e| panic!("{id:?}: {e}"));
            let axles = p.axle_positions_m();
            assert!(
                axles
                    .iter()
                    .all(|&x| (0.0..p.vehicle_length_m).contains(&x))
            );
            assert!(axles.windows(2).all(|w| w[1] > w[0]));
        }
    }

    #[test]
    fn hertz_stiffness_is_the_textbook_linearisation() {
        // δ = G·P^(2/3), so dP/dδ = 1.5·P^(1/3)/G: 1.077e9 N/m per wheel at 50 kN with
        // G = 5.13e-8 (research note §2 table), twice that per axle.
        let mut p = preset(Preset::Intercity).parameters;
        p.static_axle_load_n = 100e3;
        p.hertz_constant_m_n_2_3 = 5.13e-8;
        assert!((p.contact_stiffness_n_m() / 2.0 / 1.077e9 - 1.0).abs() < 1e-3);
    }

    #[test]
    fn a_bad_parameter_or_geometry_is_named() {
        let mut p = preset(Preset::Intercity).parameters;
        p.wheelset_mass_kg = -1.0;
        assert!(matches!(
            p.validate(),
            Err(VehicleError::OutOfRange {
                parameter: "wheelset_mass_kg",
                ..
            })
        ));
        // Outer axles 21.56 m apart in a 22 m vehicle: 0.44 m across the coupler.
        let mut p = preset(Preset::Intercity).parameters;
        p.vehicle_length_m = 22.0;
        assert!(matches!(
            p.validate(),
            Err(VehicleError::Geometry {
                parameter: "vehicle_length_m",
                ..
            })
        ));
        // Bogies so close that their inner axles are 0.01 m apart.
        let mut p = preset(Preset::Intercity).parameters;
        (
            p.bogie_centre_distance_m,
            p.axle_spacing_m,
            p.vehicle_length_m,
        ) = (2.0, 1.99, 5.0);
        assert!(matches!(
            p.validate(),
            Err(VehicleError::Geometry {
                parameter: "bogie_centre_distance_m",
                ..
            })
        ));
        let mut p = preset(Preset::IntercityArticulated).parameters;
        p.model = VehicleModel::Full10Dof;
        assert!(matches!(
            p.validate(),
            Err(VehicleError::Geometry {
                parameter: "model",
                ..
            })
        ));
    }
}
