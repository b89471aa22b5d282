//! Prints the table of docs/ground-model.md §F: TM_L at 16 m for the paper's site variations
//! (S1 reference, S2 soft pads, S3 slab track, S4 soft soil, S5 stiff soil, 12 m and 32 m), in dB
//! re 1 (m/s)/(N/m^0.5), energy means over five frequencies per band.
//! Run: `cargo run --release --example site_trends`.

use tvi_service::domain::bands::Band;
use tvi_service::domain::ground::{HalfSpace, LayeredGround};
use tvi_service::domain::track::{BallastedTrack, SOFT_RAILPAD_STIFFNESS_N_M, SlabTrack, Track};
use tvi_service::domain::track_ground::{BandAveraging, Discretisation, Site, StripCoupling};

fn on(track: Track, soil: HalfSpace) -> Site {
    Site {
        track,
        ground: LayeredGround::homogeneous(soil),
        coupling: StripCoupling::Average,
    }
}

fn main() {
    let bands: Vec<Band> = [2.0, 4.0, 8.0, 16.0, 31.5, 63.0, 125.0, 250.0]
        .iter()
        .map(|&f| Band::from_frequency(f).unwrap())
        .collect();
    let medium = HalfSpace::medium_soil();
    let soft = HalfSpace::new(100.0, 200.0, 1800.0, 0.025).unwrap();
    let stiff = HalfSpace::new(400.0, 800.0, 1800.0, 0.025).unwrap();
    let ballasted = Track::Ballasted(BallastedTrack::table2());
    let mut pads = BallastedTrack::table2();
    pads.railpad_stiffness_n_m = SOFT_RAILPAD_STIFFNESS_N_M;
    let cases = [
        (
            "S0 no track (profile v1's case)",
            on(Track::None, medium),
            16.0,
        ),
        (
            "S1 ballasted, medium soil (nominal v2)",
            on(ballasted, medium),
            16.0,
        ),
        (
            "S2 rail pads 40 MN/m",
            on(Track::Ballasted(pads), medium),
            16.0,
        ),
        (
            "S3 slab track",
            on(Track::Slab(SlabTrack::table2()), medium),
            16.0,
        ),
        ("S4 soft soil 100/200 m/s", on(ballasted, soft), 16.0),
        ("S5 stiff soil 400/800 m/s", on(ballasted, stiff), 16.0),
        ("S1 at 12 m", on(ballasted, medium), 12.0),
        ("S1 at 32 m", on(ballasted, medium), 32.0),
    ];
    let header: Vec<String> = bands
        .iter()
        .map(|b| format!("{} Hz", b.nominal_hz()))
        .collect();
    println!("| site | {} |", header.join(" | "));
    println!("|---|{}|", vec!["---:"; bands.len()].join("|"));
    for (name, site, distance) in cases {
        let prediction = site
            .predict(
                &bands,
                &[distance],
                BandAveraging::default(),
                &Discretisation::default(),
                2,
                None,
            )
            .expect("no deadline");
        let row: Vec<String> = prediction
            .band_levels
            .iter()
            .map(|(_, l)| format!("{:.1}", l[0]))
            .collect();
        println!("| {name} | {} |", row.join(" | "));
    }
}
