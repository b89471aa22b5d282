//! The `POST /transfer-mobility/predict` use case: a site through the track–ground model.

use num_complex::Complex64;

use crate::domain::bands::Band;
use crate::domain::profile::{SITE_MODEL_VERSION, profile_bands};
use crate::domain::track_ground::{DeadlinePassed, Discretisation, Site};
use crate::model_cache::ModelCache;

use crate::api::http::body::json_to_json;
use crate::api::http::limits::ModelBudget;
use crate::api::http::problem::{ApiError, FieldError};
use crate::api::input::prediction::dto::{
    DistanceMobility, ParametersUsed, PredictRequest, PredictResponse, Receptance,
};
use crate::api::input::site::parse as site;
use crate::api::input::spectrum::Spectrum;
use crate::api::tvi::parse::Parser;

/// Most receiver distances in one request.
pub const MAX_DISTANCES: usize = 10;

struct ParsedPredict {
    site: Site,
    bands: Vec<Band>,
    averaging: crate::domain::track_ground::BandAveraging,
    used: ParametersUsed,
}

fn parse(request: &PredictRequest) -> Result<ParsedPredict, ApiError> {
    let mut parser = Parser::default();
    let track = site::track(&mut parser, request.track.as_ref(), "/track");
    let ground = site::ground(&mut parser, request.ground.as_ref(), "/ground");
    let averaging = site::averaging(
        &mut parser,
        request.band_averaging,
        request.frequencies_per_band,
        "/",
    );
    if request.distances_m.is_empty() || request.distances_m.len() > MAX_DISTANCES {
        parser.error(
            "/distances_m",
            format!(
                "give 1 to {MAX_DISTANCES} distances, got {}",
                request.distances_m.len()
            ),
        );
    }
    for (i, &d) in request.distances_m.iter().take(MAX_DISTANCES).enumerate() {
        let pointer = format!("/distances_m/{i}");
        if site::receiver_distance(&mut parser, d, &pointer).is_some()
            && request.distances_m[..i].contains(&d)
        {
            parser.error(pointer, format!("{d} m is listed twice"));
        }
    }
    let bands = match &request.bands_hz {
        None => profile_bands(),
        Some(list) => {
            if list.is_empty() {
                parser.error("/bands_hz", "list at least one band, or leave it out");
            }
            let mut bands = Vec::new();
            for (i, &f) in list.iter().enumerate() {
                match Band::from_frequency(f) {
                    Ok(band) if bands.contains(&band) => {
                        parser.error(format!("/bands_hz/{i}"), format!("{band} is listed twice"))
                    }
                    Ok(band) => bands.push(band),
                    Err(error) => parser.error(format!("/bands_hz/{i}"), error.to_string()),
                }
            }
            bands.sort();
            bands
        }
    };
    let coupling = site::coupling(&mut parser, track.as_ref(), request.coupling, "/coupling");
    let parsed = match (track, ground, averaging) {
        (Some(track), Some(ground), Some(averaging)) => {
            let (band_averaging, frequencies_per_band) = site::averaging_echo(averaging);
            Some(ParsedPredict {
                used: ParametersUsed {
                    track: site::track_echo(&track),
                    ground: site::ground_echo(&ground),
                    distances_m: request.distances_m.clone(),
                    bands_hz: bands.iter().map(|b| b.nominal_hz()).collect(),
                    band_averaging,
                    frequencies_per_band,
                    coupling: site::coupling_echo(coupling),
                },
                site: Site {
                    track,
                    ground,
                    coupling,
                },
                bands,
                averaging,
            })
        }
        _ => None,
    };
    parser.finish(parsed)
}

fn receptance(frequency_hz: f64, value: Complex64) -> Receptance {
    Receptance {
        frequency_hz,
        real_m_per_n: value.re,
        imaginary_m_per_n: value.im,
        magnitude_m_per_n: value.norm(),
        phase_deg: value.arg().to_degrees(),
    }
}

