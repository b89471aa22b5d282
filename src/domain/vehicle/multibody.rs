//! The vehicle's receptance matrix at its wheels: the dynamic stiffness D(ω) = K + iωC − ω²M of
//! the multi-body model, inverted and condensed onto the wheelsets' vertical displacements.
//!
//! Displacements are positive downwards and a force on a wheelset is positive downwards, so a
//! free mass has the receptance −1/(mω²). Offsets s along the vehicle are positive towards its
//! rear (the leading bogie sits at s = −d/2), and a point at s moves by z + s·θ. Time convention
//! e^{+iωt}, as in the track model.

use nalgebra::{DMatrix, DVector, SymmetricEigen};
use num_complex::Complex64;

use super::{Layout, VehicleModel, VehicleParameters};

/// A spring–damper between degrees of freedom: its elongation is `connection · q`.
struct Element {
    connection: Vec<(usize, f64)>,
    stiffness_n_m: f64,
    damping_n_s_m: f64,
}

/// The 10-DOF vehicle: masses, and its suspension elements. DOFs: body bounce 0, body pitch 1,
/// bogie i bounce 2+2i and pitch 3+2i, wheelset j bounce 6+j.
fn full_vehicle(p: &VehicleParameters) -> (Vec<f64>, Vec<Element>) {
    let masses = vec![
        p.body_mass_kg,
        p.body_pitch_inertia_kg_m2,
        p.bogie_mass_kg,
        p.bogie_pitch_inertia_kg_m2,
        p.bogie_mass_kg,
        p.bogie_pitch_inertia_kg_m2,
        p.wheelset_mass_kg,
        p.wheelset_mass_kg,
        p.wheelset_mass_kg,
        p.wheelset_mass_kg,
    ];
    let half_bogies = 0.5 * p.bogie_centre_distance_m;
    let half_wheelbase = 0.5 * p.axle_spacing_m;
    let mut elements = Vec::with_capacity(6);
    for (bogie, bogie_at) in [(0usize, -half_bogies), (1, half_bogies)] {
        let (z, pitch) = (2 + 2 * bogie, 3 + 2 * bogie);
        elements.push(Element {
            connection: vec![(z, 1.0), (0, -1.0), (1, -bogie_at)],
            stiffness_n_m: p.secondary_stiffness_n_m,
            damping_n_s_m: p.secondary_damping_n_s_m,
        });
        for (side, offset) in [(0usize, -half_wheelbase), (1, half_wheelbase)] {
            elements.push(Element {
                connection: vec![(6 + 2 * bogie + side, 1.0), (z, -1.0), (pitch, -offset)],
                stiffness_n_m: p.primary_stiffness_n_m,
                damping_n_s_m: p.primary_damping_n_s_m,
            });
        }
    }
    (masses, elements)
}

/// One axle's share of a bogie vehicle: wheelset, half a bogie, a quarter of the body, in series.
fn per_axle(p: &VehicleParameters) -> (Vec<f64>, Vec<Element>) {
    let masses = vec![
        p.wheelset_mass_kg,
        0.5 * p.bogie_mass_kg,
        0.25 * p.body_mass_kg,
    ];
    let elements = vec![
        Element {
            connection: vec![(0, 1.0), (1, -1.0)],
            stiffness_n_m: p.primary_stiffness_n_m,
            damping_n_s_m: p.primary_damping_n_s_m,
        },
        Element {
            connection: vec![(1, 1.0), (2, -1.0)],
            stiffness_n_m: 0.5 * p.secondary_stiffness_n_m,
            damping_n_s_m: 0.5 * p.secondary_damping_n_s_m,
        },
    ];
    (masses, elements)
}

/// K and C assembled from the elements: Σ k·e·eᵀ and Σ c·e·eᵀ.
fn assemble(size: usize, elements: &[Element]) -> (DMatrix<f64>, DMatrix<f64>) {
    let mut stiffness = DMatrix::zeros(size, size);
    let mut damping = DMatrix::zeros(size, size);
    for element in elements {
        for &(i, ei) in &element.connection {
            for &(j, ej) in &element.connection {
                stiffness[(i, j)] += element.stiffness_n_m * ei * ej;
                damping[(i, j)] += element.damping_n_s_m * ei * ej;
            }
        }
    }
    (stiffness, damping)
}

