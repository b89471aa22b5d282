//! `POST /studies/robustness`.

use axum::extract::{Request, State};
use axum::response::Response;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use crate::api::http::body_problems::{BodyProblems, JsonBodyProblems};
use crate::api::http::problem::{ApiError, Problem};
use crate::api::pooled_work::respond::respond_json;
use crate::api::state::AppState;
use crate::api::studies::compute::compute_json;
use crate::api::studies::dto::{RobustnessRequest, RobustnessResponse};

pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(robustness_study))
}

/// How robust the classification is to the site where force densities are obtained (paper §6,
/// Table 5).
///
/// Each vehicle's force density is predicted from its parameters (a `model`, as in
/// `POST /force-density/predict`) at every site (fields left out are the nominal site's), or given
/// as obtained at every site (`force_densities` by site id), and weighted with one profile (default
/// `nominal`). The response gives TVI_1, TVI_2, ΔTVI and classes per vehicle per site, the spread
/// (max − min) of each ΔTVI across the sites, and whether a vehicle's class changes between sites.
/// With `transposition`, every force density at site S is corrected by L_F,model(reference site) −
/// L_F,model(S) of a model vehicle and the study repeated (`transposed`). Each site's rail
/// receptance is computed once (seconds) and cached; the sites not yet cached are estimated
/// together and refused up front when they would outlast the request timeout. The predicted force
/// density does not depend on the receiver distance.
#[utoipa::path(
    post,
    path = "/studies/robustness",
    tag = "studies",
    request_body(content = RobustnessRequest, content_type = "application/json",
        examples(
            ("paper table 5" = (summary = "T1–T6 at the paper's sites S1–S6", value = json!(crate::api::examples::paper_table_5_request()))),
        )),
    responses(
        (status = 200, description = "TVIs, ΔTVI and classes per site; spreads and class changes per vehicle", body = RobustnessResponse, example = json!(crate::api::examples::answers::robustness_table_5())),
        JsonBodyProblems,
        (status = 422, description = "Fewer than 2 or more than 50 vehicles, no site or more than 10, duplicate ids, a vehicle with neither or both of model and force_densities, force densities missing a site or a band, bad vehicles or sites (as in POST /force-density/predict), an unknown profile or one without a track, an unknown transposition reference site, new sites estimated to outlast the request timeout together", body = Problem, content_type = "application/problem+json"),
        BodyProblems,
    )
)]
pub(crate) async fn robustness_study(
    State(state): State<AppState>,
    request: Request,
) -> Result<Response, ApiError> {
    let catalogue = state.catalogue()?;
    let cache = state.model_cache.clone();
    let budget = state.model_budget(&request);
    respond_json(&state, request, move |body| {
        compute_json(&body, &catalogue, &cache, &budget)
    })
    .await
}
