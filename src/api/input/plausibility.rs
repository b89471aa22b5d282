//! The plausibility check of a spectrum at its pointer: refused or noted, as the request's
//! `plausibility` ([`Plausibility`]) says, against the ranges of [`crate::domain::plausibility`].

use crate::domain::bands::Band;
use crate::domain::plausibility::{Implausible, Plausible, check};
use crate::domain::spectrum::BandSpectrum;

use crate::api::input::parser::{Parser, Plausibility};
use crate::api::input::spectrum::Spectrum;
use crate::api::input::warning::Warning;

/// The warning code of a spectrum computed despite its implausibility.
pub(crate) const IMPLAUSIBLE_INPUT: &str = "implausible_input";

impl Parser {
    /// Refuses (or notes, as `self.plausibility` says) the implausibilities of `spectrum`, given
    /// as `given` at `pointer`.
    pub fn plausible<Q: Plausible>(
        &mut self,
        spectrum: &BandSpectrum<Q>,
        given: &Spectrum,
        pointer: &str,
    ) {
        let reference = Q::canonical_reference().label;
        let range = Q::RANGE;
        // The request's position of a band, for the pointer.
        let index_of = |band: Band| {
            (given.frequencies_hz.iter())
                .position(|&f| Band::from_frequency(f).is_ok_and(|b| b == band))
                .unwrap_or(0)
        };
        for found in check(spectrum) {
            let (at, bands, detail) = match found {
                Implausible::LooksLinear { largest_db } => (
                    format!("{pointer}/levels_db"),
                    Vec::new(),
                    format!(
                        "the largest {} is {largest_db:.3} dB re {reference}, far below the {:.0} \
                         dB any railway's largest band reaches: these look like linear values in \
                         {}, not dB (give 20·lg(value / reference))",
                        Q::NAME,
                        range.largest_at_least_db.unwrap_or(range.lowest_db),
                        Q::SI_UNIT,
                    ),
                ),
                Implausible::Above { bands } | Implausible::Below { bands } => {
                    let above = bands[0].1 > range.highest_db;
                    let (side, limit, edge, cause) = if above {
                        ("above", range.highest_db, "top", Q::ABOVE)
                    } else {
                        ("below", range.lowest_db, "floor", Q::BELOW)
                    };
                    let (band, level) = bands[0];
                    (
                        format!("{pointer}/levels_db/{}", index_of(band)),
                        bands.iter().map(|b| b.0).collect(),
                        format!(
                            "{} of {level} dB re {reference} at {} Hz{} is {side} {limit} dB, the \
                             plausible range's {edge}: {cause}",
                            Q::NAME,
                            band.nominal_hz(),
                            more(bands.len()),
                        ),
                    )
                }
            };
            match self.plausibility {
                Plausibility::Refuse => self.error(
                    at,
                    format!(
                        "{detail}. The ranges and their sources: docs/api.md#plausible-input; \
                         send `plausibility=warn` to compute it anyway"
                    ),
                ),
                Plausibility::Warn => self.notes.push(Warning {
                    code: IMPLAUSIBLE_INPUT.to_string(),
                    pointer: at,
                    detail,
                    bands_hz: bands.iter().map(|b| b.nominal_hz()).collect(),
                }),
            }
        }
    }
}

fn more(bands: usize) -> String {
    match bands {
        1 => String::new(),
        n => format!(" (and {} more bands)", n - 1),
    }
}
