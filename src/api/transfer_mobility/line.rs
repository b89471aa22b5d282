//! The `POST /transfer-mobility/line` use case.

use crate::domain::line_transfer_mobility::{
    LineFromImpacts, RegressionError, RegressionLine, RegressionPoint, RegressionRequest,
    line_from_regression,
};
use crate::domain::reference::{LineTransferMobility, PointTransferMobility, Reference};

use crate::api::http::body::json_to_json;
use crate::api::http::problem::ApiError;
use crate::api::input::measurements::ImpactLine;
use crate::api::input::parser::Parser;
use crate::api::input::spectrum::DroppedBand;
use crate::api::input::spectrum::spectrum_re;
use crate::api::input::warning::Warning;
use crate::api::transfer_mobility::dto::{
    self as dto, LineMethod, LineMobilityRequest, LineMobilityResponse,
};

pub fn compute(request: &LineMobilityRequest) -> Result<LineMobilityResponse, ApiError> {
    let mut parser = Parser::default();
    let receiver = parser.distance(Some(request.receiver_distance_m), "/receiver_distance_m");
    let reference =
        parser.reference::<LineTransferMobility>(request.reference.as_deref(), "/reference");
    match request.method {
        LineMethod::Impacts => from_impacts(request, parser, reference, receiver),
        LineMethod::Regression => from_regression(request, parser, reference, receiver),
    }
}

/// An error at `/{field}` for each field given (in order) that only the other method uses.
fn misplaced(parser: &mut Parser, method: LineMethod, fields: &[(&str, bool)]) {
    for &(field, present) in fields {
        if present {
            parser.error(
                format!("/{field}"),
                format!("not used by method {method:?}").to_lowercase(),
            );
        }
    }
}

/// The `impacts` method: TM_L summed from impacts along the line.
fn from_impacts(
    request: &LineMobilityRequest,
    mut parser: Parser,
    reference: Option<Reference>,
    receiver_distance_m: Option<f64>,
) -> Result<LineMobilityResponse, ApiError> {
    misplaced(
        &mut parser,
        request.method,
        &[
            ("degree", request.degree.is_some()),
            ("line_length_m", request.line_length_m.is_some()),
            ("points", request.points.is_some()),
        ],
    );
    let Some(impacts) = &request.impacts else {
        parser.error(
            "/impacts",
            "the impacts method needs impacts along the line",
        );
        return Err(parser.into_error());
    };
    let line = ImpactLine {
        receiver_distance_m: Some(request.receiver_distance_m),
        impacts: impacts.clone(),
    };
    let computed = parser.impact_line(&line, "");
    let notes = std::mem::take(&mut parser.notes);
    let (line, reference, receiver_distance_m) = parser.finish(
        computed
            .zip(reference)
            .zip(receiver_distance_m)
            .map(|((l, r), d)| (l, r, d)),
    )?;
    Ok(impacts_answer(line, reference, receiver_distance_m, notes))
}

fn impacts_answer(
    line: LineFromImpacts,
    reference: Reference,
    receiver_distance_m: f64,
    notes: Vec<Warning>,
) -> LineMobilityResponse {
    LineMobilityResponse {
        method: LineMethod::Impacts,
        receiver_distance_m,
        line_transfer_mobility: spectrum_re(&line.line_transfer_mobility, reference),
        line_length_m: line.line_length_m,
        impact_weights_m: Some(line.weights_m),
        fit: None,
        measured_distance_range_m: None,
        integrated_distance_range_m: None,
        dropped: line
            .partial_bands
            .iter()
            .map(|b| DroppedBand {
                frequency_hz: b.nominal_hz(),
                reason: "partial_impacts".into(),
                detail: "not every impact has this band".into(),
            })
            .collect(),
        warnings: notes,
    }
}

