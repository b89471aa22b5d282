//! The `POST /spectra/third-octave` use case.

use crate::domain::bands::Band;
use crate::domain::narrowband::{self, DropReason, NarrowbandError};
use crate::domain::reference::{
    LineTransferMobility, PointTransferMobility, Quantity, Reference, Velocity,
};
use crate::domain::spectrum::BandSpectrum;

use crate::api::http::body::json_to_json;
use crate::api::http::problem::ApiError;
use crate::api::input::parser::Parser;
use crate::api::input::spectrum::DroppedBand;
use crate::api::input::spectrum::Spectrum;
use crate::api::input::spectrum::spectrum_re;
use crate::api::spectra::dto::{
    NarrowbandKind, ThirdOctaveRequest, ThirdOctaveResponse, TransferFunctionUnit,
};

/// Band values (mean squares in SI units) as levels of `Q`, 10·lg(value / 1 SI²) re 1 SI unit,
/// then re-expressed re the requested reference.
fn levels<Q: Quantity>(bands: &[(Band, f64)], reference: Reference) -> Spectrum {
    let one_si = Reference {
        label: "1 SI",
        amplitude_si: 1.0,
    };
    let to_canonical = one_si.offset_to_db(Q::canonical_reference());
    let spectrum = BandSpectrum::<Q>::from_canonical(
        bands
            .iter()
            .map(|&(band, mean_square)| (band, 10.0 * mean_square.log10() + to_canonical)),
    );
    spectrum_re(&spectrum, reference)
}

pub fn compute(request: &ThirdOctaveRequest) -> Result<ThirdOctaveResponse, ApiError> {
    let mut parser = Parser::default();
    check_lines(&mut parser, request);
    let kind = narrowband_kind(&mut parser, request);
    let reference = requested_reference(&mut parser, kind, request.reference.as_deref());
    let ((kind, unit), reference) = parser.finish(kind.zip(reference))?;
    let result = narrowband::to_bands(kind, &request.frequencies_hz, &request.values);
    let mut dropped = dropped_bands(&result.dropped);
    // Zero power would be −∞ dB: leave such bands out and say so.
    let (bands, silent): (Vec<_>, Vec<_>) =
        result.bands.iter().partition(|(_, value)| *value > 0.0);
    dropped.extend(silent.iter().map(|(band, _)| DroppedBand {
        frequency_hz: band.nominal_hz(),
        reason: "zero".into(),
        detail: "no power in the band: its level would be −∞ dB".into(),
    }));
    if bands.is_empty() {
        let mut parser = Parser::default();
        parser.error("/frequencies_hz", "the data covers and resolves no one-third-octave band from 1 to 315 Hz with non-zero power");
        return Err(parser.into_error());
    }
    dropped.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    let (quantity, spectrum) = band_levels(unit, &bands, reference);
    Ok(ThirdOctaveResponse {
        quantity: quantity.to_string(),
        spectrum,
        dropped,
    })
}

/// An error at each bad line frequency or value, or at the lists themselves.
fn check_lines(parser: &mut Parser, request: &ThirdOctaveRequest) {
    for error in narrowband::validate(&request.frequencies_hz, &request.values) {
        let pointer = match &error {
            NarrowbandError::TooFewLines => "/frequencies_hz".to_string(),
            NarrowbandError::LengthMismatch { .. } => "/values".to_string(),
            NarrowbandError::BadFrequency { index, .. }
            | NarrowbandError::NotIncreasing { index, .. } => {
                format!("/frequencies_hz/{index}")
            }
            NarrowbandError::BadValue { index, .. } => format!("/values/{index}"),
        };
        parser.error(pointer, error.to_string());
    }
}

/// What the values are, and a transfer function's unit: only a transfer function has one.
fn narrowband_kind(
    parser: &mut Parser,
    request: &ThirdOctaveRequest,
) -> Option<(narrowband::NarrowbandKind, Option<TransferFunctionUnit>)> {
    match (request.kind, request.unit) {
        (NarrowbandKind::TransferFunction, None) => {
            parser.error(
                "/unit",
                "a transfer function needs its unit: \"(m/s)/N\" or \"(m/s)/(N/m^0.5)\"",
            );
            None
        }
        (NarrowbandKind::TransferFunction, Some(unit)) => {
            Some((narrowband::NarrowbandKind::TransferFunction, Some(unit)))
        }
        (_, Some(_)) => {
            parser.error(
                "/unit",
                "only a transfer_function takes a unit; velocity data is in m/s",
            );
            None
        }
        (NarrowbandKind::VelocityPsd, None) => {
            Some((narrowband::NarrowbandKind::VelocityPsd, None))
        }
        (NarrowbandKind::VelocityRms, None) => {
            Some((narrowband::NarrowbandKind::VelocityRms, None))
        }
    }
}

/// The reference `label` names for the quantity of the values (none if their kind is bad).
fn requested_reference(
    parser: &mut Parser,
    kind: Option<(narrowband::NarrowbandKind, Option<TransferFunctionUnit>)>,
    label: Option<&str>,
) -> Option<Reference> {
    match kind {
        Some((_, None)) => parser.reference::<Velocity>(label, "/reference"),
        Some((_, Some(TransferFunctionUnit::PointMobility))) => {
            parser.reference::<PointTransferMobility>(label, "/reference")
        }
        Some((_, Some(TransferFunctionUnit::LineMobility))) => {
            parser.reference::<LineTransferMobility>(label, "/reference")
        }
        None => None,
    }
}

/// The bands the lines do not cover or resolve, with why.
fn dropped_bands(dropped: &[(Band, DropReason)]) -> Vec<DroppedBand> {
    dropped
        .iter()
        .map(|&(band, reason)| match reason {
            DropReason::NotCovered { lower_edge_hz, upper_edge_hz } => DroppedBand {
                frequency_hz: band.nominal_hz(),
                reason: "not_covered".into(),
                detail: format!("the data does not cover the band edges {lower_edge_hz:.4}–{upper_edge_hz:.4} Hz"),
            },
            DropReason::TooCoarse { spacing_hz, bandwidth_hz } => DroppedBand {
                frequency_hz: band.nominal_hz(),
                reason: "too_coarse".into(),
                detail: format!(
                    "line spacing {spacing_hz:.4} Hz exceeds half the bandwidth {bandwidth_hz:.4} Hz: fewer than two lines per band"
                ),
            },
        })
        .collect()
}

/// The name of the bands' quantity (velocity unless a transfer function's `unit` says which),
/// and their levels re `reference`.
fn band_levels(
    unit: Option<TransferFunctionUnit>,
    bands: &[(Band, f64)],
    reference: Reference,
) -> (&'static str, Spectrum) {
    match unit {
        None => (Velocity::NAME, levels::<Velocity>(bands, reference)),
        Some(TransferFunctionUnit::PointMobility) => (
            PointTransferMobility::NAME,
            levels::<PointTransferMobility>(bands, reference),
        ),
        Some(TransferFunctionUnit::LineMobility) => (
            LineTransferMobility::NAME,
            levels::<LineTransferMobility>(bands, reference),
        ),
    }
}

pub fn compute_json(body: &[u8]) -> Result<Vec<u8>, ApiError> {
    json_to_json::<ThirdOctaveRequest, _>(body, compute)
}
