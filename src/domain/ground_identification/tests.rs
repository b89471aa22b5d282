//! Synthetic sites: TM_L predicted by the model for a known ground (with and without ±0.5 dB
//! of deterministic noise), then identified from it.

use super::*;
use crate::domain::ground::HalfSpace;
use crate::domain::track::BallastedTrack;

fn bands(low_hz: f64, high_hz: f64) -> Vec<Band> {
    Band::all()
        .filter(|b| (low_hz..=high_hz).contains(&b.nominal_hz()))
        .collect()
}

/// TM_L of `ground` under the Table 2 ballasted track, band averages, at each distance, plus a
/// deterministic noise of up to `noise_db` (a fixed sequence, uniform in ±noise_db).
fn synthetic(
    ground: LayeredGround,
    distances_m: &[f64],
    bands: &[Band],
    noise_db: f64,
) -> Vec<MeasuredLine> {
    let site = Site {
        track: Track::Ballasted(BallastedTrack::table2()),
        ground,
        coupling: StripCoupling::RigidStrip,
    };
    let prediction = site
        .predict(
            bands,
            distances_m,
            BandAveraging::default(),
            &Discretisation::default(),
            2,
            None,
        )
        .unwrap();
    let mut state = 12345u64;
    let mut noise = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * noise_db
    };
    distances_m
        .iter()
        .enumerate()
        .map(|(d, &distance_m)| MeasuredLine {
            distance_m,
            bands: prediction
                .band_levels
                .iter()
                .map(|(band, levels)| MeasuredBand {
                    band: *band,
                    level_db: levels[d] + noise(),
                    std_db: DEFAULT_STD_DB,
                })
                .collect(),
        })
        .collect()
}

fn problem(measurements: Vec<MeasuredLine>, model: GroundModel, fixed: Fixed) -> Problem {
    Problem {
        track: Track::Ballasted(BallastedTrack::table2()),
        coupling: StripCoupling::RigidStrip,
        measurements,
        dispersion: Vec::new(),
        parameterisation: Parameterisation::new(model, fixed, &Bounds::default()),
        predict_distances_m: vec![24.0],
        frequencies_per_band: 5,
    }
}

fn estimate(found: &Identification, quantity: Quantity, part: Part) -> Estimate {
    *found
        .estimates
        .iter()
        .find(|e| e.parameter.quantity == quantity && e.parameter.part == part)
        .expect("fitted")
}

/// A held-back distance (24 m) predicted from the fit against the truth there, dB.
fn held_back_error(found: &Identification, truth: LayeredGround, bands: &[Band]) -> f64 {
    let truth = synthetic(truth, &[24.0], bands, 0.0);
    found.predicted[0]
        .levels_db
        .iter()
        .zip(&truth[0].bands)
        .map(|((_, fitted), true_band)| (fitted - true_band.level_db).abs())
        .fold(0.0, f64::max)
}

/// A soft homogeneous soil (150 m/s, ν 0.3, 4 % damping) under the Table 2 track, 4–125 Hz at
/// 8, 16 and 32 m: recovered noise-free to 2 %, and with ±0.5 dB of noise to 10 % in c_s with
/// the truth inside its interval; TM_L at the held-back 24 m within 1 dB.
#[test]
fn a_homogeneous_soil_is_recovered_from_its_tm_l() {
    let soil = HalfSpace::new(150.0, parameters::p_wave_m_s(150.0, 0.3), 1800.0, 0.04).unwrap();
    let truth = LayeredGround::homogeneous(soil);
    let bands = bands(4.0, 125.0);
    for (noise_db, tolerance) in [(0.0, 0.02), (0.5, 0.10)] {
        let measured = synthetic(truth.clone(), &[8.0, 16.0, 32.0], &bands, noise_db);
        let problem = problem(measured, GroundModel::Homogeneous, Fixed::default());
        assert!(check(&problem).is_empty());
        let found = identify(&problem, 2, None).unwrap();
        let s_wave = estimate(&found, Quantity::SWave, Part::HalfSpace);
        assert!(
            (s_wave.value / 150.0 - 1.0).abs() < tolerance,
            "±{noise_db} dB: c_s {} m/s, rms {} dB after {} evaluations, {:?}",
            s_wave.value,
            found.rms_misfit_db,
            found.evaluations,
            found.estimates
        );
        // With noise the interval holds the truth; noise-free, it is as narrow as the model's
        // own numerical scatter and need not.
        if noise_db > 0.0 {
            assert!(
                s_wave.interval.0 <= 150.0 && 150.0 <= s_wave.interval.1,
                "{s_wave:?}"
            );
        }
        let damping = estimate(&found, Quantity::DampingRatio, Part::All);
        assert!(
            (damping.value / 0.04 - 1.0).abs() < 2.0 * tolerance + 0.05,
            "{damping:?}"
        );
        assert!(
            found.rms_misfit_db < noise_db.max(0.05) + 0.1,
            "{}",
            found.rms_misfit_db
        );
        let held_back = held_back_error(&found, truth.clone(), &bands);
        assert!(held_back < 1.0, "24 m: {held_back} dB");
        assert!(found.evaluations <= plan(&problem).1);
    }
}

/// The same request twice gives the same answer, bit for bit.
#[test]
fn an_identification_is_deterministic() {
    let truth = LayeredGround::homogeneous(HalfSpace::medium_soil());
    let bands = bands(8.0, 80.0);
    let measured = synthetic(truth, &[8.0, 16.0], &bands, 0.5);
    let fixed = Fixed {
        poisson_ratio: Some(1.0 / 3.0),
        ..Fixed::default()
    };
    let problem = problem(measured, GroundModel::Homogeneous, fixed);
    let a = identify(&problem, 2, None).unwrap();
    let b = identify(&problem, 1, None).unwrap();
    assert_eq!(
        (a.estimates, a.fitted, a.predicted, a.evaluations),
        (b.estimates, b.fitted, b.predicted, b.evaluations)
    );
}

