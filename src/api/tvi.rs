//! The `POST /tvi` use case, shared by the HTTP handler and the `compute` command.

use crate::domain::assessment::Assessment;

use super::dto::tvi_request::TviRequest;
use super::dto::tvi_response::TviResponse;
use super::json_body::json_to_json;
use super::limits::RequestLimits;
use super::parse::{ProfileSources, parse_tvi_request};
use super::problem::ApiError;
use super::render::{assessment_error, tvi_response};

/// Parses, validates and computes a request.
pub fn compute(
    request: &TviRequest,
    sources: ProfileSources<'_>,
    limits: RequestLimits,
) -> Result<TviResponse, ApiError> {
    let parsed = parse_tvi_request(request, sources, limits)?;
    let assessment = Assessment {
        vehicles: &parsed.vehicles,
        reference_vehicle: parsed.reference_vehicle,
        weighting: parsed.weighting.weighting(),
        band_policy: parsed.band_policy,
        mean: parsed.mean,
        thresholds: parsed.thresholds.clone(),
    };
    match assessment.evaluate() {
        Ok(result) => Ok(tvi_response(request, &parsed, result)),
        Err(error) => Err(assessment_error(error, request, &parsed)),
    }
}

/// From request body bytes to response body bytes: the whole CPU work of a request.
pub fn compute_json(
    body: &[u8],
    sources: ProfileSources<'_>,
    limits: RequestLimits,
) -> Result<Vec<u8>, ApiError> {
    json_to_json(body, |request: &TviRequest| {
        compute(request, sources, limits)
    })
}
