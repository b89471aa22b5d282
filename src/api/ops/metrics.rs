//! `GET /metrics`.

use axum::extract::State;
use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use crate::api::state::AppState;

pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(metrics))
}

/// Service metrics in the OpenMetrics text format (Prometheus scrapes it): `tvi_http_requests`
/// by route, method and status; `tvi_http_request_duration_seconds` histograms by route;
/// `tvi_worker_queue_depth`, `tvi_worker_running_jobs`, `tvi_shed_requests`,
/// `tvi_timed_out_requests`; `tvi_jobs` held by state (`queued`, `running`, `finished`); with the
/// persistent model cache, `tvi_model_store_hits`, `_misses`, `_writes` and `_errors` by kind and
/// `tvi_model_store_bytes`.
#[utoipa::path(get, path = "/metrics", tag = "operations",
    responses((status = 200, description = "OpenMetrics text", body = String, content_type = "application/openmetrics-text", example = json!(crate::api::examples::answers::METRICS))))]
pub async fn metrics(State(state): State<AppState>) -> Response {
    let text = state.metrics.render(&state.pool, &state.jobs);
    (
        [(
            header::CONTENT_TYPE,
            HeaderValue::from_static("application/openmetrics-text; version=1.0.0; charset=utf-8"),
        )],
        text,
    )
        .into_response()
}
