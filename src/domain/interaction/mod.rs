//! Vehicle–track interaction in the frequency domain: the axle forces a train exerts on the rails
//! through the combined wheel/rail unevenness, and the force density they amount to (paper §4–5,
//! the numerical route to L_F).
//!
//! The train is an endless row of identical vehicles of length L, each with axles at x_j from its
//! front. A harmonic unevenness component of frequency f at speed v (wavelength v/f) reaches the
//! axle at x behind the train's front with the phase e^{−iωx/v}, and the steady response of a
//! periodic train is periodic with the same phase: the forces of vehicle n are those of vehicle
//! 0 times e^{−iωnL/v}. So one vehicle's axles suffice, with the track's receptance summed over
//! the whole train (a Bloch sum, up to the table's largest separation):
//!
//! ```text
//! A_T,jk = Σ_n α_T(x_j − x_k − nL) e^{−iωnL/v},   (A_V + A_T + I/k_c) F = −e r,   e_j = e^{−iωx_j/v}
//! ```
//!
//! with A_V the vehicle's receptance matrix at its axles and k_c the linearised Hertz stiffness
//! of one axle. The moving-load (Doppler) effect is left out: v is far below the track's and the
//! soil's wave speeds. Wheel and rail unevenness are combined into one spectrum (their PSDs add,
//! as the paper's Figure 2 combines them) and applied at every axle with its phase; a wheel's
//! own roughness is in truth independent from wheel to wheel, which matters only where the
//! axles are coupled through the track, at low frequency, where rail unevenness dominates.
//!
//! Force density (axles incoherent): L_F = 10·lg(Σ_j F_j²/L / (1 N²/m)) dB re 1 N/√m per band,
//! the definition for which a passage's level is L_v = L_F + TM_L (tested below).

use crate::domain::readable::readable;

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use crate::domain::bands::Band;
use crate::domain::track_ground::RailReceptanceTable;
use crate::domain::unevenness::Unevenness;
use crate::domain::vehicle::{VehicleParameters, vehicle_receptance};

/// Version of the vehicle–track interaction model (vehicle models, Hertz contact, Bloch-summed
/// track receptance, force density of incoherent axles). 2: the rail receptance
/// table integrates the Kronrod interpolant against cos(k_x·x) (a product rule), which moves
/// force densities by up to 0.004 dB against version 1 (stored results of 1 are not served).
/// 3: the strip's faster k_y integrals move the rail receptance by a few parts in 10⁹.
pub const INTERACTION_MODEL_VERSION: u32 = 3;

/// Train speeds the model accepts, m/s (5–400 km/h): below, 1 Hz needs unevenness wavelengths
/// beyond any published spectrum anyway; above, the moving-load effect would no longer be small.
pub const SPEED_RANGE_M_S: (f64, f64) = (5.0 / 3.6, 400.0 / 3.6);

/// Why the forces cannot be predicted.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum InteractionError {
    #[error("speed {} m/s is outside {min:.2}–{max:.1} m/s (5–400 km/h)", readable(.0), min = SPEED_RANGE_M_S.0, max = SPEED_RANGE_M_S.1)]
    Speed(f64),
    /// Bands whose wavelengths at this speed the unevenness spectrum does not cover, with the
    /// wavelength range each needs (m) and what the spectrum covers.
    #[error("the unevenness spectrum does not cover the wavelengths of {} band(s) at this speed", .missing.len())]
    UnevennessMissing {
        missing: Vec<(Band, f64, f64)>,
        covered_m: (f64, f64),
    },
}

/// One band's result.
#[derive(Clone, Debug, PartialEq)]
pub struct BandForces {
    pub band: Band,
    /// L_F in dB re 1 N/√m.
    pub force_density_db: f64,
    /// Each axle's band force, dB re 1 N, in the order of `VehicleParameters::axle_positions_m`.
    pub axle_force_db: Vec<f64>,
    /// The combined unevenness band level at this speed, dB re 1 µm.
    pub unevenness_db: f64,
    /// |A_V| at the first axle (its point receptance), energy mean over the band, dB re 1 m/N.
    pub vehicle_receptance_db: f64,
    /// |α_T(0)|, the track's point receptance, energy mean over the band, dB re 1 m/N.
    pub track_receptance_db: f64,
}

/// Contact receptance 1/k_c of one axle in dB re 1 m/N (frequency independent).
pub fn contact_receptance_db(vehicle: &VehicleParameters) -> f64 {
    20.0 * (1.0 / vehicle.contact_stiffness_n_m()).log10()
}

/// The wavelength range (m) a band needs at speed v: from its upper edge's wavelength to its
/// lower edge's.
pub fn needed_wavelengths_m(band: Band, speed_m_s: f64) -> (f64, f64) {
    (
        speed_m_s / band.upper_edge_hz(),
        speed_m_s / band.lower_edge_hz(),
    )
}

/// Checks the speed and that the unevenness covers `bands` at it, listing every band not covered.
pub fn check_excitation(
    bands: &[Band],
    speed_m_s: f64,
    unevenness: &Unevenness,
) -> Result<(), InteractionError> {
    if !(speed_m_s.is_finite() && (SPEED_RANGE_M_S.0..=SPEED_RANGE_M_S.1).contains(&speed_m_s)) {
        return Err(InteractionError::Speed(speed_m_s));
    }
    let (shortest, longest) = unevenness.wavelength_range_m();
    // A relative slack of 1e-9 for edges computed in another order.
    let missing: Vec<(Band, f64, f64)> = bands
        .iter()
        .map(|&band| {
            let (low, high) = needed_wavelengths_m(band, speed_m_s);
            (band, low, high)
        })
        .filter(|&(_, low, high)| low < shortest * (1.0 - 1e-9) || high > longest * (1.0 + 1e-9))
        .collect();
    if missing.is_empty() {
        Ok(())
    } else {
        Err(InteractionError::UnevennessMissing {
            missing,
            covered_m: (shortest, longest),
        })
    }
}

