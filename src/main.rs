fn main() {
    let p = tvi_service::domain::profile::nominal_v1();
    println!("{:?}", p.computation_time);
    for b in &p.bands { println!("{} {:.3} {:?} {:?}", b.band, b.line_transfer_mobility_db, b.vibration_weighting_db, b.noise_weighting_db); }
}
