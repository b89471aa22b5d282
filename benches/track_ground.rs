//! The track–ground model: one TM_L spectrum over 1–250 Hz (25 bands, band centres) at three
//! distances, for the half-space and a three-layer ground, on one thread and on two; how the
//! cost grows with the number of frequencies and of layers, with the distance, the frequency and
//! the soil's softness; and a new site (rail receptance table and TM_L) as the service meets it.
//! Run: `cargo bench --bench track_ground`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use tvi_service::domain::bands::Band;
use tvi_service::domain::ground::{HalfSpace, Layer, LayeredGround};
use tvi_service::domain::profile::profile_bands;
use tvi_service::domain::track::{BallastedTrack, SlabTrack, Track};
use tvi_service::domain::track_ground::{BandAveraging, Discretisation, Site, StripCoupling};

const DISTANCES_M: [f64; 3] = [8.0, 16.0, 32.0];

fn site(layers: usize) -> Site {
    let medium = HalfSpace::medium_soil();
    let soft = HalfSpace::new(150.0, 300.0, 1800.0, 0.03).unwrap();
    let stiff = HalfSpace::new(300.0, 600.0, 2000.0, 0.02).unwrap();
    let layers: Vec<Layer> = [soft, medium, stiff]
        .into_iter()
        .cycle()
        .take(layers)
        .map(|soil| Layer {
            thickness_m: 2.0,
            soil,
        })
        .collect();
    let halfspace = HalfSpace::new(400.0, 800.0, 2100.0, 0.02).unwrap();
    Site {
        track: Track::Ballasted(BallastedTrack::table2()),
        ground: if layers.is_empty() {
            LayeredGround::homogeneous(medium)
        } else {
            LayeredGround::new(layers, halfspace).unwrap()
        },
        coupling: StripCoupling::Average,
    }
}

fn spectrum(c: &mut Criterion) {
    let bands = profile_bands();
    let disc = Discretisation::default();
    let mut group = c.benchmark_group("tm_l_1_to_250_hz_3_distances");
    group.sample_size(10);
    for (name, layers) in [("halfspace", 0), ("three_layers", 3)] {
        let site = site(layers);
        for threads in [1usize, 2] {
            group.bench_function(BenchmarkId::new(name, format!("{threads}_threads")), |b| {
                b.iter(|| {
                    site.predict(
                        &bands,
                        &DISTANCES_M,
                        BandAveraging::Centre,
                        &disc,
                        threads,
                        None,
                    )
                })
            });
        }
    }
    group.finish();
}

/// The cost of each coupling (at most twice `average`'s), side by side in one run: TM_L
/// of the nominal track and soil over 1–250 Hz (band centres) at three distances and at one, and
/// the rail receptance at the 40 Hz band's five frequencies, which the vehicle model needs; one
/// thread.
fn coupling(c: &mut Criterion) {
    let bands = profile_bands();
    let disc = Discretisation::default();
    let band_40 = [Band::from_frequency(40.0).unwrap()];
    let mut group = c.benchmark_group("coupling");
    group.sample_size(10);
    for (name, coupling) in [
        ("average", StripCoupling::Average),
        ("centre", StripCoupling::Centre),
        ("rigid_strip", StripCoupling::RigidStrip),
        ("ballast_spread", StripCoupling::BallastSpread),
    ] {
        let site = Site {
            coupling,
            ..site(0)
        };
        group.bench_function(BenchmarkId::new("tm_l_1_to_250_hz", name), |b| {
            b.iter(|| site.predict(&bands, &DISTANCES_M, BandAveraging::Centre, &disc, 1, None))
        });
        // One receiver, as profiles and site profiles ask: the matrix's share is largest there.
        group.bench_function(BenchmarkId::new("tm_l_1_to_250_hz_16_m", name), |b| {
            b.iter(|| site.predict(&bands, &[16.0], BandAveraging::Centre, &disc, 1, None))
        });
        group.bench_function(BenchmarkId::new("rail_receptance_40_hz_band", name), |b| {
            b.iter(|| {
                site.rail_receptance_table(&band_40, BandAveraging::default(), &disc, 1, None)
            })
        });
    }
    group.finish();
}

fn growth(c: &mut Criterion) {
    let disc = Discretisation::default();
    let band = Band::from_frequency(40.0).unwrap();
    let mut group = c.benchmark_group("tm_l_40_hz_band_3_distances");
    group.sample_size(10);
    for per_band in [1usize, 3, 5, 9] {
        let site = site(0);
        let averaging = BandAveraging::Energy {
            frequencies_per_band: per_band,
        };
        group.bench_function(BenchmarkId::new("frequencies", per_band), |b| {
            b.iter(|| site.predict(&[band], &DISTANCES_M, averaging, &disc, 1, None))
        });
    }
    for layers in [0usize, 1, 3, 6, 10] {
        let site = site(layers);
        group.bench_function(BenchmarkId::new("layers", layers), |b| {
            b.iter(|| site.predict(&[band], &DISTANCES_M, BandAveraging::Centre, &disc, 1, None))
        });
    }
    group.finish();
}

