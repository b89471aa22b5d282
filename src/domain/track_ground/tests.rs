//! Verification of the track–ground model (docs/ground-model.md §F).

use super::*;
use crate::domain::ground::{
    HalfSpace, LambDiscretisation, Layer, LineLength, SurfaceGreen, line_transfer_mobility,
};
use crate::domain::quadrature::integrate_adaptive;
use crate::domain::track::{BallastedTrack, SlabTrack, winkler_beam_receptance};

fn db(x: f64) -> f64 {
    20.0 * x.log10()
}

fn medium_site(track: Track) -> Site {
    Site {
        track,
        ground: LayeredGround::homogeneous(HalfSpace::medium_soil()),
        coupling: StripCoupling::Average,
    }
}

/// Third-octave centres from 1 to 250 Hz, every other band (the test's cost).
fn probe_frequencies() -> Vec<f64> {
    Band::all()
        .filter(|b| b.centre_hz() <= 260.0)
        .step_by(2)
        .map(Band::centre_hz)
        .collect()
}

#[test]
fn bare_ground_agrees_with_the_lamb_problem_of_profile_v1() {
    // Two independent methods: a Hankel integral over point loads plus an incoherent line
    // (profile v1) and the 2.5-D wavenumber model with Parseval's theorem.
    let site = medium_site(Track::None);
    let disc = Discretisation::default();
    for f in probe_frequencies() {
        let green = SurfaceGreen::new(&HalfSpace::medium_soil(), f, LambDiscretisation::default());
        let v1 = db(line_transfer_mobility(&green, 16.0, LineLength::Infinite));
        let v2 = db(site.respond(f, &[16.0], &disc).line_transfer_mobility[0]);
        assert!(
            (v1 - v2).abs() < 0.03,
            "{f} Hz: Lamb {v1:.3} dB, 2.5-D {v2:.3} dB"
        );
    }
}

#[test]
fn layers_of_the_half_space_material_reproduce_the_half_space() {
    let soil = HalfSpace::medium_soil();
    let layers = [1.0, 2.0, 5.0]
        .map(|thickness_m| Layer { thickness_m, soil })
        .to_vec();
    let track = Track::Ballasted(BallastedTrack::table2());
    let layered = Site {
        track,
        ground: LayeredGround::new(layers, soil).unwrap(),
        coupling: StripCoupling::Average,
    };
    let homogeneous = medium_site(track);
    let disc = Discretisation::default();
    for f in [2.0, 16.0, 63.0, 200.0] {
        let a = layered.respond(f, &[8.0, 32.0], &disc);
        let b = homogeneous.respond(f, &[8.0, 32.0], &disc);
        for d in 0..2 {
            let diff = db(a.line_transfer_mobility[d]) - db(b.line_transfer_mobility[d]);
            assert!(diff.abs() < 0.02, "{f} Hz receiver {d}: {diff:.4} dB");
        }
    }
}

#[test]
fn defaults_are_converged_against_a_refined_discretisation() {
    let disc = Discretisation::default();
    let fine = disc.refined();
    for track in [
        Track::None,
        Track::Ballasted(BallastedTrack::table2()),
        Track::Slab(SlabTrack::table2()),
    ] {
        let site = medium_site(track);
        for f in [1.0, 5.0, 25.0, 100.0, 250.0] {
            let a = site.respond(f, &[8.0, 32.0], &disc);
            let b = site.respond(f, &[8.0, 32.0], &fine);
            assert!(a.converged && b.converged);
            for d in 0..2 {
                let diff = db(a.line_transfer_mobility[d]) - db(b.line_transfer_mobility[d]);
                assert!(
                    diff.abs() < 0.05,
                    "{track:?} {f} Hz receiver {d}: {diff:.4} dB"
                );
            }
            if let (Some(x), Some(y)) = (a.rail_receptance_m_per_n, b.rail_receptance_m_per_n) {
                assert!((x - y).norm() < 1e-3 * y.norm(), "{f} Hz: {x} vs {y}");
            }
        }
    }
}