/// Data no ground gives, and a layered model from one distance, are refused before any model
/// runs; with too few bands for the parameters, too.
#[test]
fn impossible_data_are_refused() {
    let line = |distance_m: f64, levels: &[f64]| MeasuredLine {
        distance_m,
        bands: bands(10.0, 63.0)
            .into_iter()
            .zip(levels)
            .map(|(band, &level_db)| MeasuredBand {
                band,
                level_db,
                std_db: DEFAULT_STD_DB,
            })
            .collect(),
    };
    let layered = GroundModel::Layered {
        layers: 1,
        per_layer: false,
    };
    let one = problem(vec![line(8.0, &[-130.0; 9])], layered, Fixed::default());
    assert!(check(&one).contains(&ProblemError::LayeredFromOneDistance));
    let positive = problem(
        vec![line(
            8.0,
            &[
                -130.0, 3.0, -131.0, -132.0, -133.0, -134.0, -135.0, -136.0, -137.0,
            ],
        )],
        GroundModel::Homogeneous,
        Fixed::default(),
    );
    assert!(
        matches!(check(&positive)[..], [ProblemError::PositiveLevel { measurement: 0, level_db, .. }] if level_db == 3.0)
    );
    let rising = problem(
        vec![line(8.0, &[-140.0; 9]), line(32.0, &[-135.0; 9])],
        GroundModel::Homogeneous,
        Fixed::default(),
    );
    assert!(matches!(
        check(&rising)[..],
        [ProblemError::RisesWithDistance {
            near: 0,
            far: 1,
            ..
        }]
    ));
    let short = problem(
        vec![MeasuredLine {
            distance_m: 8.0,
            bands: line(8.0, &[-130.0; 9]).bands[..3].to_vec(),
        }],
        GroundModel::Homogeneous,
        Fixed::default(),
    );
    assert!(matches!(
        check(&short)[..],
        [ProblemError::TooFewValues {
            data: 3,
            parameters: 3,
            ..
        }]
    ));
}

/// One soft layer (3 m of 120 m/s) over a stiffer half-space (300 m/s), ν 0.3, 3 %, from TM_L
/// at one distance (16 m) and the site's dispersion curve at 4–80 Hz (which TM_L at one
/// distance needs: without it the model is refused). The band-averaged misfit has shallow
/// minima near the truth (one at 3.13 m, 125.7 m/s, ×2.46, ν 0.28 with 0.44 dB rms, behind a
/// ridge of 0.45 dB on the line to the truth), so the bounds asserted are those of the basin the
/// search reaches: each parameter within 6 %, rms under 0.6 dB, TM_L at a held-back 24 m within
/// 1 dB rms.
#[test]
fn one_layer_is_recovered_from_one_distance_and_its_dispersion_curve() {
    use crate::domain::ground::Layer;
    use crate::domain::ground::dispersion::fundamental_rayleigh_phase_velocity_m_s;
    let soil = |s: f64| HalfSpace::new(s, parameters::p_wave_m_s(s, 0.3), 1800.0, 0.03).unwrap();
    let truth = LayeredGround::new(
        vec![Layer {
            thickness_m: 3.0,
            soil: soil(120.0),
        }],
        soil(300.0),
    )
    .unwrap();
    let tm_bands = bands(4.0, 125.0);
    let layered = GroundModel::Layered {
        layers: 1,
        per_layer: false,
    };
    let measured = synthetic(truth.clone(), &[16.0], &tm_bands, 0.0);
    let mut problem = problem(measured, layered, Fixed::default());
    assert_eq!(check(&problem), [ProblemError::LayeredFromOneDistance]);
    problem.dispersion = bands(4.0, 80.0)
        .iter()
        .map(|b| {
            let frequency_hz = b.nominal_hz();
            let c = fundamental_rayleigh_phase_velocity_m_s(&truth, frequency_hz).unwrap();
            MeasuredPhaseVelocity {
                frequency_hz,
                phase_velocity_m_s: c,
                std_m_s: DEFAULT_PHASE_VELOCITY_STD * c,
            }
        })
        .collect();
    assert!(check(&problem).is_empty());
    let found = identify(&problem, 2, None).unwrap();
    let ground = &found.ground;
    let layer = &ground.layers()[0];
    for (value, truth) in [
        (layer.thickness_m, 3.0),
        (layer.soil.s_wave_m_s(), 120.0),
        (ground.halfspace().s_wave_m_s(), 300.0),
    ] {
        assert!(
            (value / truth - 1.0).abs() < 0.06,
            "{value} for {truth}: {ground:?}, rms {} dB",
            found.rms_misfit_db
        );
    }
    assert!(found.rms_misfit_db < 0.6, "{}", found.rms_misfit_db);
    assert_eq!(found.dispersion.len(), problem.dispersion.len());
    // At 24 m, held back: within 1 dB rms over the bands; the largest band error (1.9 dB when
    // written) is where the fit's layer resonance sits a little off the truth's.
    let truth_24 = synthetic(truth, &[24.0], &tm_bands, 0.0);
    let errors: Vec<f64> = (found.predicted[0].levels_db.iter().zip(&truth_24[0].bands))
        .map(|((_, fitted), true_band)| fitted - true_band.level_db)
        .collect();
    let rms = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt();
    assert!(rms < 1.0, "24 m: {rms} dB rms, {errors:?}");
}