/// The rail receptance table of a site (what the vehicle model needs, once per site): 1–250 Hz,
/// five frequencies per band, against TM_L at one distance at the same frequencies, and the
/// cost estimate's ratio to the measured time on the paper's five sites.
fn rail_receptance(c: &mut Criterion) {
    let bands = profile_bands();
    let disc = Discretisation::default();
    let averaging = BandAveraging::default();
    let nominal = site(0);
    let mut group = c.benchmark_group("rail_receptance_1_to_250_hz_125_frequencies");
    group.sample_size(10);
    for threads in [1usize, 2] {
        group.bench_function(
            BenchmarkId::new("table", format!("{threads}_threads")),
            |b| b.iter(|| nominal.rail_receptance_table(&bands, averaging, &disc, threads, None)),
        );
    }
    group.bench_function("tm_l_16_m_2_threads", |b| {
        b.iter(|| nominal.predict(&bands, &[16.0], averaging, &disc, 2, None))
    });
    group.finish();

    let soil = |s: f64| HalfSpace::new(s, 2.0 * s, 1800.0, 0.025).unwrap();
    let mut soft_pads = BallastedTrack::table2();
    soft_pads.railpad_stiffness_n_m = 40e6;
    let sites = [
        ("nominal", nominal.clone()),
        (
            "soft pads",
            Site {
                track: Track::Ballasted(soft_pads),
                ..nominal.clone()
            },
        ),
        (
            "slab",
            Site {
                track: Track::Slab(SlabTrack::table2()),
                ..nominal.clone()
            },
        ),
        (
            "soft soil",
            Site {
                ground: LayeredGround::homogeneous(soil(100.0)),
                ..nominal.clone()
            },
        ),
        (
            "stiff soil",
            Site {
                ground: LayeredGround::homogeneous(soil(400.0)),
                ..nominal.clone()
            },
        ),
    ];
    for (name, site) in sites {
        let started = std::time::Instant::now();
        site.rail_receptance_table(&bands, averaging, &disc, 1, None)
            .unwrap();
        let seconds = started.elapsed().as_secs_f64();
        let estimate = site.estimated_receptance_seconds(&bands, averaging, &disc);
        println!(
            "rail receptance, {name}: {seconds:.2} s on one thread, estimate {estimate:.2} s (×{:.2})",
            estimate / seconds
        );
    }
}

/// A new site as the service meets it: the rail receptance table for the vehicle
/// model and TM_L at three distances, 1–250 Hz, five frequencies per band, the nominal site
/// (track of Table 2, medium soil, rigid strip), on two threads; and the same for two sites one
/// after the other (a study's new sites): the cost is per site.
fn new_site(c: &mut Criterion) {
    let bands = profile_bands();
    let disc = Discretisation::default();
    let averaging = BandAveraging::default();
    let nominal = Site {
        coupling: StripCoupling::RigidStrip,
        ..site(0)
    };
    let soft = Site {
        ground: LayeredGround::homogeneous(HalfSpace::new(100.0, 200.0, 1800.0, 0.025).unwrap()),
        ..nominal.clone()
    };
    let solve = |site: &Site| {
        site.rail_receptance_table(&bands, averaging, &disc, 2, None)
            .unwrap();
        site.predict(&bands, &DISTANCES_M, averaging, &disc, 2, None)
            .unwrap();
    };
    let mut group = c.benchmark_group("new_site_2_threads");
    group.sample_size(10);
    group.bench_function("sites/1", |b| b.iter(|| solve(&nominal)));
    group.bench_function("sites/2", |b| {
        b.iter(|| {
            solve(&nominal);
            solve(&soft);
        })
    });
    group.finish();
}

/// How the cost grows, one thread, band centres: with the receiver distance (TM_L
/// over 1–250 Hz at one distance), with the frequency (TM_L at three distances and the rail
/// receptance at one band's centre), and with the soil's softness (TM_L at three distances and
/// the rail receptance over 1–250 Hz on soils of 100, 200 and 400 m/s).
fn cost_growth(c: &mut Criterion) {
    let bands = profile_bands();
    let disc = Discretisation::default();
    let nominal = Site {
        coupling: StripCoupling::RigidStrip,
        ..site(0)
    };
    let mut group = c.benchmark_group("cost_growth");
    group.sample_size(10);
    for distance_m in [8.0, 16.0, 32.0, 64.0] {
        group.bench_function(BenchmarkId::new("tm_l_distance_m", distance_m), |b| {
            b.iter(|| nominal.predict(&bands, &[distance_m], BandAveraging::Centre, &disc, 1, None))
        });
    }
    for frequency_hz in [10.0, 40.0, 160.0, 250.0] {
        let band = [Band::from_frequency(frequency_hz).unwrap()];
        group.bench_function(BenchmarkId::new("tm_l_frequency_hz", frequency_hz), |b| {
            b.iter(|| nominal.predict(&band, &DISTANCES_M, BandAveraging::Centre, &disc, 1, None))
        });
        group.bench_function(
            BenchmarkId::new("rail_receptance_frequency_hz", frequency_hz),
            |b| {
                b.iter(|| {
                    nominal.rail_receptance_table(&band, BandAveraging::Centre, &disc, 1, None)
                })
            },
        );
    }
    for s_wave_m_s in [100.0, 200.0, 400.0] {
        let site = Site {
            ground: LayeredGround::homogeneous(
                HalfSpace::new(s_wave_m_s, 2.0 * s_wave_m_s, 1800.0, 0.025).unwrap(),
            ),
            ..nominal.clone()
        };
        group.bench_function(BenchmarkId::new("tm_l_soil_m_s", s_wave_m_s), |b| {
            b.iter(|| site.predict(&bands, &DISTANCES_M, BandAveraging::Centre, &disc, 1, None))
        });
        group.bench_function(
            BenchmarkId::new("rail_receptance_soil_m_s", s_wave_m_s),
            |b| {
                b.iter(|| site.rail_receptance_table(&bands, BandAveraging::Centre, &disc, 1, None))
            },
        );
    }
    group.finish();
}

criterion_group!(
    benches,
    spectrum,
    coupling,
    growth,
    rail_receptance,
    new_site,
    cost_growth
);
criterion_main!(benches);
