//! The `POST /transfer-mobility/line` use case.

use crate::domain::line_transfer_mobility::{
    RegressionError, RegressionPoint, RegressionRequest, line_from_regression,
};
use crate::domain::reference::{LineTransferMobility, PointTransferMobility};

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
    let misplaced = |parser: &mut Parser, present: bool, field: &str| {
        if present {
            parser.error(
                format!("/{field}"),
                format!("not used by method {:?}", request.method).to_lowercase(),
            );
        }
    };
    match request.method {
        LineMethod::Impacts => {
            misplaced(&mut parser, request.degree.is_some(), "degree");
            misplaced(
                &mut parser,
                request.line_length_m.is_some(),
                "line_length_m",
            );
            misplaced(&mut parser, request.points.is_some(), "points");
            let Some(impacts) = &request.impacts else {
                parser.error(
                    "/impacts",
                    "the impacts method needs impacts along the line",
                );
                return Err(parser.finish::<()>(None).unwrap_err());
            };
            let line = ImpactLine {
                receiver_distance_m: Some(request.receiver_distance_m),
                impacts: impacts.clone(),
            };
            let computed = parser.impact_line(&line, "");
            let notes = std::mem::take(&mut parser.notes);
            let (line, reference, receiver) = parser.finish(
                computed
                    .zip(reference)
                    .zip(receiver)
                    .map(|((l, r), d)| (l, r, d)),
            )?;
            Ok(LineMobilityResponse {
                method: LineMethod::Impacts,
                receiver_distance_m: receiver,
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
                warnings: notes
                    .into_iter()
                    .map(|n| Warning {
                        code: n.code,
                        pointer: n.pointer,
                        detail: n.detail,
                        bands_hz: n.bands_hz,
                    })
                    .collect(),
            })
        }
        LineMethod::Regression => {
            misplaced(&mut parser, request.impacts.is_some(), "impacts");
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
            let points: Option<Vec<RegressionPoint>> = parsed.into_iter().collect();
            let (points, reference, receiver) = parser.finish(
                points
                    .zip(reference)
                    .zip(receiver)
                    .map(|((p, r), d)| (p, r, d)),
            )?;
            let regression = RegressionRequest {
                points,
                degree,
                line_length_m,
                receiver_distance_m: receiver,
            };
            let line = line_from_regression(&regression).map_err(regression_errors)?;
            let mut warnings = Vec::new();
            if line.extrapolates() {
                warnings.push(Warning {
                    code: "extrapolated_fit".into(),
                    pointer: "/points".into(),
                    detail: format!(
                        "the line integral reaches distances {:.1}–{:.1} m but the fit was made on {:.1}–{:.1} m: TM_P is extrapolated",
                        line.integrated_range_m[0], line.integrated_range_m[1], line.measured_range_m[0], line.measured_range_m[1]
                    ),
                    bands_hz: Vec::new(),
                });
            }
            Ok(LineMobilityResponse {
                method: LineMethod::Regression,
                receiver_distance_m: receiver,
                line_transfer_mobility: spectrum_re(&line.line_transfer_mobility, reference),
                line_length_m,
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
                        detail: format!("{points} points (or too few distinct distances) for a fit of degree {degree}"),
                    })
                    .collect(),
                warnings,
            })
        }
    }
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
    parser.finish::<()>(None).unwrap_err()
}

pub fn compute_json(body: &[u8]) -> Result<Vec<u8>, ApiError> {
    json_to_json::<LineMobilityRequest, _>(body, compute)
}
