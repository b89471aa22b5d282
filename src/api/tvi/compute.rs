//! The `POST /tvi` use case, shared by the HTTP handler and the `compute` command.

use crate::domain::assessment::{Assessment, AssessmentResult};

use crate::api::http::body::{JSON_OR_CSV_BODY, json_to_json, parse_json_of};
use crate::api::http::canonical_request::CanonicalRequest;
use crate::api::http::limits::RequestLimits;
use crate::api::http::negotiation::AnswerFormat;
use crate::api::http::problem::{ApiError, FieldError};
use crate::api::http::svg;
use crate::api::model_runs::ProfileSources;
use crate::api::tvi::answer::assessment_error;
use crate::api::tvi::answer::{tvi_response, tvi_summary};
use crate::api::tvi::csv_answer::tvi_ranking_csv;
use crate::api::tvi::csv_request::{CsvRequest, parse_csv_request};
use crate::api::tvi::dto::request::{Detail, Figure, TviQuery, TviRequest};
use crate::api::tvi::dto::response::TviAnswer;
use crate::api::tvi::models::{ParsedTviRequest, WeightingChoice, run_models};
use crate::api::tvi::parse::parse_tvi_request;
use crate::api::tvi::report::{ProfileDescription, TviReport, tvi_report};

/// Parses, validates and computes a request, answering as much as `detail` asks for (a summary
/// is made from the assessment directly, not from a full answer).
pub fn compute(
    request: &TviRequest,
    sources: ProfileSources<'_>,
    limits: RequestLimits,
    detail: Detail,
) -> Result<TviAnswer, ApiError> {
    let (parsed, result) = assess(request, sources, limits)?;
    Ok(match detail {
        Detail::Summary => TviAnswer::Summary(Box::new(tvi_summary(request, &parsed, &result))),
        Detail::Standard | Detail::Full => {
            tvi_response(request, &parsed, result).with_detail(detail)
        }
    })
}

/// The request parsed into domain terms, its models run, and assessed.
fn assess<'p>(
    request: &TviRequest,
    sources: ProfileSources<'p>,
    limits: RequestLimits,
) -> Result<(ParsedTviRequest<'p>, AssessmentResult), ApiError> {
    let pending = parse_tvi_request(request, sources.catalogue, sources.model_budget, limits)?;
    let mut parsed = run_models(pending, sources)?;
    let assess = |vehicles: &[crate::domain::assessment::Vehicle],
                  parsed: &ParsedTviRequest<'p>| {
        Assessment {
            vehicles,
            reference_vehicle: parsed.choices.reference_vehicle,
            weighting: parsed.weighting.weighting(),
            band_policy: parsed.choices.band_policy,
            mean: parsed.choices.mean,
            thresholds: parsed.choices.thresholds.clone(),
        }
        .evaluate()
        .map_err(|error| assessment_error(error, request, parsed))
    };
    let result = assess(&parsed.vehicles, &parsed)?;
    // With a transposition, the vehicles as measured too: what it changed.
    let as_measured = match &parsed.transposition {
        Some(run) => Some(assess(&run.as_measured, &parsed)?),
        None => None,
    };
    if let Some(run) = &mut parsed.transposition {
        run.as_measured_result = as_measured;
    }
    Ok((parsed, result))
}

/// The paper's Figure 4 for a request: each vehicle's L_F + W_F,1 and L_F + W_F,2, as SVG.
pub fn figure(
    request: &TviRequest,
    sources: ProfileSources<'_>,
    limits: RequestLimits,
) -> Result<String, ApiError> {
    let (parsed, result) = assess(request, sources, limits)?;
    draw_figure(request, &parsed, &result, None, FigureLayout::Answer)
}

/// The paper's Figure 1 for a request: the W_F,1 and W_F,2 its vehicles were weighted with
/// (a named profile's, a site profile's as computed, or a custom weighting), as SVG.
pub(crate) fn weightings_figure(
    request: &TviRequest,
    sources: ProfileSources<'_>,
    limits: RequestLimits,
) -> Result<String, ApiError> {
    let (parsed, _) = assess(request, sources, limits)?;
    let name = match &parsed.weighting {
        WeightingChoice::Profile(profile) => format!("{}@{}", profile.id, profile.version),
        WeightingChoice::Site { profile, .. } => format!("site@{}", profile.version),
        WeightingChoice::Custom(_) => "custom".to_string(),
    };
    svg::render_svg(&svg::profile_weightings(
        &name,
        parsed.weighting.weighting(),
    ))
    .map_err(|e| ApiError::Internal(format!("drawing the figure: {e}")))
}

