//! `GET /profiles` and `GET /profiles/{id}`.

use axum::Json;
use axum::extract::rejection::PathRejection;
use axum::extract::{Path, State};
use axum::response::IntoResponse;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;

use crate::api::catalogue::profile_dto::{
    BandValues, Component, ProfileBand, ProfileChange, ProfileDetail, ProfileList, ProfileSummary,
    TabulatedComponent,
};

use crate::api::http::negotiation::AnswerFormat;
use crate::api::http::problem::{ApiError, Problem, path_rejection};
use crate::api::http::svg;
use crate::api::input::building::floor_coupling_source;
use crate::api::input::site::dto::WmConventionUsed;
use crate::api::input::site::echo::site_echo;
use crate::api::input::site::echo::wm_convention_echo;
use crate::api::state::AppState;
use crate::domain::bands::Band;
use crate::domain::ground::LineLength;
use crate::domain::profile::{ProfileCatalogue, WeightingProfile};

pub fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new()
        .routes(routes!(list_profiles))
        .routes(routes!(get_profile))
}

fn selector(profile: &WeightingProfile) -> String {
    format!("{}@{}", profile.id, profile.version)
}

/// The weighting profiles this service knows.
#[utoipa::path(get, path = "/profiles", tag = "profiles",
    responses(
        (status = 200, description = "Known profiles", body = ProfileList, example = json!(crate::api::examples::answers::profiles())),
        (status = 503, description = "Still computing the profiles at start-up", body = Problem, content_type = "application/problem+json"),
    ))]
pub(crate) async fn list_profiles(
    State(state): State<AppState>,
) -> Result<Json<ProfileList>, ApiError> {
    let catalogue = state.catalogue()?;
    Ok(Json(ProfileList {
        profiles: catalogue
            .all()
            .iter()
            .map(|p| ProfileSummary {
                id: selector(p),
                name: p.id.to_string(),
                version: p.version,
                latest: catalogue.is_latest(p),
                description: p.description.to_string(),
            })
            .collect(),
    }))
}

/// A profile's components per band (TM_L, C_b^vib, C_b4, W_m, W_A, W_F,1, W_F,2), with units,
/// references and provenance.
#[utoipa::path(get, path = "/profiles/{id}", tag = "profiles",
    params(("id" = String, Path, description = "`nominal` (latest version) or `nominal@1`", example = "nominal")),
    responses(
        (status = 200, description = "The profile; with `Accept: image/svg+xml`, the figure of its W_F,1 and W_F,2 (paper Figure 1)",
            content(
                (ProfileDetail = "application/json", example = json!(crate::api::examples::answers::profile_nominal())),
                (String = "image/svg+xml", example = json!(crate::api::examples::answers::PROFILE_SVG)),
            )),
        (status = 404, description = "No such profile", body = Problem, content_type = "application/problem+json"),
    ))]
pub(crate) async fn get_profile(
    State(state): State<AppState>,
    headers: axum::http::HeaderMap,
    id: Result<Path<String>, PathRejection>,
) -> Result<axum::response::Response, ApiError> {
    let Path(id) = id.map_err(path_rejection)?;
    let catalogue = state.catalogue()?;
    let profile = catalogue.resolve(&id).ok_or_else(|| {
        let mut known: Vec<String> = catalogue
            .all()
            .iter()
            .map(|p| format!("{}@{}", p.id, p.version))
            .collect();
        known.sort();
        known.dedup();
        let names: std::collections::BTreeSet<String> =
            catalogue.all().iter().map(|p| p.id.to_string()).collect();
        ApiError::UnknownId {
            path: format!("/profiles/{id}"),
            what: "profile",
            known: names.into_iter().chain(known).collect(),
        }
    })?;
    let accept = headers
        .get(axum::http::header::ACCEPT)
        .and_then(|v| v.to_str().ok());
    if AnswerFormat::from_accept(accept) == AnswerFormat::Svg {
        let name = format!("{}@{}", profile.id, profile.version);
        let svg = svg::render_svg(&svg::profile_weightings(&name, &profile.weighting))
            .map_err(|e| ApiError::Internal(format!("drawing the figure: {e}")))?;
        return Ok(([(axum::http::header::CONTENT_TYPE, "image/svg+xml")], svg).into_response());
    }
    Ok(Json(profile_detail(&catalogue, profile)).into_response())
}

