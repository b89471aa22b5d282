//! The `POST /ground/identify` use case.

use crate::api::http::body::json_to_json;
use crate::api::http::problem::ApiError;
use crate::api::input::ground_identification::answer::identify_response;
use crate::api::input::ground_identification::dto::{IdentifyRequest, IdentifyResponse};
use crate::api::input::ground_identification::parse::parse;
use crate::api::model_runs::ground_identification::identified;
use crate::machinery::model_budget::ModelBudget;
use crate::machinery::model_cache::ModelCache;

pub fn compute(
    request: &IdentifyRequest,
    cache: &ModelCache,
    budget: &ModelBudget,
) -> Result<IdentifyResponse, ApiError> {
    let parsed = parse(request)?;
    let (found, cached) = identified(&parsed, cache, budget, "/measurements")?;
    Ok(identify_response(&found, parsed.used, cached))
}

pub fn compute_json(
    body: &[u8],
    cache: &ModelCache,
    budget: &ModelBudget,
) -> Result<Vec<u8>, ApiError> {
    json_to_json(body, |request: &IdentifyRequest| {
        compute(request, cache, budget)
    })
}