/// The rail receptance of a track on a rigid foundation by the model's own along-track
/// integration (track equations with zero ground compliance).
fn rigid_receptance(track: Track, f: f64) -> Complex64 {
    let omega = 2.0 * std::f64::consts::PI * f;
    let disc = Discretisation::default();
    let reach = disc.rail_reach * track.rail_wavenumber_rad_m(omega);
    let result = integrate_adaptive(
        |k, out| {
            let w = track
                .respond(k, omega, Complex64::ZERO)
                .rail_displacement
                .unwrap();
            out[0] = w.re / std::f64::consts::PI;
            out[1] = w.im / std::f64::consts::PI;
        },
        2,
        &[0.0, reach / 8.0, reach / 4.0, reach],
        1e-9,
        &[0.0, 0.0],
        2000,
    );
    let rail = track.rail().unwrap();
    let ei = 2.0 * rail.bending_stiffness_n_m2 * Complex64::new(1.0, rail.loss_factor);
    Complex64::new(result.values[0], result.values[1])
        + 1.0 / (3.0 * ei * reach.powi(3)) / std::f64::consts::PI
}

#[test]
fn on_a_rigid_foundation_the_track_is_a_winkler_beam_with_its_resonance() {
    let slab = SlabTrack::table2();
    let ballasted = BallastedTrack::table2();
    let rail = slab.rail;
    let ei = 2.0 * rail.bending_stiffness_n_m2 * Complex64::new(1.0, rail.loss_factor);
    let mass = 2.0 * rail.mass_kg_m;
    // Slab on rigid ground: the rail on its fasteners. Ballasted: the rail on pads in series with
    // the sleeper mass and the ballast column on a rigid base.
    let fastener = 2.0 * slab.fastener_stiffness_n_m / slab.fastener_spacing_m
        * Complex64::new(1.0, slab.fastener_loss_factor);
    let ballasted_foundation = |omega: f64| {
        let pad = 2.0 * ballasted.railpad_stiffness_n_m / ballasted.sleeper_spacing_m
            * Complex64::new(1.0, ballasted.railpad_loss_factor);
        let ballast = ballasted.ballast_stiffness_n_m / ballasted.sleeper_spacing_m
            * Complex64::new(1.0, ballasted.ballast_loss_factor);
        let sleeper = pad + ballast
            - (ballasted.sleeper_mass_kg / ballasted.sleeper_spacing_m
                + ballasted.ballast_mass_kg_m / 3.0)
                * omega
                * omega;
        pad - pad * pad / sleeper
    };
    let mut peak = (0.0, 0.0);
    for i in 0..60 {
        let f = 100.0 * 1.02f64.powi(i);
        let omega = 2.0 * std::f64::consts::PI * f;
        let numeric = rigid_receptance(Track::Slab(slab), f);
        let analytic = winkler_beam_receptance(ei, mass, fastener, omega);
        assert!(
            (numeric - analytic).norm() < 1e-6 * analytic.norm(),
            "slab {f} Hz"
        );
        if numeric.norm() > peak.1 {
            peak = (f, numeric.norm());
        }
        let numeric = rigid_receptance(Track::Ballasted(ballasted), f / 4.0);
        let analytic =
            winkler_beam_receptance(ei, mass, ballasted_foundation(omega / 4.0), omega / 4.0);
        assert!(
            (numeric - analytic).norm() < 1e-6 * analytic.norm(),
            "ballasted {f} Hz"
        );
    }
    // The receptance of a beam on a Winkler foundation peaks at the cut-on frequency
    // √(s/m)/2π (the rail bouncing on its fasteners): 291 Hz here.
    let cut_on = (2.0 * slab.fastener_stiffness_n_m / slab.fastener_spacing_m / mass).sqrt()
        / (2.0 * std::f64::consts::PI);
    assert!(
        (peak.0 / cut_on - 1.0).abs() < 0.03,
        "peak {} Hz, cut-on {cut_on} Hz",
        peak.0
    );
}