/// The report's figure draws at most this many vehicles: the reference and the quietest and
/// loudest by TVI_1 (10,000 vehicles' spectra made most of a 115 MB report, and no figure anyone
/// can read); the whole figure is the `Accept: image/svg+xml` answer.
pub(crate) const REPORT_FIGURE_VEHICLES: usize = 25;

/// The vehicles the report's figure draws, in the request's order, when not all of them.
fn report_figure_vehicles(request: &TviRequest, result: &AssessmentResult) -> Option<Vec<usize>> {
    let order = &result.ranking.vibration;
    if order.len() <= REPORT_FIGURE_VEHICLES {
        return None;
    }
    let reference = request
        .reference_vehicle
        .as_deref()
        .map(crate::api::input::identifier::canonical)
        .and_then(|id| {
            (request.vehicles.iter())
                .position(|v| crate::api::input::identifier::canonical(&v.id) == id)
        })
        .unwrap_or(0);
    let quietest = (REPORT_FIGURE_VEHICLES - 1) / 2;
    let loudest = REPORT_FIGURE_VEHICLES - 1 - quietest;
    let mut chosen: Vec<usize> = order[..quietest]
        .iter()
        .chain(&order[order.len() - loudest..])
        .copied()
        .chain([reference])
        .collect();
    chosen.sort_unstable();
    chosen.dedup();
    Some(chosen)
}

/// The answer's figure has its panels side by side; the report's stacks them to be read in
/// print.
#[derive(Clone, Copy)]
enum FigureLayout {
    Answer,
    Report,
}

fn draw_figure(
    request: &TviRequest,
    parsed: &ParsedTviRequest<'_>,
    result: &AssessmentResult,
    only: Option<&[usize]>,
    layout: FigureLayout,
) -> Result<String, ApiError> {
    let render = match layout {
        FigureLayout::Answer => svg::render_svg,
        FigureLayout::Report => svg::render_svg_stacked,
    };
    let drawn = |i: &usize| only.is_none_or(|only| only.binary_search(i).is_ok());
    let vehicles: Vec<_> = (request.vehicles.iter().zip(&result.vehicles))
        .enumerate()
        .filter(|(i, _)| drawn(i))
        .map(|(_, (given, assessed))| (given.id.clone(), assessed.force_density.clone()))
        .collect();
    render(&svg::weighted_force_densities(
        &vehicles,
        parsed.weighting.weighting(),
    ))
    .map_err(|e| ApiError::Internal(format!("drawing the figure: {e}")))
}

