//! Exact unit factors. Conversions between level references are derived from these in code rather
//! than typed as rounded sums (method §2).

/// One pound-force in newtons (exact by definition: 0.45359237 kg × 9.80665 m/s²).
pub const NEWTONS_PER_POUND_FORCE: f64 = 4.448_221_615_260_5;
/// Standard gravity, m/s² (exact by definition: 3rd CGPM, 1901; ISO 80000-3:2019 with
/// acceleration): static loads from masses, and signals given in g.
pub const STANDARD_GRAVITY_M_S2: f64 = 9.806_65;
/// One inch in metres (exact by definition).
pub const METRES_PER_INCH: f64 = 0.0254;
/// One micro-inch per second in metres per second.
pub const METRES_PER_SECOND_PER_MICROINCH_PER_SECOND: f64 = METRES_PER_INCH * 1e-6;

/// Amplitude ratio to level: 20·lg(ratio) dB.
pub fn amplitude_ratio_db(ratio: f64) -> f64 {
    20.0 * ratio.log10()
}