/// The receptance at the wheelsets (rows and columns) of a free system whose last DOFs are the
/// `wheels` wheelsets: [D(ω)⁻¹] restricted to them.
fn condensed(
    masses: &[f64],
    elements: &[Element],
    wheels: &[usize],
    omega: f64,
) -> DMatrix<Complex64> {
    let size = masses.len();
    let (stiffness, damping) = assemble(size, elements);
    let dynamic = DMatrix::from_fn(size, size, |i, j| {
        let mass = if i == j { masses[i] } else { 0.0 };
        Complex64::new(
            stiffness[(i, j)] - omega * omega * mass,
            omega * damping[(i, j)],
        )
    });
    let lu = dynamic.lu();
    let mut receptance = DMatrix::zeros(wheels.len(), wheels.len());
    for (column, &wheel) in wheels.iter().enumerate() {
        let mut unit = DVector::zeros(size);
        unit[wheel] = Complex64::ONE;
        // D(ω) of a free vehicle is singular only at ω = 0 (rigid-body motion), which the
        // callers never ask for; should it happen, NaN makes the result refused, not wrong.
        let response = lu
            .solve(&unit)
            .unwrap_or_else(|| DVector::from_element(size, Complex64::new(f64::NAN, f64::NAN)));
        for (row, &other) in wheels.iter().enumerate() {
            receptance[(row, column)] = response[other];
        }
    }
    receptance
}

/// The vehicle's receptance matrix at its axles (m/N), in the order of
/// [`VehicleParameters::axle_positions_m`], at angular frequency ω > 0.
pub fn vehicle_receptance(p: &VehicleParameters, omega: f64) -> DMatrix<Complex64> {
    let axles = p.axle_positions_m().len();
    match p.model {
        VehicleModel::Wheelset => DMatrix::from_diagonal_element(
            axles,
            axles,
            Complex64::new(-1.0 / (p.wheelset_mass_kg * omega * omega), 0.0),
        ),
        VehicleModel::PerAxle3Dof => {
            let (masses, elements) = per_axle(p);
            let one = condensed(&masses, &elements, &[0], omega)[(0, 0)];
            DMatrix::from_diagonal_element(axles, axles, one)
        }
        VehicleModel::Full10Dof => {
            debug_assert_eq!(p.layout, Layout::Bogies);
            let (masses, elements) = full_vehicle(p);
            condensed(&masses, &elements, &[6, 7, 8, 9], omega)
        }
    }
}