#[test]
fn static_deflection_on_the_soil_matches_a_direct_static_calculation() {
    // Quasi-static: the rails as one beam on pads, ballast and the static ground stiffness of a
    // uniformly loaded strip, 1/G(k) with G(k) = (1/π)∫(1 − ν)/(G*√(k² + k_y²))·sinc²(k_y b/2)dk_y
    // (Boussinesq's kernel), evaluated by plain quadrature: no waves, no tables, no Bessel K.
    let soil = HalfSpace::medium_soil();
    let track = BallastedTrack::table2();
    let b = track.ballast_bottom_width_m;
    let shear = soil.complex_shear_modulus_pa();
    let nu = soil.poisson_ratio();
    let strip_compliance = |k: f64| {
        let mut rule = crate::domain::quadrature::Rule::default();
        rule.add_interval(0.0, 400.0, 0.05);
        let re: f64 = rule.integrate(|ky| {
            let s = if ky == 0.0 {
                1.0
            } else {
                (0.5 * ky * b).sin() / (0.5 * ky * b)
            };
            s * s / (k * k + ky * ky).sqrt()
        });
        (1.0 - nu) * re / (std::f64::consts::PI * shear)
    };
    let pad = 2.0 * track.railpad_stiffness_n_m / track.sleeper_spacing_m
        * Complex64::new(1.0, track.railpad_loss_factor);
    let ballast = track.ballast_stiffness_n_m / track.sleeper_spacing_m
        * Complex64::new(1.0, track.ballast_loss_factor);
    let ei = 2.0 * track.rail.bending_stiffness_n_m2 * Complex64::new(1.0, track.rail.loss_factor);
    let mut rule = crate::domain::quadrature::Rule::default();
    rule.add_interval(0.0, 1e-3, 1e-4);
    rule.add_interval(1e-3, 0.1, 0.005);
    rule.add_interval(0.1, 20.0, 0.1);
    let integrand = |k: f64| {
        let support = 1.0 / (1.0 / pad + 1.0 / ballast + strip_compliance(k));
        1.0 / (ei * k.powi(4) + support) / std::f64::consts::PI
    };
    let re = rule.integrate(|k| integrand(k).re);
    let im = rule.integrate(|k| integrand(k).im);
    let direct = Complex64::new(re, im);

    let model = medium_site(Track::Ballasted(track))
        .respond(0.05, &[16.0], &Discretisation::default())
        .rail_receptance_m_per_n
        .unwrap();
    assert!(
        (model - direct).norm() < 0.005 * direct.norm(),
        "model {model}, direct {direct}"
    );
}

#[test]
fn an_energy_band_value_is_the_mean_square_over_the_band_and_centre_is_one_frequency() {
    let band = Band::from_frequency(31.5).unwrap();
    let averaging = BandAveraging::Energy {
        frequencies_per_band: 3,
    };
    let freqs = averaging.frequencies_hz(band);
    let width = band.upper_edge_hz() - band.lower_edge_hz();
    for (i, f) in freqs.iter().enumerate() {
        let expected = band.lower_edge_hz() + width * (i as f64 + 0.5) / 3.0;
        assert!((f - expected).abs() < 1e-12);
    }
    assert_eq!(
        BandAveraging::Centre.frequencies_hz(band),
        vec![band.centre_hz()]
    );
    // The band value is 10·lg of the mean of |TM_L|² at those frequencies.
    let site = medium_site(Track::Ballasted(BallastedTrack::table2()));
    let disc = Discretisation::default();
    let prediction = site
        .predict(&[band], &[16.0], averaging, &disc, 1, None)
        .unwrap();
    let mean_square = freqs
        .iter()
        .map(|&f| site.respond(f, &[16.0], &disc).line_transfer_mobility[0].powi(2))
        .sum::<f64>()
        / 3.0;
    assert_eq!(prediction.responses.len(), 3);
    assert!((prediction.band_levels[0].1[0] - 10.0 * mean_square.log10()).abs() < 1e-9);
}

/// TM_L in dB at 16 m (unless given) at band centres, for the paper's site variations.
fn centre_levels(site: &Site, bands_hz: &[f64], distance_m: f64) -> Vec<f64> {
    let bands: Vec<Band> = bands_hz
        .iter()
        .map(|&f| Band::from_frequency(f).unwrap())
        .collect();
    site.predict(
        &bands,
        &[distance_m],
        BandAveraging::Centre,
        &Discretisation::default(),
        2,
        None,
    )
    .unwrap()
    .band_levels
    .iter()
    .map(|(_, l)| l[0])
    .collect()
}