fn run(parsed: &ParsedPredict, budget: &ModelBudget) -> Result<PredictResponse, ApiError> {
    let distances = &parsed.used.distances_m;
    let prediction = parsed
        .site
        .predict(
            &parsed.bands,
            distances,
            parsed.averaging,
            &Discretisation::default(),
            budget.threads,
            budget.deadline(),
        )
        .map_err(|DeadlinePassed| budget.timeout())?;
    // Never a null in a 200: a level the model could not make finite is an error, not cached.
    let bad: Vec<String> = prediction
        .band_levels
        .iter()
        .filter(|(_, levels)| levels.iter().any(|l| !l.is_finite()))
        .map(|(band, _)| band.to_string())
        .collect();
    if !bad.is_empty() {
        return Err(ApiError::invalid(vec![FieldError::new(
            "",
            format!("the model gives no finite TM_L at {}", bad.join(", ")),
        )]));
    }
    let transfer_mobilities = distances
        .iter()
        .enumerate()
        .map(|(d, &distance_m)| DistanceMobility {
            distance_m,
            line_transfer_mobility: Spectrum {
                frequencies_hz: prediction
                    .band_levels
                    .iter()
                    .map(|(b, _)| b.nominal_hz())
                    .collect(),
                levels_db: prediction.band_levels.iter().map(|(_, l)| l[d]).collect(),
                reference: Some("1 (m/s)/(N/m^0.5)".into()),
            },
        })
        .collect();
    let track_receptance = prediction
        .responses
        .iter()
        .map(|r| Some(receptance(r.frequency_hz, r.rail_receptance_m_per_n?)))
        .collect();
    Ok(PredictResponse {
        transfer_mobilities,
        track_receptance,
        parameters_used: parsed.used.clone(),
        converged: prediction.responses.iter().all(|r| r.converged),
        unconverged_frequencies_hz: prediction
            .responses
            .iter()
            .filter(|r| !r.converged)
            .map(|r| r.frequency_hz)
            .collect(),
        computation_time_ms: prediction.computation_time.as_secs_f64() * 1e3,
        cached: false,
        model_version: SITE_MODEL_VERSION,
    })
}

fn estimated_seconds(parsed: &ParsedPredict) -> f64 {
    parsed.site.estimated_seconds(
        &parsed.bands,
        &parsed.used.distances_m,
        parsed.averaging,
        &Discretisation::default(),
    )
}

fn cache_key(parsed: &ParsedPredict) -> String {
    serde_json::to_string(&parsed.used).expect("parameters serialise")
}

/// The single-thread seconds `request` would cost now: none when its answer is cached (or it
/// does not parse, which its computation reports).
pub fn uncached_seconds(request: &PredictRequest, cache: &ModelCache) -> f64 {
    match parse(request) {
        Ok(parsed) if !cache.has_prediction(&cache_key(&parsed)) => estimated_seconds(&parsed),
        _ => 0.0,
    }
}

/// Parses and computes a request, or answers it from the cache. A request estimated not to
/// finish within its budget is refused before any work (422 when it could not even on an idle
/// machine, 503 behind the work admitted before it); one that passes its deadline anyway stops
/// at its next frequency (503 timeout).
pub fn compute(
    request: &PredictRequest,
    cache: &ModelCache,
    budget: &ModelBudget,
) -> Result<PredictResponse, ApiError> {
    let parsed = parse(request)?;
    let key = cache_key(&parsed);
    let estimate = if cache.has_prediction(&key) {
        0.0
    } else {
        estimated_seconds(&parsed)
    };
    let claim = budget
        .admit(estimate)
        .map_err(|refusal| refusal.at("", |reason| reason))?;
    let (answer, hit) = cache.prediction(key, || run(&parsed, budget))?;
    if !hit {
        claim.completed();
    }
    let mut answer = (*answer).clone();
    answer.cached = hit;
    Ok(answer)
}

pub fn compute_json(
    body: &[u8],
    cache: &ModelCache,
    budget: &ModelBudget,
) -> Result<Vec<u8>, ApiError> {
    json_to_json(body, |request: &PredictRequest| {
        compute(request, cache, budget)
    })
}
