//! `cargo bench --bench ground_identify`: a ground identified cold from synthetic TM_L, on the
//! machine's two threads: a homogeneous soil (goal ≤ 5 s) and one soft layer over a half-space
//! (goal ≤ 60 s), each with the recovered parameters beside the truth. Not a timed test: the
//! times are printed, and BENCHMARKS.md quotes them.

use std::time::Instant;

use tvi_service::domain::bands::Band;
use tvi_service::domain::ground::dispersion::fundamental_rayleigh_phase_velocity_m_s;
use tvi_service::domain::ground::{HalfSpace, Layer, LayeredGround};
use tvi_service::domain::ground_identification::{
    Bounds, DEFAULT_PHASE_VELOCITY_STD, DEFAULT_STD_DB, Fixed, GroundModel, MeasuredBand,
    MeasuredLine, MeasuredPhaseVelocity, Parameterisation, Problem, identify, plan,
};
use tvi_service::domain::track::{BallastedTrack, Track};
use tvi_service::domain::track_ground::{BandAveraging, Discretisation, Site, StripCoupling};

/// TM_L of `ground` at each distance, plus a deterministic noise uniform in ±`noise_db` (the
/// sequence of the domain tests' synthetic sites).
fn measured(
    ground: &LayeredGround,
    distances_m: &[f64],
    bands: &[Band],
    noise_db: f64,
) -> Vec<MeasuredLine> {
    let mut state = 12345u64;
    let mut noise = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * noise_db
    };
    let site = Site {
        track: Track::Ballasted(BallastedTrack::table2()),
        ground: ground.clone(),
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
        .expect("no deadline");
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

/// The fundamental mode's phase velocity at the third-octave centres of 4–80 Hz, as a MASW
/// survey would give it.
fn dispersion(ground: &LayeredGround) -> Vec<MeasuredPhaseVelocity> {
    Band::all()
        .map(|b| b.nominal_hz())
        .filter(|f| (4.0..=80.0).contains(f))
        .filter_map(|frequency_hz| {
            let c = fundamental_rayleigh_phase_velocity_m_s(ground, frequency_hz)?;
            Some(MeasuredPhaseVelocity {
                frequency_hz,
                phase_velocity_m_s: c,
                std_m_s: DEFAULT_PHASE_VELOCITY_STD * c,
            })
        })
        .collect()
}

/// One synthetic site: its truth, the model fitted, and what was measured.
struct Case<'a> {
    label: &'a str,
    truth: &'a LayeredGround,
    model: GroundModel,
    distances_m: &'a [f64],
    noise_db: f64,
    with_dispersion: bool,
}

fn run(case: Case<'_>) {
    let Case {
        label,
        truth,
        model,
        distances_m,
        noise_db,
        with_dispersion,
    } = case;
    // `cargo bench --bench ground_identify -- WORD` runs the cases whose label holds WORD.
    if let Some(filter) = std::env::args().skip(1).find(|a| !a.starts_with('-'))
        && !label.contains(&filter)
    {
        return;
    }
    let bands: Vec<Band> = Band::all()
        .filter(|b| (4.0..=125.0).contains(&b.nominal_hz()))
        .collect();
    let problem = Problem {
        track: Track::Ballasted(BallastedTrack::table2()),
        coupling: StripCoupling::RigidStrip,
        measurements: measured(truth, distances_m, &bands, noise_db),
        dispersion: if with_dispersion {
            dispersion(truth)
        } else {
            Vec::new()
        },
        parameterisation: Parameterisation::new(model, Fixed::default(), &Bounds::default()),
        predict_distances_m: vec![24.0],
        frequencies_per_band: 5,
    };
    let (_, planned, frequencies) = plan(&problem);
    let started = Instant::now();
    let found = identify(&problem, 2, None).expect("no deadline");
    let seconds = started.elapsed().as_secs_f64();
    // The job's progress counts this plan: the search never spends more.
    assert!(
        found.evaluations <= planned,
        "{} evaluations of {planned} planned",
        found.evaluations
    );
    println!(
        "{label}: {seconds:.2} s, {} evaluations ({planned} planned, {frequencies} frequencies), rms misfit {:.3} dB",
        found.evaluations, found.rms_misfit_db
    );
    for estimate in &found.estimates {
        println!(
            "  {} of {:?}: {:.4} [{:.4}, {:.4}]",
            estimate.parameter.quantity.name(),
            estimate.parameter.part,
            estimate.value,
            estimate.interval.0,
            estimate.interval.1
        );
    }
    println!("  truth: {truth:?}");
}

fn main() {
    let soil = |s: f64, nu: f64, zeta: f64| {
        let p = s * ((2.0 - 2.0 * nu) / (1.0 - 2.0 * nu)).sqrt();
        HalfSpace::new(s, p, 1800.0, zeta).expect("physical")
    };
    let homogeneous = LayeredGround::homogeneous(soil(150.0, 0.3, 0.04));
    let layered = LayeredGround::new(
        vec![Layer {
            thickness_m: 3.0,
            soil: soil(120.0, 0.3, 0.03),
        }],
        soil(300.0, 0.3, 0.03),
    )
    .expect("valid");
    let one_layer = GroundModel::Layered {
        layers: 1,
        per_layer: false,
    };
    let three = [8.0, 16.0, 32.0];
    let cases = [
        (
            "homogeneous 150 m/s, ν 0.3, 4 %",
            &homogeneous,
            GroundModel::Homogeneous,
            &three[..],
            0.0,
            false,
        ),
        (
            "3 m of 120 m/s over 300 m/s, ν 0.3, 3 %",
            &layered,
            one_layer,
            &three[..],
            0.0,
            false,
        ),
        (
            "the same with its dispersion curve",
            &layered,
            one_layer,
            &three[..],
            0.0,
            true,
        ),
        (
            "the same from TM_L at 16 m and its dispersion curve",
            &layered,
            one_layer,
            &[16.0][..],
            0.0,
            true,
        ),
        (
            "the same at 8/16/32 m with ±0.5 dB noise and its dispersion curve",
            &layered,
            one_layer,
            &three[..],
            0.5,
            true,
        ),
    ];
    for (label, truth, model, distances_m, noise_db, with_dispersion) in cases {
        run(Case {
            label,
            truth,
            model,
            distances_m,
            noise_db,
            with_dispersion,
        });
    }
}