#[test]
fn the_papers_site_trends_hold() {
    let bands = [2.0, 5.0, 10.0, 20.0, 40.0, 50.0, 63.0, 100.0, 160.0];
    let reference = medium_site(Track::Ballasted(BallastedTrack::table2()));
    let s1 = centre_levels(&reference, &bands, 16.0);

    // S2: softer rail pads change nothing below 30 Hz and lower TM_L at 40–63 Hz. (Above 80 Hz
    // this model finds them raising TM_L by up to 3.5 dB around the resonance of the rails on
    // the soft pads; docs/ground-model.md §F.)
    let mut soft_pads = BallastedTrack::table2();
    soft_pads.railpad_stiffness_n_m = crate::domain::track::SOFT_RAILPAD_STIFFNESS_N_M;
    let s2 = centre_levels(&medium_site(Track::Ballasted(soft_pads)), &bands, 16.0);
    for (i, &f) in bands.iter().enumerate() {
        if (40.0..=63.0).contains(&f) {
            assert!(
                s2[i] < s1[i] - 0.25,
                "soft pads at {f} Hz: {} vs {}",
                s2[i],
                s1[i]
            );
        } else if f <= 20.0 {
            assert!((s2[i] - s1[i]).abs() < 0.1, "soft pads at {f} Hz");
        }
    }

    // S3: slab and ballasted track differ mainly above 30 Hz.
    let s3 = centre_levels(&medium_site(Track::Slab(SlabTrack::table2())), &bands, 16.0);
    let below = bands
        .iter()
        .zip(s3.iter().zip(&s1))
        .filter(|(f, _)| **f < 30.0);
    let above = bands
        .iter()
        .zip(s3.iter().zip(&s1))
        .filter(|(f, _)| **f > 30.0);
    let worst_below = below.map(|(_, (a, b))| (a - b).abs()).fold(0.0, f64::max);
    let worst_above = above.map(|(_, (a, b))| (a - b).abs()).fold(0.0, f64::max);
    assert!(
        worst_below < 1.0 && worst_above > 2.0,
        "{worst_below} below, {worst_above} above"
    );

    // S4: a softer soil raises TM_L at low frequencies.
    let soft_soil = Site {
        ground: LayeredGround::homogeneous(HalfSpace::new(100.0, 200.0, 1800.0, 0.025).unwrap()),
        ..reference.clone()
    };
    let s4 = centre_levels(&soft_soil, &bands, 16.0);
    for i in 0..3 {
        assert!(s4[i] > s1[i] + 3.0, "soft soil at {} Hz", bands[i]);
    }

    // TM_L falls with distance: 12, 16, 32 m.
    let s6 = centre_levels(&reference, &bands, 12.0);
    let far = centre_levels(&reference, &bands, 32.0);
    for i in 0..bands.len() {
        assert!(
            s6[i] > s1[i] && s1[i] > far[i],
            "distance at {} Hz",
            bands[i]
        );
    }
}

/// The cost estimate against the figures of BENCHMARKS.md (criterion medians, one thread, 1–250 Hz
/// band centres at 8, 16 and 32 m): within a factor of two, which is all a refusal threshold needs.
#[test]
fn estimate_is_calibrated_on_the_benchmarks() {
    let bands = crate::domain::profile::profile_bands();
    let distances = [8.0, 16.0, 32.0];
    let disc = Discretisation::default();
    let half_space = medium_site(Track::Ballasted(BallastedTrack::table2()));
    let layered = Site {
        ground: LayeredGround::new(
            [
                HalfSpace::new(150.0, 300.0, 1800.0, 0.03).unwrap(),
                HalfSpace::medium_soil(),
                HalfSpace::new(300.0, 600.0, 2000.0, 0.02).unwrap(),
            ]
            .map(|soil| Layer {
                thickness_m: 2.0,
                soil,
            })
            .to_vec(),
            HalfSpace::new(400.0, 800.0, 2100.0, 0.02).unwrap(),
        )
        .unwrap(),
        ..half_space.clone()
    };
    // `cargo bench --bench track_ground -- tm_l_1_to_250_hz_3_distances`, 1 thread, 2026-12-24
    // after the third round of speed-ups (medians 77.6 and 503 ms), when the estimate was
    // recalibrated on six kinds of site (`cargo bench --bench cost_estimate`).
    for (site, measured_seconds) in [(half_space, 0.0776), (layered, 0.503)] {
        let estimate = site.estimated_seconds(&bands, &distances, BandAveraging::Centre, &disc);
        assert!(
            estimate > 0.5 * measured_seconds && estimate < 2.0 * measured_seconds,
            "estimate {estimate} s, benchmark {measured_seconds} s"
        );
    }
}

