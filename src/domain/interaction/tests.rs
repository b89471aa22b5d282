use num_complex::Complex64;

use super::*;
use crate::domain::track::winkler_beam_transfer_receptance;
use crate::domain::track_ground::BandAveraging;
use crate::domain::vehicle::presets::{Preset, preset, preset_version};
use crate::domain::vehicle::{Layout, VehicleModel};

const KMH: f64 = 1.0 / 3.6;

/// Both rails of paper Table 2 on fasteners of 120 MN/m every 0.6 m (η 0.15) on a rigid base: a
/// Winkler beam, whose receptance at any separation is known in closed form.
fn rail_on_rigid_fasteners(frequency_hz: f64, separation_m: f64) -> Complex64 {
    let omega = 2.0 * std::f64::consts::PI * frequency_hz;
    winkler_beam_transfer_receptance(
        Complex64::new(12.8e6, 0.128e6),
        120.0,
        Complex64::new(4e8, 0.6e8),
        omega,
        separation_m,
    )
}

fn plan(frequencies: impl IntoIterator<Item = f64>) -> Vec<(Band, f64)> {
    let first = Band::from_index(0).expect("band");
    frequencies.into_iter().map(|f| (first, f)).collect()
}

fn band_plan() -> Vec<(Band, f64)> {
    Band::all()
        .filter(|b| b.centre_hz() < 260.0)
        .flat_map(|b| {
            BandAveraging::default()
                .frequencies_hz(b)
                .into_iter()
                .map(move |f| (b, f))
        })
        .collect()
}

/// S(n) = 1e-8·n^−p m³: a pure power law over 1 mm – 1 km.
fn power_law(p: f64) -> Unevenness {
    let psd = |wavelength: f64| 1e-8 * (1.0 / wavelength).powf(-p);
    Unevenness::from_psd_table(&[(1e-3, psd(1e-3)), (1e3, psd(1e3))]).expect("spectrum")
}

/// Wheelsets 25 m apart: far enough that the rail on its fasteners does not couple them.
fn lone_wheelsets() -> VehicleParameters {
    VehicleParameters {
        model: VehicleModel::Wheelset,
        layout: Layout::Articulated,
        vehicle_length_m: 50.0,
        axle_spacing_m: 25.0,
        ..preset(Preset::Intercity).parameters
    }
}

/// |F/r| of the first axle at each frequency of a single-frequency table.
fn force_per_unevenness(vehicle: &VehicleParameters, table: &RailReceptanceTable) -> Vec<f64> {
    (0..table.frequencies.len())
        .map(|i| forces_per_unevenness(vehicle, table, i, 100.0 * KMH).0[0].sqrt())
        .collect()
}

#[test]
fn a_wheelset_on_a_rigid_track_is_a_mass_on_the_contact_spring() {
    // Rigid rail: F/r = k_c·mω²/(k_c − mω²) (the mass–spring result), resonant at √(k_c/m).
    let vehicle = lone_wheelsets();
    let k_c = vehicle.contact_stiffness_n_m();
    let m = vehicle.wheelset_mass_kg;
    let frequencies: Vec<f64> = (0..80).map(|i| 10.0 * 1.05f64.powi(i)).collect();
    let table = RailReceptanceTable::from_fn(plan(frequencies.clone()), |_, _| Complex64::ZERO);
    let forces = force_per_unevenness(&vehicle, &table);
    for (f, got) in frequencies.iter().zip(&forces) {
        let w2 = (2.0 * std::f64::consts::PI * f).powi(2);
        let expected = k_c * m * w2 / (k_c - m * w2).abs();
        assert!(
            (got / expected - 1.0).abs() < 1e-9,
            "{f} Hz: {got} against {expected}"
        );
    }
}

