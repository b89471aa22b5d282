//! The admission's cost estimate against the time the track–ground model takes, on six kinds of
//! site (the estimate was 3–40× pessimistic on heavy sites, so sites that would
//! finish within the timeout were refused with 422). Each site is computed once cold on one
//! thread (the estimate is of single-thread seconds), in a fresh order of kinds, and the ratio
//! estimate ÷ measured is printed; the goal is 0.5–2 on every kind. Release build, quiet
//! machine: `cargo bench --bench cost_estimate`.

use std::time::Instant;

use tvi_service::domain::ground::{HalfSpace, Layer, LayeredGround};
use tvi_service::domain::profile::profile_bands;
use tvi_service::domain::track::{BallastedTrack, SlabTrack, Track};
use tvi_service::domain::track_ground::{BandAveraging, Discretisation, Site, StripCoupling};

fn soil(s_wave: f64, damping: f64) -> HalfSpace {
    HalfSpace::new(s_wave, 2.0 * s_wave, 1800.0, damping).unwrap()
}

fn ballasted(ground: LayeredGround) -> Site {
    Site {
        track: Track::Ballasted(BallastedTrack::table2()),
        ground,
        coupling: StripCoupling::RigidStrip,
    }
}

fn layers(soils: &[HalfSpace], halfspace: HalfSpace) -> LayeredGround {
    let layers = soils
        .iter()
        .map(|&soil| Layer {
            thickness_m: 2.0,
            soil,
        })
        .collect();
    LayeredGround::new(layers, halfspace).unwrap()
}

/// The six kinds: what a site's cost depends on (softness, damping, distance, layers, track,
/// frequencies per band).
fn kinds() -> Vec<(&'static str, Site, Vec<f64>, BandAveraging)> {
    let medium = HalfSpace::medium_soil();
    vec![
        (
            "nominal half-space, 8/16/32 m",
            ballasted(LayeredGround::homogeneous(medium)),
            vec![8.0, 16.0, 32.0],
            BandAveraging::Centre,
        ),
        (
            "soft damped soil (100 m/s, 5 %), 8/16/32 m",
            ballasted(LayeredGround::homogeneous(soil(100.0, 0.05))),
            vec![8.0, 16.0, 32.0],
            BandAveraging::Centre,
        ),
        (
            "stiff soil (350 m/s), 64 m, 3 per band",
            ballasted(LayeredGround::homogeneous(soil(350.0, 0.02))),
            vec![64.0],
            BandAveraging::Energy {
                frequencies_per_band: 3,
            },
        ),
        (
            "one soft layer over a half-space, 8/16/32 m",
            ballasted(layers(&[soil(120.0, 0.03)], soil(300.0, 0.02))),
            vec![8.0, 16.0, 32.0],
            BandAveraging::Centre,
        ),
        (
            "three layers over a half-space, 8/16/32 m",
            ballasted(layers(
                &[soil(100.0, 0.03), soil(150.0, 0.03), soil(200.0, 0.03)],
                soil(300.0, 0.02),
            )),
            vec![8.0, 16.0, 32.0],
            BandAveraging::Centre,
        ),
        (
            "slab track on the medium soil, 16 m",
            Site {
                track: Track::Slab(SlabTrack::table2()),
                ground: LayeredGround::homogeneous(medium),
                coupling: StripCoupling::RigidStrip,
            },
            vec![16.0],
            BandAveraging::Centre,
        ),
    ]
}

fn main() {
    let bands = profile_bands();
    let disc = Discretisation::default();
    println!(
        "{:<46} {:>10} {:>10} {:>10} {:>10} {:>10} {:>7}",
        "site", "typical s", "growth s", "tables s", "estimate s", "measured s", "ratio"
    );
    let mut worst: (f64, f64) = (f64::INFINITY, 0.0);
    for (name, site, distances, averaging) in kinds() {
        let estimate = site.estimated_seconds(&bands, &distances, averaging, &disc);
        let parts = site.estimated_parts(&bands, &distances, averaging, &disc);
        let started = Instant::now();
        let answer = site.predict(&bands, &distances, averaging, &disc, 1, None);
        let measured = started.elapsed().as_secs_f64();
        assert!(answer.is_ok());
        let ratio = estimate / measured;
        worst = (worst.0.min(ratio), worst.1.max(ratio));
        println!(
            "{name:<46} {:>10.3} {:>10.3} {:>10.3} {estimate:>10.3} {measured:>10.3} {ratio:>7.2}",
            parts.typical_s, parts.growth_s, parts.tables_s
        );
    }
    println!(
        "estimate ÷ measured from {:.2} to {:.2} (goal: within 0.5–2 on every kind)",
        worst.0, worst.1
    );
}
