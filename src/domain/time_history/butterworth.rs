//! Digital Butterworth band-pass filters as second-order sections.
//!
//! The design is the classical one (and the one `scipy.signal.butter(N, [f1, f2], "bandpass",
//! output="sos", fs=fs)` makes): the analog low-pass prototype of order N (poles on the unit
//! circle), the low-pass to band-pass transformation about the pre-warped edges
//! Ω = 2 f_s tan(π f / f_s), and the bilinear transform. A band-pass of order N has 2N poles, so
//! N sections; each section carries one zero at z = 1 and one at z = −1 (the images of the N
//! zeros at s = 0 and the N at infinity), and is scaled to unit gain at the image of the analog
//! centre frequency √(Ω₁Ω₂), where the analog filter's gain is exactly 1.

use num_complex::Complex64;

/// Order of each band's Butterworth band-pass: `scipy.signal.butter(6, …, "bandpass")`, 12 poles.
pub const BUTTERWORTH_ORDER: usize = 6;

/// One second-order band-pass section H(z) = g·(1 − z⁻²) / (1 + a1 z⁻¹ + a2 z⁻²): a
/// conjugate pole pair with one zero at z = 1 and one at z = −1, as every section of a digital
/// Butterworth band-pass has. It runs in the transposed direct form II in f64, which keeps the
/// low bands of a fast record exact (f32 loses 0.2 dB at 1 Hz and 4096 Hz).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BandpassSection {
    pub gain: f64,
    pub a1: f64,
    pub a2: f64,
}

impl BandpassSection {
    /// The complex response at `frequency_hz` for the sampling rate `rate_hz`.
    pub fn response(&self, frequency_hz: f64, rate_hz: f64) -> Complex64 {
        let z_inv =
            Complex64::from_polar(1.0, -2.0 * std::f64::consts::PI * frequency_hz / rate_hz);
        let z_inv2 = z_inv * z_inv;
        self.gain * (1.0 - z_inv2) / (1.0 + self.a1 * z_inv + self.a2 * z_inv2)
    }
}

/// The power gain |H(f)|² of a chain of sections.
pub fn power_gain(sections: &[BandpassSection], frequency_hz: f64, rate_hz: f64) -> f64 {
    sections
        .iter()
        .map(|s| s.response(frequency_hz, rate_hz).norm_sqr())
        .product()
}

/// The order-`order` Butterworth band-pass from `lower_hz` to `upper_hz` (its −3 dB edges) at
/// `rate_hz`, as `order` sections. Needs 0 < lower < upper < rate/2.
pub fn bandpass(order: usize, lower_hz: f64, upper_hz: f64, rate_hz: f64) -> Vec<BandpassSection> {
    assert!(order > 0 && 0.0 < lower_hz && lower_hz < upper_hz && upper_hz < rate_hz / 2.0);
    let pi = std::f64::consts::PI;
    let two_fs = 2.0 * rate_hz;
    let warp = |f: f64| two_fs * (pi * f / rate_hz).tan();
    let (w1, w2) = (warp(lower_hz), warp(upper_hz));
    let centre = (w1 * w2).sqrt();
    let bandwidth = w2 - w1;
    // The digital frequency whose pre-warped image is the analog centre: unit gain there.
    let centre_hz = rate_hz / pi * (centre / two_fs).atan();
    let n = order as f64;
    let mut sections = Vec::with_capacity(order);
    // Prototype poles, k = 0…N−1: exp(iπ(2k + N + 1)/(2N)), all in the left half plane. Each
    // maps to the two band-pass poles h ± √(h² − Ω0²), h = p·B/2.
    for k in 0..order {
        let angle = pi * (2.0 * k as f64 + n + 1.0) / (2.0 * n);
        let prototype = Complex64::from_polar(1.0, angle);
        let half = prototype * (bandwidth / 2.0);
        let root = (half * half - centre * centre).sqrt();
        for analog in [half + root, half - root] {
            // The 2N poles come in conjugate pairs: take each pair once, by its member in the
            // upper half plane (none is real for a band narrower than twice its centre).
            if analog.im <= 0.0 {
                continue;
            }
            let pole = (two_fs + analog) / (two_fs - analog);
            let mut section = BandpassSection {
                gain: 1.0,
                a1: -2.0 * pole.re,
                a2: pole.norm_sqr(),
            };
            section.gain = 1.0 / section.response(centre_hz, rate_hz).norm();
            sections.push(section);
        }
    }
    assert_eq!(sections.len(), order, "one section per conjugate pole pair");
    sections
}

#[cfg(test)]
mod tests {
    use super::*;

    fn db(power: f64) -> f64 {
        10.0 * power.log10()
    }

    /// A Butterworth band-pass is −3.01 dB at both design edges (the pre-warp makes them exact)
    /// and 0 dB at the centre image, and falls as 20·N dB per decade of the prototype variable.
    #[test]
    fn a_butterworth_bandpass_has_its_edges_at_minus_three_db() {
        for (rate, lower, upper) in [
            (4096.0, 0.891, 1.122),
            (4096.0, 281.8, 354.8),
            (1024.0, 89.1, 112.2),
        ] {
            let sections = bandpass(6, lower, upper, rate);
            assert_eq!(sections.len(), 6);
            for edge in [lower, upper] {
                let gain = db(power_gain(&sections, edge, rate));
                assert!((gain + 3.0103).abs() < 1e-6, "{edge} Hz at {rate}: {gain}");
            }
            let pi = std::f64::consts::PI;
            let warp = |f: f64| 2.0 * rate * (pi * f / rate).tan();
            let centre = rate / pi * ((warp(lower) * warp(upper)).sqrt() / (2.0 * rate)).atan();
            assert!(db(power_gain(&sections, centre, rate)).abs() < 1e-9);
            // Prototype variable |Ω² − Ω0²|/(Ω·B) = 10 at 6 sections: 10·lg(1 + 10^12) = 120 dB.
            let (w1, w2) = (warp(lower), warp(upper));
            let w0 = (w1 * w2).sqrt();
            let b = w2 - w1;
            // Solve Ω² − 10·B·Ω − Ω0² = 0 for the upper frequency of prototype variable 10.
            let w = (10.0 * b + ((10.0 * b).powi(2) + 4.0 * w0 * w0).sqrt()) / 2.0;
            let f = rate / pi * (w / (2.0 * rate)).atan();
            let expected = -db(1.0 + 1e12);
            assert!((db(power_gain(&sections, f, rate)) - expected).abs() < 1e-6);
        }
    }

    /// The poles lie inside the unit circle: every section is stable.
    #[test]
    fn every_section_is_stable() {
        for band in crate::domain::bands::Band::all() {
            let sections = bandpass(6, band.lower_edge_hz(), band.upper_edge_hz(), 4096.0);
            for s in sections {
                assert!(s.a2 < 1.0 && s.a1.abs() < 1.0 + s.a2, "{s:?}");
            }
        }
    }
}