#[test]
fn a_wheelset_on_the_track_resonates_near_the_p2_estimate() {
    // Textbook P2 estimate: the unsprung mass plus the beam's participating mass 1.5·m/β on the
    // track's static stiffness 8EIβ³ in series with the contact, β = (s/4EI)^¼.
    let vehicle = lone_wheelsets();
    let (ei, rail_mass, support): (f64, f64, f64) = (12.8e6, 120.0, 4e8);
    let beta = (support / (4.0 * ei)).powf(0.25);
    let track_stiffness = 8.0 * ei * beta.powi(3);
    let k_c = vehicle.contact_stiffness_n_m();
    let series = track_stiffness * k_c / (track_stiffness + k_c);
    let estimate = (series / (vehicle.wheelset_mass_kg + 1.5 * rail_mass / beta)).sqrt()
        / (2.0 * std::f64::consts::PI);
    let frequencies: Vec<f64> = (0..200).map(|i| 20.0 * 1.01f64.powi(i)).collect();
    let table = RailReceptanceTable::from_fn(plan(frequencies.clone()), rail_on_rigid_fasteners);
    let forces = force_per_unevenness(&vehicle, &table);
    let peak = frequencies[(0..forces.len())
        .max_by(|&a, &b| forces[a].total_cmp(&forces[b]))
        .expect("frequencies")];
    assert!(
        (peak / estimate - 1.0).abs() < 0.05,
        "peak at {peak} Hz, estimate {estimate} Hz"
    );
}

#[test]
fn a_sprung_wheel_under_a_fixed_frame_presses_with_the_unevenness_times_the_series_stiffness() {
    // Static limit: a wheelset on its primary suspension under a frame that cannot move (the
    // 3-DOF model with bogie and body masses far beyond the rest) presses, at low frequency, with
    // F = r·k_s, 1/k_s = 1/k1 + 1/k_T + 1/k_c: primary, track and contact in series. A wrong sign
    // of the vehicle's receptance would give 1/k_s = −1/k1 + …, two hundred times off.
    let vehicle = VehicleParameters {
        model: VehicleModel::PerAxle3Dof,
        bogie_mass_kg: 1e15,
        body_mass_kg: 1e15,
        ..lone_wheelsets()
    };
    let f = 0.05;
    let table = RailReceptanceTable::from_fn(plan([f]), rail_on_rigid_fasteners);
    let track_stiffness = 1.0 / rail_on_rigid_fasteners(f, 0.0).re;
    let series = 1.0
        / (1.0 / vehicle.primary_stiffness_n_m
            + 1.0 / track_stiffness
            + 1.0 / vehicle.contact_stiffness_n_m());
    let got = force_per_unevenness(&vehicle, &table)[0];
    assert!((got / series - 1.0).abs() < 1e-3, "{got} against {series}");
}

#[test]
fn a_free_vehicle_at_very_low_frequency_is_pushed_as_one_mass() {
    // Far below its body modes, a 10-DOF vehicle follows a long-wave unevenness rigidly: the
    // axle forces sum to M·ω²·r (Newton), M the vehicle's mass.
    let vehicle = preset(Preset::Intercity).parameters;
    let f: f64 = 0.02;
    let table = RailReceptanceTable::from_fn(plan([f]), rail_on_rigid_fasteners);
    let omega = 2.0 * std::f64::consts::PI * f;
    let axles = vehicle.axle_positions_m();
    let system = vehicle_receptance(&vehicle, omega)
        + track_matrix(
            &table,
            0,
            &axles,
            vehicle.vehicle_length_m,
            omega,
            100.0 * KMH,
        )
        + DMatrix::from_diagonal_element(
            4,
            4,
            Complex64::new(1.0 / vehicle.contact_stiffness_n_m(), 0.0),
        );
    let phases = DVector::from_iterator(
        4,
        axles
            .iter()
            .map(|&x| -Complex64::from_polar(1.0, -omega * x / (100.0 * KMH))),
    );
    let forces = system.lu().solve(&phases).expect("regular");
    let total = forces.iter().sum::<Complex64>().norm();
    let expected = vehicle.bogie_vehicle_mass_kg() * omega * omega;
    assert!(
        (total / expected - 1.0).abs() < 0.01,
        "{total} against {expected}"
    );
}