/// Undamped eigenfrequencies (Hz, ascending) of the 10-DOF vehicle's sprung part with the
/// wheelsets clamped: body bounce and pitch, bogies' bounce and pitch.
pub fn clamped_sprung_eigenfrequencies_hz(p: &VehicleParameters) -> Vec<f64> {
    let (masses, elements) = full_vehicle(p);
    let (stiffness, _) = assemble(masses.len(), &elements);
    let sprung = 6;
    // M^{-1/2} K M^{-1/2} over the sprung DOFs: symmetric, eigenvalues ω².
    let scaled = DMatrix::from_fn(sprung, sprung, |i, j| {
        stiffness[(i, j)] / (masses[i] * masses[j]).sqrt()
    });
    let mut frequencies: Vec<f64> = SymmetricEigen::new(scaled)
        .eigenvalues
        .iter()
        .map(|&w2| w2.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
        .collect();
    frequencies.sort_by(f64::total_cmp);
    frequencies
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::vehicle::presets::{Preset, preset, preset_version};

    fn hz(omega_squared: f64) -> f64 {
        omega_squared.sqrt() / (2.0 * std::f64::consts::PI)
    }

    #[test]
    fn sprung_eigenfrequencies_match_a_hand_calculation() {
        // Version 1's vehicles: the estimates decouple body and bogies, which the calibrated
        // wagon (a twice stiffer secondary under a lighter body) couples beyond the 5 % kept
        // here (body pitch 4.97 Hz against the estimate's 4.69 Hz).
        for which in [Preset::Intercity, Preset::Freight] {
            let p = preset_version(which, 1).expect("version 1").parameters;
            let f = clamped_sprung_eigenfrequencies_hz(&p);
            let (k1, k2) = (p.primary_stiffness_n_m, p.secondary_stiffness_n_m);
            // Per bogie, the secondary spring in series with its two primaries.
            let series = k2 * 2.0 * k1 / (k2 + 2.0 * k1);
            let body_bounce = hz(2.0 * series / p.body_mass_kg);
            let body_pitch = hz(2.0 * series * (0.5 * p.bogie_centre_distance_m).powi(2)
                / p.body_pitch_inertia_kg_m2);
            // Bogie bounce with the body held (it is 10–50 times heavier), and bogie pitch,
            // which is uncoupled from everything else when the wheelsets are clamped.
            let bogie_bounce = hz((k2 + 2.0 * k1) / p.bogie_mass_kg);
            let bogie_pitch =
                hz(2.0 * k1 * (0.5 * p.axle_spacing_m).powi(2) / p.bogie_pitch_inertia_kg_m2);
            // Each estimate against the eigenfrequency of the same rank (the bogies' bounce
            // and pitch appear twice: in and out of phase, or once per bogie).
            let mut estimates = [
                body_bounce,
                body_pitch,
                bogie_bounce,
                bogie_bounce,
                bogie_pitch,
                bogie_pitch,
            ];
            estimates.sort_by(f64::total_cmp);
            for (estimate, got) in estimates.iter().zip(&f) {
                assert!(
                    (got / estimate - 1.0).abs() < 0.05,
                    "{which:?}: {estimates:?} against {f:?}"
                );
            }
            let exact = f
                .iter()
                .filter(|&&got| (got / bogie_pitch - 1.0).abs() < 1e-9)
                .count();
            assert_eq!(exact, 2, "{which:?} bogie pitch {bogie_pitch} in {f:?}");
        }
    }

    #[test]
    fn stem_coaches_have_the_body_modes_of_an_independent_calculation() {
        // An independent calculation (research note §1.5, numpy, 6 DOF, dampers off) of STEM's
        // "passenger heavy" coach: body bounce 0.90 Hz, pitch 1.16 Hz, bogie bounce 6.71 Hz,
        // bogie pitch 8.90 Hz. Build that coach and compare to the 0.01 Hz of its rounding.
        let p = VehicleParameters {
            body_mass_kg: 38_000.0,
            body_pitch_inertia_kg_m2: 2.3e6,
            bogie_mass_kg: 3_100.0,
            bogie_pitch_inertia_kg_m2: 2.4e3,
            wheelset_mass_kg: 1_900.0,
            primary_stiffness_n_m: 2.4e6,
            primary_damping_n_s_m: 5.0e3,
            secondary_stiffness_n_m: 7.0e5,
            secondary_damping_n_s_m: 6.4e4,
            bogie_centre_distance_m: 20.0,
            axle_spacing_m: 2.5,
            vehicle_length_m: 27.0,
            ..preset(Preset::Intercity).parameters
        };
        let f = clamped_sprung_eigenfrequencies_hz(&p);
        for expected in [0.90, 1.16, 6.71, 8.90] {
            assert!(
                f.iter().any(|&got| (got - expected).abs() < 0.01),
                "{expected} Hz in {f:?}"
            );
        }
        // And STEM "freight loaded" (our `freight@1` preset): 1.85, 4.20, 11.2 (bogie pitch, both
        // bogies), 17.9 and 18.4 Hz (bogie bounce, in and out of phase).
        let stem_freight = preset_version(Preset::Freight, 1).expect("version 1");
        let f = clamped_sprung_eigenfrequencies_hz(&stem_freight.parameters);
        for expected in [1.85, 4.20, 11.2, 17.9, 18.4] {
            assert!(
                f.iter().any(|&got| (got - expected).abs() < 0.05),
                "{expected} Hz in {f:?}"
            );
        }
    }

    #[test]
    fn above_the_suspension_modes_the_wheel_is_its_unsprung_mass() {
        // Far above the primary suspension's resonance the wheelset decouples: α_V → −1/(m_u ω²).
        let p = preset(Preset::Intercity).parameters;
        let omega = 2.0 * std::f64::consts::PI * 200.0;
        let free_mass = -1.0 / (p.wheelset_mass_kg * omega * omega);
        for model in [VehicleModel::PerAxle3Dof, VehicleModel::Full10Dof] {
            let a = vehicle_receptance(&VehicleParameters { model, ..p }, omega);
            for j in 0..4 {
                assert!((a[(j, j)].re / free_mass - 1.0).abs() < 0.01, "{model:?}");
            }
        }
    }

    #[test]
    fn the_receptance_matrix_is_reciprocal_and_couples_axles_through_the_bogie() {
        let p = preset(Preset::Intercity).parameters;
        let omega = 2.0 * std::f64::consts::PI * 5.0;
        let a = vehicle_receptance(&p, omega);
        for i in 0..4 {
            for j in 0..4 {
                assert!((a[(i, j)] - a[(j, i)]).norm() < 1e-12 * a[(i, i)].norm());
            }
        }
        // Axles of one bogie are coupled more than axles of different bogies.
        assert!(a[(0, 1)].norm() > a[(0, 2)].norm());
        assert!(a[(0, 2)].norm() > 0.0);
    }

    #[test]
    fn a_free_vehicle_moves_as_one_mass_at_very_low_frequency() {
        // Equal in-phase forces on all four axles at ω far below the body modes: the vehicle
        // translates rigidly, Σ_k A_jk ≈ −1/(M_total ω²) per unit force on each axle… times 4.
        let p = preset(Preset::Intercity).parameters;
        let omega = 2.0 * std::f64::consts::PI * 0.01;
        let a = vehicle_receptance(&p, omega);
        let rigid = -1.0 / (p.bogie_vehicle_mass_kg() * omega * omega);
        for j in 0..4 {
            let row: Complex64 = (0..4).map(|k| a[(j, k)]).sum();
            assert!((row.re / (4.0 * rigid) - 1.0).abs() < 1e-3, "{row}");
        }
    }
}