/// The printable report of a request: the full answer (with `notes`, those of a CSV body), its
/// profile's provenance and the figure, all from one assessment.
pub fn report(
    request: &TviRequest,
    sources: ProfileSources<'_>,
    limits: RequestLimits,
    canonical: &CanonicalRequest,
    notes: Vec<String>,
) -> Result<String, ApiError> {
    let (parsed, result) = assess(request, sources, limits)?;
    let figure_vehicles = report_figure_vehicles(request, &result);
    let figure_svg = draw_figure(
        request,
        &parsed,
        &result,
        figure_vehicles.as_deref(),
        FigureLayout::Report,
    )?;
    let figure_note = figure_vehicles.map(|drawn| {
        format!(
            "{} of the {} vehicles are drawn: the reference and the quietest and loudest by \
             TVI_1; the figure of every vehicle is the answer to the same request with \
             `Accept: image/svg+xml`.",
            drawn.len(),
            request.vehicles.len()
        )
    });
    let profile = ProfileDescription::of(&parsed.weighting);
    let mut response = tvi_response(request, &parsed, result);
    response.notes.extend(notes);
    Ok(tvi_report(&TviReport {
        request,
        response: &response,
        profile: &profile,
        figure_svg: &figure_svg,
        figure_note: figure_note.as_deref(),
        canonical,
        computed_at: std::time::SystemTime::now(),
    }))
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
pub(crate) fn compute_json_with_detail(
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
pub(crate) fn may_need_models(request: &TviRequest) -> bool {
    request.site.is_some() || request.vehicles.iter().any(|v| v.model.is_some())
}

/// Whether answering `request` as `format` is cheap by construction, so that it may skip the
/// worker pool: levels and transfer mobilities given as spectra (no model, no time history to
/// filter, no hammer impacts to regress) and no figure (or report with figures) to draw. Its cost is then proportional
/// to its (small) body; anything else waits for a worker like every other computation.
pub(crate) fn is_cheap_by_construction(request: &TviRequest, format: AnswerFormat) -> bool {
    let measured_as_spectra = |m: &crate::api::input::measurements::Measurement| {
        m.velocity_time_history.is_none() && m.point_transfer_mobilities.is_none()
    };
    !matches!(format, AnswerFormat::Svg | AnswerFormat::Html)
        && !may_need_models(request)
        && request
            .vehicles
            .iter()
            .flat_map(|v| v.measurements.iter().flatten())
            .all(measured_as_spectra)
}

/// A `POST /tvi` body as it came: JSON, or CSV (with where its parts came from, for errors).
pub(crate) enum TviInput {
    Json(Box<TviRequest>),
    Csv(Box<CsvRequest>),
}

impl TviInput {
    /// Parses a body; a CSV body takes its options from the query.
    pub fn parse(body: &[u8], csv: bool, query: &TviQuery) -> Result<Self, ApiError> {
        if csv {
            parse_csv_request(body, query).map(|csv| TviInput::Csv(Box::new(csv)))
        } else {
            parse_json_of(body, JSON_OR_CSV_BODY).map(|request| TviInput::Json(Box::new(request)))
        }
    }

    pub fn request(&self) -> &TviRequest {
        match self {
            TviInput::Json(request) => request,
            TviInput::Csv(csv) => &csv.request,
        }
    }

    /// [`answer`] for this input: errors of a CSV body point at its lines, and what was left out
    /// of it is noted.
    pub fn answer(
        &self,
        sources: ProfileSources<'_>,
        limits: RequestLimits,
        query_detail: Option<Detail>,
    ) -> Result<TviAnswer, ApiError> {
        let answer = answer(self.request(), sources, limits, query_detail)
            .map_err(|error| self.locate(error))?;
        Ok(match self {
            TviInput::Json(_) => answer,
            TviInput::Csv(csv) => answer.with_notes(csv.notes.clone()),
        })
    }

    /// Writes the answer in `format`: JSON, the CSV ranking table, the SVG figure, or the HTML
    /// report, which names the request by `canonical` (the one path of the server and of
    /// `tvi-service compute`).
    pub fn respond(
        &self,
        format: AnswerFormat,
        sources: ProfileSources<'_>,
        limits: RequestLimits,
        query: &TviQuery,
        canonical: Option<&CanonicalRequest>,
        out: &mut impl std::io::Write,
    ) -> Result<(), ApiError> {
        let query_detail = query.detail;
        let written = match format {
            AnswerFormat::Html => {
                let canonical = canonical.ok_or_else(|| {
                    ApiError::Internal("a report without its canonical request".into())
                })?;
                let notes = match self {
                    TviInput::Json(_) => Vec::new(),
                    TviInput::Csv(csv) => csv.notes.clone(),
                };
                let html = report(self.request(), sources, limits, canonical, notes)
                    .map_err(|e| self.locate(e))?;
                out.write_all(html.as_bytes())
            }
            AnswerFormat::Svg => {
                let svg = match query.figure.unwrap_or_default() {
                    Figure::ForceDensities => figure(self.request(), sources, limits),
                    Figure::Weightings => weightings_figure(self.request(), sources, limits),
                }
                .map_err(|e| self.locate(e))?;
                out.write_all(svg.as_bytes())
            }
            AnswerFormat::Json => {
                let answer = self.answer(sources, limits, query_detail)?;
                serde_json::to_writer(out, &answer).map_err(std::io::Error::from)
            }
            AnswerFormat::Csv => {
                let answer = self.answer(sources, limits, query_detail)?;
                out.write_all(tvi_ranking_csv(&answer).as_bytes())
            }
        };
        written.map_err(|e| ApiError::Internal(format!("writing the response: {e}")))
    }

    fn locate(&self, error: ApiError) -> ApiError {
        match self {
            TviInput::Json(_) => error,
            TviInput::Csv(csv) => csv.locate(error),
        }
    }
}