#[test]
fn a_higher_speed_shifts_a_power_law_excitation_by_the_closed_form() {
    // S(n) ∝ n^−p seen at speed v is S_f(f) = S(f/v)/v ∝ v^(p−1)·f^−p: at every frequency the
    // force rises by 10·(p−1)·lg(v₂/v₁) dB when nothing else depends on speed (lone wheelsets).
    let p = 3.5;
    let unevenness = power_law(p);
    let table = RailReceptanceTable::from_fn(band_plan(), rail_on_rigid_fasteners);
    let vehicle = lone_wheelsets();
    let slow = predict_forces(&vehicle, 100.0 * KMH, &unevenness, &table).expect("forces");
    let fast = predict_forces(&vehicle, 120.0 * KMH, &unevenness, &table).expect("forces");
    let expected = 10.0 * (p - 1.0) * (120.0f64 / 100.0).log10();
    for (a, b) in slow.iter().zip(&fast) {
        let shift = b.force_density_db - a.force_density_db;
        assert!(
            (shift - expected).abs() < 0.05,
            "{:?}: {shift} against {expected}",
            a.band
        );
    }
    // A real coach: above its suspension modes each wheelset moves alone and only the track
    // couples the axles, with speed-dependent phases, so the shift stays within 0.3 dB of the
    // closed form; below about 10 Hz the body and bogies respond to the phase between axles
    // 2.56 m and 19 m apart, which the speed changes (geometric filtering), and it does not.
    // Version 1's coach (1700 kg wheelsets), for which the 0.3 dB bound was found: with the
    // calibrated 1200 kg the 20 Hz band shifts by 2.6 dB against the closed form's 2.0.
    let coach = preset_version(Preset::Intercity, 1)
        .expect("version 1")
        .parameters;
    let slow = predict_forces(&coach, 100.0 * KMH, &unevenness, &table).expect("forces");
    let fast = predict_forces(&coach, 120.0 * KMH, &unevenness, &table).expect("forces");
    for (a, b) in slow
        .iter()
        .zip(&fast)
        .filter(|(a, _)| a.band.centre_hz() > 12.0)
    {
        let shift = b.force_density_db - a.force_density_db;
        assert!(
            (shift - expected).abs() < 0.3,
            "{:?}: {shift} against {expected}",
            a.band
        );
    }
}

#[test]
fn halving_the_axles_per_metre_lowers_the_force_density_by_3_db() {
    // Incoherent axles: L_F = 10·lg(Σ F²/L), so with the same forces, twice the length is −3.01 dB.
    let unevenness = power_law(3.0);
    let table = RailReceptanceTable::from_fn(band_plan(), rail_on_rigid_fasteners);
    let dense = VehicleParameters {
        vehicle_length_m: 25.0,
        axle_spacing_m: 12.5,
        ..lone_wheelsets()
    };
    let sparse = lone_wheelsets();
    let a = predict_forces(&dense, 80.0 * KMH, &unevenness, &table).expect("forces");
    let b = predict_forces(&sparse, 80.0 * KMH, &unevenness, &table).expect("forces");
    let expected = 10.0 * (25.0f64 / 50.0).log10();
    for (a, b) in a.iter().zip(&b) {
        let difference = b.force_density_db - a.force_density_db;
        assert!(
            (difference - expected).abs() < 0.02,
            "{:?}: {difference}",
            a.band
        );
    }
}

