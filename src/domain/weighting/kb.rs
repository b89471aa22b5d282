//! The KB weighting of DIN 4150-2 and DIN 45669-1: vibration velocity high-passed at 5.6 Hz.

/// Corner frequency of the KB weighting, Hz (DIN 45669-1:2010, the KB filter 1/(1 − j·f0/f), as
/// transcribed in jmrplens/phonometry `vibration_meter.py` @1cc8e6c3).
pub const KB_CORNER_HZ: f64 = 5.6;

/// |H_KB(f)| in dB: −10·lg(1 + (f0/f)²).
pub fn kb_db(frequency_hz: f64) -> f64 {
    -10.0 * (1.0 + (KB_CORNER_HZ / frequency_hz).powi(2)).log10()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kb_is_minus_three_db_at_its_corner_and_flat_far_above() {
        assert!((kb_db(KB_CORNER_HZ) + 10.0 * 2f64.log10()).abs() < 1e-12);
        assert!(kb_db(80.0).abs() < 0.022);
        // One decade below the corner: a first-order high-pass falls by about 20 dB.
        assert!((kb_db(0.56) + 20.04).abs() < 0.01);
    }
}