/// The `regression` method: TM_P fitted against lg(distance), integrated over the line.
fn from_regression(
    request: &LineMobilityRequest,
    mut parser: Parser,
    reference: Option<Reference>,
    receiver_distance_m: Option<f64>,
) -> Result<LineMobilityResponse, ApiError> {
    misplaced(
        &mut parser,
        request.method,
        &[("impacts", request.impacts.is_some())],
    );
    let degree = request.degree.unwrap_or_else(|| {
        parser.error("/degree", "the regression method needs a degree (1 or 2)");
        1
    });
    let line_length_m = request.line_length_m.unwrap_or_else(|| {
        parser.error(
            "/line_length_m",
            "the regression method needs the line length to integrate over",
        );
        1.0
    });
    let points = request.points.as_deref().unwrap_or_else(|| {
        parser.error(
            "/points",
            "the regression method needs points at several distances",
        );
        &[]
    });
    let points = regression_points(&mut parser, points);
    let (points, reference, receiver_distance_m) = parser.finish(
        points
            .zip(reference)
            .zip(receiver_distance_m)
            .map(|((p, r), d)| (p, r, d)),
    )?;
    let regression = RegressionRequest {
        points,
        degree,
        line_length_m,
        receiver_distance_m,
    };
    let line = line_from_regression(&regression).map_err(regression_errors)?;
    Ok(regression_answer(&line, &regression, reference))
}

/// Every point's TM_P (each one parsed, so every bad one is reported); none if any is bad.
fn regression_points(
    parser: &mut Parser,
    points: &[dto::RegressionPoint],
) -> Option<Vec<RegressionPoint>> {
    let parsed: Vec<Option<RegressionPoint>> = points
        .iter()
        .enumerate()
        .map(|(index, point)| {
            let spectrum = parser.spectrum::<PointTransferMobility>(
                &point.point_transfer_mobility,
                &format!("/points/{index}/point_transfer_mobility"),
            )?;
            Some(RegressionPoint {
                distance_m: point.distance_m,
                point_transfer_mobility: spectrum,
            })
        })
        .collect();
    parsed.into_iter().collect()
}

fn regression_answer(
    line: &RegressionLine,
    regression: &RegressionRequest,
    reference: Reference,
) -> LineMobilityResponse {
    let degree = regression.degree;
    LineMobilityResponse {
        method: LineMethod::Regression,
        receiver_distance_m: regression.receiver_distance_m,
        line_transfer_mobility: spectrum_re(&line.line_transfer_mobility, reference),
        line_length_m: regression.line_length_m,
        impact_weights_m: None,
        fit: Some(
            line.fits
                .iter()
                .map(|f| dto::BandFit {
                    frequency_hz: f.band.nominal_hz(),
                    coefficients_db: f.coefficients_db.clone(),
                    residual_std_db: f.residual_std_db,
                    points: f.points,
                })
                .collect(),
        ),
        measured_distance_range_m: Some(line.measured_range_m),
        integrated_distance_range_m: Some(line.integrated_range_m),
        dropped: line
            .dropped
            .iter()
            .map(|&(band, points)| DroppedBand {
                frequency_hz: band.nominal_hz(),
                reason: "too_few_points".into(),
                detail: format!(
                    "{points} points (or too few distinct distances) for a fit of degree {degree}"
                ),
            })
            .collect(),
        warnings: extrapolation_warning(line).into_iter().collect(),
    }
}

/// A warning when the line integral reaches past the distances the fit was made on.
fn extrapolation_warning(line: &RegressionLine) -> Option<Warning> {
    line.extrapolates().then(|| Warning {
        code: "extrapolated_fit".into(),
        pointer: "/points".into(),
        detail: format!(
            "the line integral reaches distances {:.1}–{:.1} m but the fit was made on {:.1}–{:.1} m: TM_P is extrapolated",
            line.integrated_range_m[0], line.integrated_range_m[1], line.measured_range_m[0], line.measured_range_m[1]
        ),
        bands_hz: Vec::new(),
    })
}

fn regression_errors(errors: Vec<RegressionError>) -> ApiError {
    let mut parser = Parser::default();
    for error in errors {
        let pointer = match &error {
            RegressionError::Degree(_) => "/degree".to_string(),
            RegressionError::Distance { index, .. } => format!("/points/{index}/distance_m"),
            RegressionError::Length { name, .. } => format!("/{name}"),
            RegressionError::TooFewPoints { .. }
            | RegressionError::NoBandFits(_)
            | RegressionError::NonFinite(_) => "/points".to_string(),
        };
        parser.error(pointer, error.to_string());
    }
    parser.into_error()
}

pub fn compute_json(body: &[u8]) -> Result<Vec<u8>, ApiError> {
    json_to_json::<LineMobilityRequest, _>(body, compute)
}