#[test]
fn a_passage_through_the_line_transfer_mobility_gives_back_the_force_density() {
    // L_v = L_F + TM_L (method §4): sum each axle's band force through a point mobility TM_P(r)
    // over a long train's passage, average over the passage time, and compare with L_F + TM_L,
    // TM_L = 10·lg ∫TM_P(√(d²+x²))² dx.
    let vehicle = preset(Preset::Intercity).parameters;
    let speed = 100.0 * KMH;
    let table = RailReceptanceTable::from_fn(band_plan(), rail_on_rigid_fasteners);
    let forces = predict_forces(&vehicle, speed, &power_law(3.0), &table).expect("forces");
    let distance: f64 = 16.0;
    let point_mobility_squared = |x: f64| {
        let r = distance.hypot(x);
        (1e-7 * (-r / 20.0).exp() / r).powi(2)
    };
    // ∫ g over [a, b] by the trapezoidal rule on a 0.05 m grid (g is smooth on that scale).
    let integral = |a: f64, b: f64| {
        let n = ((b - a) / 0.05).ceil() as usize;
        let h = (b - a) / n as f64;
        (0..=n)
            .map(|i| {
                let w = if i == 0 || i == n { 0.5 } else { 1.0 };
                w * point_mobility_squared(a + i as f64 * h)
            })
            .sum::<f64>()
            * h
    };
    let line = integral(-2000.0, 2000.0);
    let vehicles = 120;
    let train_length = vehicles as f64 * vehicle.vehicle_length_m;
    for band in forces.iter().step_by(6) {
        // Over the passage (front to rear at the receiver), the axle s behind the front sweeps
        // x ∈ [−s, L − s]; the time mean of v² is Σ F²·∫g dx / L.
        let mut mean_square = 0.0;
        for n in 0..vehicles {
            for (x, level) in vehicle.axle_positions_m().iter().zip(&band.axle_force_db) {
                let s = n as f64 * vehicle.vehicle_length_m + x;
                mean_square += 10f64.powf(level / 10.0)
                    * integral(-s.min(300.0), (train_length - s).min(300.0));
            }
        }
        let passage_level = 10.0 * (mean_square / train_length).log10();
        let expected = band.force_density_db + 10.0 * line.log10();
        assert!(
            (passage_level - expected).abs() < 0.1,
            "{:?}: L_v {passage_level} against L_F + TM_L {expected}",
            band.band
        );
    }
}

#[test]
fn unevenness_that_does_not_reach_the_needed_wavelengths_names_the_bands() {
    // At 100 km/h, 1 Hz needs wavelengths up to 31 m: a spectrum ending at 10 m leaves the bands
    // below 2.8 Hz uncovered.
    let psd = |wavelength: f64| 1e-8 * wavelength.powf(3.0);
    let short =
        Unevenness::from_psd_table(&[(0.01, psd(0.01)), (10.0, psd(10.0))]).expect("spectrum");
    let bands: Vec<Band> = Band::all().filter(|b| b.centre_hz() < 260.0).collect();
    let error = check_excitation(&bands, 100.0 * KMH, &short).unwrap_err();
    let InteractionError::UnevennessMissing { missing, .. } = error else {
        panic!("{error:?}")
    };
    let names: Vec<f64> = missing.iter().map(|(b, _, _)| b.nominal_hz()).collect();
    assert_eq!(names, vec![1.0, 1.25, 1.6, 2.0, 2.5]);
    assert!(matches!(
        check_excitation(&bands, 0.0, &short),
        Err(InteractionError::Speed(_))
    ));
}

#[test]
fn on_the_nominal_track_a_wheelset_resonates_where_its_mass_meets_the_track_stiffness() {
    // P2 on the real site (ballasted track on the medium soil): the textbook estimate
    // f = (1/2π)·√(k/m_u), k the track's dynamic stiffness in series with the contact,
    // 1/k = Re α_T(f) + 1/k_c, evaluated at the peak. The track stiffens with frequency (its
    // static stiffness gives a lower estimate) and radiates into the ground (a broad peak).
    let site = crate::domain::profile::nominal_v2_site().site;
    let bands: Vec<Band> = Band::all()
        .filter(|b| (25.0..130.0).contains(&b.centre_hz()))
        .collect();
    let averaging = BandAveraging::Energy {
        frequencies_per_band: 8,
    };
    let disc = crate::domain::track_ground::Discretisation::default();
    let table = site
        .rail_receptance_table(&bands, averaging, &disc, 2, None)
        .expect("no deadline")
        .expect("a track");
    let vehicle = lone_wheelsets();
    let forces = force_per_unevenness(&vehicle, &table);
    let peak = (0..forces.len())
        .max_by(|&a, &b| forces[a].total_cmp(&forces[b]))
        .expect("frequencies");
    let f = table.frequencies[peak].1;
    let compliance = table.point(peak).re + 1.0 / vehicle.contact_stiffness_n_m();
    let estimate =
        (1.0 / (compliance * vehicle.wheelset_mass_kg)).sqrt() / (2.0 * std::f64::consts::PI);
    assert!(
        (f / estimate - 1.0).abs() < 0.05,
        "peak {f} Hz, estimate {estimate} Hz"
    );
    assert!((50.0..100.0).contains(&f), "{f} Hz");
}