/// Which field of [`ProfileBand`] each provenance component fills.
const COMPONENT_FIELDS: [(&str, &str); 7] = [
    ("TM_L", "line_transfer_mobility_db"),
    ("C_b^vib", "floor_coupling_db"),
    ("C_b4", "room_radiation_db"),
    ("W_m", "wm_db"),
    ("W_A", "a_weighting_db"),
    ("W_F,1", "vibration_weighting_db"),
    ("W_F,2", "noise_weighting_db"),
];

fn range(mut bands: impl DoubleEndedIterator<Item = Band> + Clone) -> [f64; 2] {
    let first = bands.clone().next().map_or(0.0, |b| b.nominal_hz());
    let last = bands.next_back().map_or(0.0, |b| b.nominal_hz());
    [first, last]
}

fn band_values(values: &[(Band, f64)]) -> BandValues {
    BandValues {
        frequencies_hz: values.iter().map(|(b, _)| b.nominal_hz()).collect(),
        values_db: values.iter().map(|(_, v)| *v).collect(),
    }
}

pub(crate) fn profile_detail(
    catalogue: &ProfileCatalogue,
    profile: &WeightingProfile,
) -> ProfileDetail {
    ProfileDetail {
        id: selector(profile),
        name: profile.id.to_string(),
        version: profile.version,
        latest: catalogue.is_latest(profile),
        description: profile.description.to_string(),
        limitations: profile.limitations.to_string(),
        distance_m: profile.distance_m,
        infinite_line: profile.line_length == LineLength::Infinite,
        line_length_m: match profile.line_length {
            LineLength::Infinite => None,
            LineLength::Finite(length) => Some(length),
        },
        computation_time_ms: profile.computation_time.as_secs_f64() * 1e3,
        tabulated: profile.tabulated.map(|table| TabulatedComponent {
            component: "TM_L".into(),
            file: table.file.into(),
            verified_by: table.verified_by.into(),
            tolerance_db: table.tolerance_db,
        }),
        vibration_weighting: WmConventionUsed {
            id: wm_convention_echo(profile.wm_convention),
            description: profile.wm_convention.description().to_string(),
        },
        components: profile
            .provenance
            .iter()
            .map(|p| Component {
                field: COMPONENT_FIELDS
                    .iter()
                    .find(|(symbol, _)| *symbol == p.component)
                    .map_or("", |(_, field)| field)
                    .to_string(),
                symbol: p.component.to_string(),
                unit: p.unit.to_string(),
                provenance: p.source.clone(),
            })
            .collect(),
        vibration_range_hz: range(profile.weighting.vibration.bands()),
        noise_range_hz: range(profile.weighting.noise.bands()),
        site: profile
            .site
            .as_ref()
            .map(|model| site_echo(model, profile.distance_m)),
        change_from_previous: profile
            .change_from_previous
            .as_ref()
            .map(|c| ProfileChange {
                from_version: c.from_version,
                line_transfer_mobility_db: band_values(&c.line_transfer_mobility_db),
                wm_db: band_values(&c.wm_db),
            }),
        bands: profile
            .bands
            .iter()
            .map(|b| ProfileBand {
                frequency_hz: b.band.nominal_hz(),
                exact_frequency_hz: b.band.centre_hz(),
                line_transfer_mobility_db: b.line_transfer_mobility_db,
                floor_coupling_db: b.floor_coupling_db,
                floor_coupling_source: floor_coupling_source(b.floor_coupling_source),
                room_radiation_db: b.room_radiation_db,
                wm_db: b.wm_db,
                a_weighting_db: b.a_weighting_db,
                vibration_weighting_db: b.vibration_weighting_db,
                noise_weighting_db: b.noise_weighting_db,
            })
            .collect(),
    }
}
