//! The track–ground model's cost estimate against its measured single-thread time on sites from
//! the nominal one to soft, stiff, lightly and heavily damped soils with receivers to 98 m:
//! `cargo run --release --example cost_estimate` (about two minutes). BENCHMARKS.md and
//! RELIABILITY.md quote its output.

use tvi_service::domain::ground::{HalfSpace, LayeredGround};
use tvi_service::domain::profile::profile_bands;
use tvi_service::domain::track::{BallastedTrack, Track};
use tvi_service::domain::track_ground::{BandAveraging, Discretisation, Site, StripCoupling};
fn main() {
    let ten = vec![10., 20., 30., 40., 50., 60., 70., 80., 90., 98.];
    let cases: Vec<(f64, f64, f64, Vec<f64>, usize)> = vec![
        (50.0, 1000.0, 0.01, ten.clone(), 4),
        (200.0, 400.0, 0.025, vec![16.0], 5),
        (200.0, 400.0, 0.025, vec![98.0], 2),
        (200.0, 400.0, 0.1, vec![98.0], 2),
        (50.0, 100.0, 0.025, vec![50.0], 2),
        (100.0, 200.0, 0.025, vec![8.0, 16.0, 32.0], 5),
        (400.0, 800.0, 0.025, vec![8.0, 16.0, 32.0], 5),
        (200.0, 400.0, 0.025, vec![98.0], 5),
        (100.0, 200.0, 0.01, vec![98.0], 2),
    ];
    for (s, p, d, distances, n) in cases {
        let site = Site {
            track: Track::Ballasted(BallastedTrack::table2()),
            ground: LayeredGround::homogeneous(HalfSpace::new(s, p, 1800.0, d).unwrap()),
            coupling: StripCoupling::Average,
        };
        let bands = profile_bands();
        let avg = BandAveraging::Energy {
            frequencies_per_band: n,
        };
        let disc = Discretisation::default();
        let est = site.estimated_seconds(&bands, &distances, avg, &disc);
        let t = std::time::Instant::now();
        let pred = site
            .predict(&bands, &distances, avg, &disc, 1, None)
            .unwrap();
        let took = t.elapsed().as_secs_f64();
        let evals: usize = pred.responses.iter().map(|r| r.integrand_evaluations).sum();
        println!(
            "S {s} m/s, P {p} m/s, damping {d}, {} distances to {} m, {n} frequencies per band: estimate {est:.2} s, measured {took:.2} s (1 thread), ratio {:.2}, evaluations per frequency {:.0}",
            distances.len(),
            distances.iter().cloned().fold(0.0, f64::max),
            took / est,
            evals as f64 / pred.responses.len() as f64
        );
    }
}
