//! Line transfer mobilities and receptances predicted by the track–ground model, through the
//! cache, within the request's budget.

use crate::api::http::limits::{ModelWorkAnswer, RefusalAnswer};
use crate::api::http::problem::ApiError;
use crate::api::http::problem::FieldError;
use crate::api::input::prediction::dto::DistanceMobility;
use crate::api::input::prediction::dto::PredictRequest;
use crate::api::input::prediction::dto::PredictResponse;
use crate::api::input::prediction::dto::Receptance;
use crate::api::input::prediction::parse::{ParsedPredict, parse};
use crate::api::input::spectrum::Spectrum;
use crate::domain::profile::SITE_MODEL_VERSION;
use crate::domain::track_ground::DeadlinePassed;
use crate::domain::track_ground::{Discretisation, Prediction};
use crate::machinery::model_budget::ModelBudget;
use crate::machinery::model_cache::ModelCache;
use num_complex::Complex64;

fn receptance(frequency_hz: f64, value: Complex64) -> Receptance {
    Receptance {
        frequency_hz,
        real_m_per_n: value.re,
        imaginary_m_per_n: value.im,
        magnitude_m_per_n: value.norm(),
        phase_deg: value.arg().to_degrees(),
    }
}

/// The model's prediction for the site, or why there is none: a deadline passed, or a level the
/// model could not make finite (an error, not cached).
fn run(parsed: &ParsedPredict, budget: &ModelBudget) -> Result<Prediction, ApiError> {
    let prediction = parsed
        .site
        .predict(
            &parsed.bands,
            &parsed.used.distances_m,
            parsed.averaging,
            &Discretisation::default(),
            budget.threads,
            budget.deadline(),
        )
        .map_err(|DeadlinePassed| budget.timeout())?;
    // Never a null in a 200.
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
    Ok(prediction)
}

/// The answer to `parsed` from the model's `prediction` of its site.
fn answer(parsed: &ParsedPredict, prediction: &Prediction, cached: bool) -> PredictResponse {
    let distances = &parsed.used.distances_m;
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
    PredictResponse {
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
        cached,
        model_version: SITE_MODEL_VERSION,
    }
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
pub(crate) fn uncached_seconds(request: &PredictRequest, cache: &ModelCache) -> f64 {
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
    let (prediction, hit) = cache.prediction(key, || run(&parsed, budget))?;
    if !hit {
        claim.completed();
    }
    Ok(answer(&parsed, &prediction, hit))
}