/// The track's receptance matrix at the axles of one vehicle of an endless train (Bloch sum).
fn track_matrix(
    table: &RailReceptanceTable,
    frequency_index: usize,
    axles: &[f64],
    vehicle_length_m: f64,
    omega: f64,
    speed_m_s: f64,
) -> DMatrix<Complex64> {
    let reach = crate::domain::track_ground::MAX_SEPARATION_M;
    let n_max = (reach / vehicle_length_m).ceil() as i64 + 1;
    DMatrix::from_fn(axles.len(), axles.len(), |j, k| {
        let mut sum = Complex64::ZERO;
        for n in -n_max..=n_max {
            let separation = axles[j] - axles[k] - n as f64 * vehicle_length_m;
            if let Some(alpha) = table.at(frequency_index, separation) {
                let shift = n as f64 * vehicle_length_m;
                sum += alpha * Complex64::from_polar(1.0, -omega * shift / speed_m_s);
            }
        }
        sum
    })
}

/// Squared axle forces per unit unevenness amplitude at one frequency, |h_j|² with
/// h = −(A_V + A_T + I/k_c)⁻¹ e (N²/m²), and the point receptances used.
fn forces_per_unevenness(
    vehicle: &VehicleParameters,
    table: &RailReceptanceTable,
    frequency_index: usize,
    speed_m_s: f64,
) -> (Vec<f64>, Complex64, Complex64) {
    let frequency_hz = table.frequencies[frequency_index].1;
    let omega = 2.0 * std::f64::consts::PI * frequency_hz;
    let axles = vehicle.axle_positions_m();
    let vehicle_part = vehicle_receptance(vehicle, omega);
    let track_part = track_matrix(
        table,
        frequency_index,
        &axles,
        vehicle.vehicle_length_m,
        omega,
        speed_m_s,
    );
    let contact = Complex64::new(1.0 / vehicle.contact_stiffness_n_m(), 0.0);
    let system = &vehicle_part
        + &track_part
        + DMatrix::from_diagonal_element(axles.len(), axles.len(), contact);
    let phases = DVector::from_iterator(
        axles.len(),
        axles
            .iter()
            .map(|&x| -Complex64::from_polar(1.0, -omega * x / speed_m_s)),
    );
    // The system is regular: its contact part alone has a positive real diagonal and the
    // vehicle and track parts are passive; a failed solve gives NaN, which callers refuse.
    let forces = system
        .lu()
        .solve(&phases)
        .unwrap_or_else(|| DVector::from_element(axles.len(), Complex64::new(f64::NAN, f64::NAN)));
    (
        forces.iter().map(|f| f.norm_sqr()).collect(),
        vehicle_part[(0, 0)],
        table.point(frequency_index),
    )
}

/// Band axle forces and force density of a train of `vehicle`s at `speed_m_s` over the combined
/// `unevenness`, on the track whose receptance is `table`, for every band of the table.
///
/// A band's mean-square force is ∫|h(f)|² S_r(f) df over the band, evaluated as the exact
/// unevenness mean square of the band times the S_r-weighted mean of |h|² over the table's
/// frequencies in the band (exact where |h|² is flat over the band).
pub fn predict_forces(
    vehicle: &VehicleParameters,
    speed_m_s: f64,
    unevenness: &Unevenness,
    table: &RailReceptanceTable,
) -> Result<Vec<BandForces>, InteractionError> {
    let mut bands: Vec<Band> = table.frequencies.iter().map(|(b, _)| *b).collect();
    bands.dedup();
    check_excitation(&bands, speed_m_s, unevenness)?;
    let axle_count = vehicle.axle_positions_m().len();
    let mut results = Vec::with_capacity(bands.len());
    for band in bands {
        let members: Vec<usize> = (0..table.frequencies.len())
            .filter(|&i| table.frequencies[i].0 == band)
            .collect();
        let mut weighted = vec![0.0; axle_count];
        let mut weight_sum = 0.0;
        let (mut vehicle_power, mut track_power) = (0.0, 0.0);
        for &i in &members {
            let psd = unevenness
                .frequency_psd_m2_per_hz(table.frequencies[i].1, speed_m_s)
                .unwrap_or(0.0);
            let (unit, vehicle_point, track_point) =
                forces_per_unevenness(vehicle, table, i, speed_m_s);
            for (sum, h2) in weighted.iter_mut().zip(&unit) {
                *sum += h2 * psd;
            }
            weight_sum += psd;
            vehicle_power += vehicle_point.norm_sqr();
            track_power += track_point.norm_sqr();
        }
        let (n_low, n_high) = (
            band.lower_edge_hz() / speed_m_s,
            band.upper_edge_hz() / speed_m_s,
        );
        let mean_square = unevenness.mean_square_m2(n_low, n_high).unwrap_or(0.0);
        let axle_power: Vec<f64> = weighted
            .iter()
            .map(|w| mean_square * w / weight_sum.max(f64::MIN_POSITIVE))
            .collect();
        let count = members.len() as f64;
        results.push(BandForces {
            band,
            force_density_db: 10.0
                * (axle_power.iter().sum::<f64>() / vehicle.vehicle_length_m).log10(),
            axle_force_db: axle_power.iter().map(|p| 10.0 * p.log10()).collect(),
            unevenness_db: 10.0 * (mean_square / 1e-12).log10(),
            vehicle_receptance_db: 10.0 * (vehicle_power / count).log10(),
            track_receptance_db: 10.0 * (track_power / count).log10(),
        });
    }
    Ok(results)
}

#[cfg(test)]
mod tests;
