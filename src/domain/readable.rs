//! Numbers as error messages quote them: shortest round-trip digits, with an exponent for large
//! and small magnitudes. Rust's `{}` writes every digit of a float's integer part and every
//! leading zero of a small one: a level of `1e308` came back as a 309-digit number.

use std::fmt;

/// A number written for a person: `12.5`, `0.001`, `1e308`, `1.5e-7`; `NaN`, `inf` as they are.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Readable(pub f64);

/// Magnitudes from here up are written with an exponent.
const LARGE: f64 = 1e15;
/// Magnitudes below this (but not 0) are written with an exponent.
const SMALL: f64 = 1e-4;

impl fmt::Display for Readable {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        let magnitude = self.0.abs();
        if magnitude.is_finite() && magnitude != 0.0 && !(SMALL..LARGE).contains(&magnitude) {
            write!(formatter, "{:e}", self.0)
        } else {
            write!(formatter, "{}", self.0)
        }
    }
}

/// [`Readable`] of a field, for `thiserror` messages (`readable(.value)`).
pub fn readable(value: &f64) -> Readable {
    Readable(*value)
}

#[cfg(test)]
mod tests {
    use super::Readable;

    #[test]
    fn large_and_small_magnitudes_get_an_exponent_and_round_trip() {
        let text = |x: f64| Readable(x).to_string();
        assert_eq!(text(1e308), "1e308");
        assert_eq!(text(-f64::MAX), "-1.7976931348623157e308");
        assert_eq!(text(1e-300), "1e-300");
        assert_eq!(text(1.5e-7), "1.5e-7");
        assert_eq!(text(12.5), "12.5");
        assert_eq!(text(-3.0), "-3");
        assert_eq!(text(0.001), "0.001");
        assert_eq!(text(0.0), "0");
        assert_eq!(text(123456789012345.0), "123456789012345");
        assert_eq!(text(f64::NAN), "NaN");
        assert_eq!(text(f64::NEG_INFINITY), "-inf");
        for x in [1e308, 3.3e-12, 2.0f64.powi(60), 0.1 + 0.2] {
            assert_eq!(text(x).parse::<f64>().unwrap(), x);
        }
    }
}
