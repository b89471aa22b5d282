//! `POST /_echo` (feature `bench-echo`, never in a release build): the fair floor that
//! `POST /tvi` is measured against. It moves the same bytes as `/tvi` with no domain work: it
//! parses the request into a `serde_json::Value` and serialises the very answer `POST /tvi`
//! gives for that body, computed once (on the first request with that body) and held as a
//! `Value`. Like `/tvi`, it reads its body through the same layers; unlike `/tvi`, it runs on the
//! I/O thread, so the worker pool's hand-off is part of what `/tvi` is measured for.

use std::sync::{Arc, Mutex};

use axum::extract::{Query, State};
use axum::http::header;
use axum::response::{IntoResponse, Response};

use crate::api::http::body::JsonBytes;
use crate::api::http::problem::ApiError;
use crate::api::model_runs::ProfileSources;
use crate::api::state::AppState;
use crate::api::tvi::compute::compute_json_with_detail;
use crate::api::tvi::dto::request::TviQuery;

/// The answers held so far, by request body and `detail` (bodies are compared whole: a
/// `memcmp`, far cheaper than the parse the floor measures).
type Held = Vec<(axum::body::Bytes, Option<String>, Arc<serde_json::Value>)>;
static HELD: Mutex<Held> = Mutex::new(Vec::new());

fn held_answer(body: &[u8], detail: &Option<String>) -> Option<Arc<serde_json::Value>> {
    let held = HELD.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
    held.iter()
        .find(|(b, d, _)| b.as_ref() == body && d == detail)
        .map(|(_, _, value)| value.clone())
}

pub(crate) async fn echo(
    State(state): State<AppState>,
    Query(query): Query<TviQuery>,
    JsonBytes(body): JsonBytes,
) -> Result<Response, ApiError> {
    let _request: serde_json::Value =
        serde_json::from_slice(&body).map_err(|e| ApiError::MalformedJson {
            detail: e.to_string(),
            pointer: String::new(),
        })?;
    let detail_key = query.detail.map(|d| format!("{d:?}"));
    let answer = match held_answer(&body, &detail_key) {
        Some(answer) => answer,
        None => {
            let catalogue = state.catalogue()?;
            let model_budget = state.synchronous_model_budget();
            let sources = ProfileSources {
                catalogue: &catalogue,
                model_cache: &state.model_cache,
                model_budget: &model_budget,
            };
            let bytes = compute_json_with_detail(&body, sources, state.limits, query.detail)?;
            let value: serde_json::Value =
                serde_json::from_slice(&bytes).map_err(|e| ApiError::Internal(e.to_string()))?;
            let value = Arc::new(value);
            HELD.lock()
                .unwrap_or_else(|poisoned| poisoned.into_inner())
                .push((body, detail_key, value.clone()));
            value
        }
    };
    let json =
        serde_json::to_vec(answer.as_ref()).map_err(|e| ApiError::Internal(e.to_string()))?;
    Ok(([(header::CONTENT_TYPE, "application/json")], json).into_response())
}