#[test]
fn a_passed_deadline_stops_the_computation() {
    let site = medium_site(Track::Ballasted(BallastedTrack::table2()));
    let bands = crate::domain::profile::profile_bands();
    let past = Instant::now();
    let result = site.predict(
        &bands,
        &[16.0],
        BandAveraging::Centre,
        &Discretisation::default(),
        2,
        Some(past),
    );
    assert_eq!(result.unwrap_err(), DeadlinePassed);
}

#[test]
fn a_contrasting_layered_ground_is_converged_too_even_beside_and_under_the_strip() {
    // A soft, lightly damped layer over a six-times stiffer half-space (the largest contrast the
    // API accepts), receivers under the ballast (1 m), at its edge (2.5 m) and beyond (20 m).
    let soft = HalfSpace::new(60.0, 150.0, 1700.0, 0.01).unwrap();
    let rock = HalfSpace::new(360.0, 900.0, 2200.0, 0.02).unwrap();
    let site = Site {
        track: Track::Ballasted(BallastedTrack::table2()),
        ground: LayeredGround::new(
            vec![Layer {
                thickness_m: 4.0,
                soil: soft,
            }],
            rock,
        )
        .unwrap(),
        coupling: StripCoupling::Centre,
    };
    let disc = Discretisation::default();
    for f in [2.0, 30.0, 120.0] {
        let a = site.respond(f, &[1.0, 2.5, 20.0], &disc);
        let b = site.respond(f, &[1.0, 2.5, 20.0], &disc.refined());
        for d in 0..3 {
            let diff = db(a.line_transfer_mobility[d]) - db(b.line_transfer_mobility[d]);
            assert!(diff.abs() < 0.05, "{f} Hz receiver {d}: {diff:.4} dB");
        }
    }
}

#[test]
fn a_receiver_on_the_other_side_sees_the_same() {
    let site = medium_site(Track::Ballasted(BallastedTrack::table2()));
    let disc = Discretisation::default();
    let r = site.respond(20.0, &[-16.0, 16.0], &disc);
    assert_eq!(r.line_transfer_mobility[0], r.line_transfer_mobility[1]);
}

#[test]
fn a_passed_deadline_stops_a_frequency_inside_its_along_track_integral() {
    // A far receiver on the medium soil needs thousands of evaluations at 200 Hz: the integral
    // looks at the clock between bisections, so a computation past its deadline ends there
    // rather than at the next frequency (hardening review, finding 5).
    let site = medium_site(Track::Ballasted(BallastedTrack::table2()));
    let disc = Discretisation::default();
    let passed = Some(Instant::now() - Duration::from_secs(1));
    assert!(site.respond_until(200.0, &[98.0], &disc, passed).is_none());
    let done = site.respond_until(200.0, &[98.0], &disc, None).unwrap();
    assert!(
        done.integrand_evaluations > 1000,
        "{}",
        done.integrand_evaluations
    );
}

#[test]
fn the_cost_estimate_grows_where_far_receivers_need_more_evaluations() {
    // Measured (examples/cost_estimate.rs): 232 evaluations per frequency at 16 m, 1412 at 98 m
    // on the medium soil; the estimate follows (it multiplied only the grid sizes before).
    let site = medium_site(Track::Ballasted(BallastedTrack::table2()));
    let bands = crate::domain::profile::profile_bands();
    let disc = Discretisation::default();
    let averaging = BandAveraging::Energy {
        frequencies_per_band: 2,
    };
    let near = site.estimated_seconds(&bands, &[16.0], averaging, &disc);
    let far = site.estimated_seconds(&bands, &[98.0], averaging, &disc);
    assert!(far > 4.0 * near, "{far} vs {near}");
}

