//! The `POST /tvi` use case, shared by the HTTP handler and the `compute` command.

use crate::domain::assessment::Assessment;

use super::dto::tvi_request::{Detail, TviRequest};
use super::dto::tvi_response::TviAnswer;
use super::json_body::json_to_json;
use super::limits::RequestLimits;
use super::parse::{ProfileSources, parse_tvi_request};
use super::problem::{ApiError, FieldError};
use super::render::{assessment_error, tvi_response, tvi_summary};

/// Parses, validates and computes a request, answering as much as `detail` asks for (a summary
/// is made from the assessment directly, not from a full answer).
pub fn compute(
    request: &TviRequest,
    sources: ProfileSources<'_>,
    limits: RequestLimits,
    detail: Detail,
) -> Result<TviAnswer, ApiError> {
    let parsed = parse_tvi_request(request, sources, limits)?;
    let assessment = Assessment {
        vehicles: &parsed.vehicles,
        reference_vehicle: parsed.reference_vehicle,
        weighting: parsed.weighting.weighting(),
        band_policy: parsed.band_policy,
        mean: parsed.mean,
        thresholds: parsed.thresholds.clone(),
    };
    let result = assessment
        .evaluate()
        .map_err(|error| assessment_error(error, request, &parsed))?;
    Ok(match detail {
        Detail::Summary => TviAnswer::Summary(Box::new(tvi_summary(request, &parsed, &result))),
        Detail::Standard | Detail::Full => {
            tvi_response(request, &parsed, result).with_detail(detail)
        }
    })
}

/// From request body bytes to response body bytes: the whole CPU work of a request.
pub fn compute_json(
    body: &[u8],
    sources: ProfileSources<'_>,
    limits: RequestLimits,
) -> Result<Vec<u8>, ApiError> {
    compute_json_with_detail(body, sources, limits, None)
}

/// [`compute_json`] with the `detail` of the query string, if one was given.
pub fn compute_json_with_detail(
    body: &[u8],
    sources: ProfileSources<'_>,
    limits: RequestLimits,
    query_detail: Option<Detail>,
) -> Result<Vec<u8>, ApiError> {
    json_to_json(body, |request: &TviRequest| {
        answer(request, sources, limits, query_detail)
    })
}

/// [`compute`] with the detail the body and the query ask for (422 when they differ).
pub fn answer(
    request: &TviRequest,
    sources: ProfileSources<'_>,
    limits: RequestLimits,
    query_detail: Option<Detail>,
) -> Result<TviAnswer, ApiError> {
    let detail = match (request.detail, query_detail) {
        (Some(body), Some(query)) if body != query => {
            return Err(ApiError::invalid(vec![FieldError::new(
                "/detail",
                format!(
                    "the body asks for detail {body:?} and the query for {query:?}; give one, or the same"
                )
                .to_lowercase(),
            )]));
        }
        (body, query) => body.or(query).unwrap_or_default(),
    };
    compute(request, sources, limits, detail)
}

/// Whether a request may need the track–ground or vehicle model (seconds of work on a cache
/// miss): a site of its own or a vehicle given by its parameters. Every other request costs
/// time in proportion to its size.
pub fn may_need_models(request: &TviRequest) -> bool {
    request.site.is_some() || request.vehicles.iter().any(|v| v.model.is_some())
}
