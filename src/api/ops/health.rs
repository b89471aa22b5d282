//! `GET /healthz` and the problem-type documentation.

use axum::Json;
use axum::extract::Path;
use axum::extract::rejection::PathRejection;
use serde::Serialize;
use utoipa::ToSchema;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use crate::api::http::problem::{ApiError, PROBLEM_TYPES, Problem, path_rejection};
use crate::api::state::AppState;

pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new()
        .routes(routes!(health))
        .routes(routes!(ready))
        .routes(routes!(problem_types))
        .routes(routes!(problem_type))
}

#[derive(Serialize, ToSchema)]
pub struct Health {
    #[schema(example = "ok")]
    pub status: &'static str,
    #[schema(example = "0.1.0")]
    pub version: &'static str,
}

/// Liveness: the process serves requests.
#[utoipa::path(get, path = "/healthz", tag = "operations",
    responses((status = 200, description = "Alive", body = Health, example = json!(crate::api::examples::answers::healthz()))))]
pub async fn health() -> Json<Health> {
    Json(Health {
        status: "ok",
        version: env!("CARGO_PKG_VERSION"),
    })
}

/// Readiness: the weighting profiles are computed and requests can be served.
#[utoipa::path(get, path = "/readyz", tag = "operations",
    responses(
        (status = 200, description = "Ready", body = Health, example = json!(crate::api::examples::answers::readyz())),
        (status = 503, description = "Still computing the profiles, or stopping (SIGTERM received: finishing its jobs, taking no new one)", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn ready(
    axum::extract::State(state): axum::extract::State<AppState>,
) -> Result<Json<Health>, ApiError> {
    state.catalogue()?;
    if state.jobs.is_stopping() {
        return Err(ApiError::Stopping {
            retry_after_seconds: crate::machinery::jobs::STOPPING_RETRY_AFTER_SECONDS,
        });
    }
    Ok(Json(Health {
        status: "ready",
        version: env!("CARGO_PKG_VERSION"),
    }))
}

#[derive(Serialize, ToSchema)]
pub(crate) struct ProblemTypeDoc {
    #[serde(rename = "type")]
    pub problem_type: String,
    pub title: &'static str,
    pub description: &'static str,
}

/// Every problem type of this service: what the `type` of its problem+json documents means.
#[utoipa::path(get, path = "/problems", tag = "operations",
    responses((status = 200, description = "The problem types", body = [ProblemTypeDoc], example = json!(crate::api::examples::answers::problems()))))]
pub(crate) async fn problem_types() -> Json<Vec<ProblemTypeDoc>> {
    Json(
        PROBLEM_TYPES
            .iter()
            .map(|&(slug, title, description)| ProblemTypeDoc {
                problem_type: format!("/problems/{slug}"),
                title,
                description,
            })
            .collect(),
    )
}

/// What a problem type of this service means (the `type` of its problem+json documents).
#[utoipa::path(get, path = "/problems/{slug}", tag = "operations",
    params(("slug" = String, Path, description = "Problem type name", example = "invalid-input")),
    responses(
        (status = 200, description = "Description", body = ProblemTypeDoc, example = json!(crate::api::examples::answers::problem_type())),
        (status = 404, description = "Unknown problem type", body = Problem, content_type = "application/problem+json"),
    ))]
pub(crate) async fn problem_type(
    slug: Result<Path<String>, PathRejection>,
) -> Result<Json<ProblemTypeDoc>, ApiError> {
    let Path(slug) = slug.map_err(path_rejection)?;
    PROBLEM_TYPES
        .iter()
        .find(|(s, _, _)| *s == slug)
        .map(|&(s, title, description)| {
            Json(ProblemTypeDoc {
                problem_type: format!("/problems/{s}"),
                title,
                description,
            })
        })
        .ok_or(ApiError::NotFound {
            path: format!("/problems/{slug}"),
        })
}