/// Far from the load on a soft, damped soil the level is exponentially small, and
/// the cross-track remainder cut off sharply at its largest wavenumber left a floor near −210 dB
/// (−207.35 dB answered at 250 Hz). Bare soft soil (100/200 m/s, 1800 kg/m³, damping 0.025) at
/// 32 m: an independent calculation in the wavenumber and the spatial domain (agreeing to
/// 0.001 dB) gives −213.17 dB at 250 Hz and −191.30 dB at 200 Hz (the reported figures;
/// −191.30 is this model's own refined value, which the reported 0.04 dB bounds).
#[test]
fn exponentially_small_far_field_levels_are_computed_to_a_tenth_of_a_decibel() {
    let soft = HalfSpace::new(100.0, 200.0, 1800.0, 0.025).unwrap();
    let site = Site {
        track: Track::None,
        ground: LayeredGround::homogeneous(soft),
        coupling: StripCoupling::Average,
    };
    let disc = Discretisation::default();
    for (f, reference) in [(10f64.powf(2.4), -213.17), (10f64.powf(2.3), -191.30)] {
        let level = db(site.respond(f, &[32.0], &disc).line_transfer_mobility[0]);
        assert!(
            (level - reference).abs() < 0.1,
            "{f:.1} Hz: {level:.3} dB, reference {reference} dB"
        );
    }
}

#[test]
fn the_new_couplings_are_converged_against_a_refined_discretisation() {
    // The rigid strip's stress basis (more functions, sooner) and both couplings' integrals, on
    // the nominal track and soil, with receivers under the ballast (1 m), at the rigid strip's
    // edge (1.8 m) and beyond.
    let disc = Discretisation::default();
    let fine = disc.refined();
    for coupling in [StripCoupling::RigidStrip, StripCoupling::BallastSpread] {
        let site = Site {
            coupling,
            ..medium_site(Track::Ballasted(BallastedTrack::table2()))
        };
        for f in [2.0, 25.0, 100.0, 250.0] {
            let a = site.respond(f, &[1.0, 1.8, 8.0, 32.0], &disc);
            let b = site.respond(f, &[1.0, 1.8, 8.0, 32.0], &fine);
            for d in 0..4 {
                let diff = db(a.line_transfer_mobility[d]) - db(b.line_transfer_mobility[d]);
                assert!(
                    diff.abs() < 0.05,
                    "{coupling:?} {f} Hz receiver {d}: {diff:.4} dB"
                );
            }
            let (x, y) = (
                a.rail_receptance_m_per_n.unwrap(),
                b.rail_receptance_m_per_n.unwrap(),
            );
            assert!((x - y).norm() < 1e-3 * y.norm(), "{f} Hz: {x} vs {y}");
        }
    }
}

#[test]
fn under_a_rigid_strip_the_ground_moves_with_it() {
    // Receivers under the strip (0, 0.9 and 1.7 m of a 1.8 m half-width) move as the strip does
    // (the Galerkin solution holds the rigid condition on average, so to within a few per cent),
    // while under a uniform stress the displacement falls towards the edge.
    let site = Site {
        coupling: StripCoupling::RigidStrip,
        ground: LayeredGround::homogeneous(HalfSpace::medium_soil()),
        track: Track::Slab(SlabTrack {
            slab_width_m: 3.6,
            ..SlabTrack::table2()
        }),
    };
    let omega = 2.0 * std::f64::consts::PI * 10.0;
    let cross = CrossTrack::new(
        &site.ground,
        omega,
        site.interface(),
        &[0.0, 0.9, 1.7],
        5.0,
        &Discretisation::default(),
    );
    for k_x in [0.0, 0.5, 1.5] {
        let mut under = [Complex64::ZERO; 3];
        let strip = cross.evaluate(k_x, &mut under);
        for (u, y) in under.iter().zip([0.0, 0.9, 1.7]) {
            assert!(
                (u - strip).norm() < 0.03 * strip.norm(),
                "k_x {k_x}, {y} m: {u} vs the strip's {strip}"
            );
        }
    }
}
