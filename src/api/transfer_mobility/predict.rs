//! `POST /transfer-mobility/predict`: the JSON answer of a prediction.

use crate::api::http::body::json_to_json;
use crate::api::http::problem::ApiError;
use crate::api::input::prediction::dto::PredictRequest;
use crate::api::model_runs::prediction::compute;
use crate::machinery::model_budget::ModelBudget;
use crate::machinery::model_cache::ModelCache;

pub fn compute_json(
    body: &[u8],
    cache: &ModelCache,
    budget: &ModelBudget,
) -> Result<Vec<u8>, ApiError> {
    json_to_json(body, |request: &PredictRequest| {
        compute(request, cache, budget)
    })
}
