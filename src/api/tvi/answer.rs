//! The answer of `POST /tvi` from its assessment (summary or full), and its assessment errors at
//! the vehicles' pointers.

use crate::domain::assessment::uncertainty::Interval;
use crate::domain::assessment::{AssessmentResult, Confidence, ForceDensitySource};
use crate::domain::indicator::{Indicator, PerIndicator};
use crate::domain::profile::WeightingProfile;

use crate::api::http::problem::ApiError;
use crate::api::input::assessment::Classes;
use crate::api::input::assessment::warning;
use crate::api::input::assessment::{class, vehicles_assessment_error};
use crate::api::input::spectrum::nominal_hz;
use crate::api::input::spectrum::spectrum;
use crate::api::tvi::dto::request::TviRequest;
use crate::api::tvi::dto::response as out;
use crate::api::tvi::models::{ParsedTviRequest, WeightingChoice};
use crate::api::tvi::transposition_answer::transposition_answer;
use crate::domain::assessment::AssessmentError;
use crate::domain::assessment::VehicleResult;
use crate::domain::bands::Band;

fn interval(interval: &Option<Interval>) -> Option<[f64; 2]> {
    interval.as_ref().and_then(|i| i.as_ref().ok().copied())
}

fn interval_reason(interval: &Option<Interval>) -> Option<String> {
    match interval {
        None => Some("the reference vehicle itself".into()),
        Some(Err(reason)) => Some(reason.to_string()),
        Some(Ok(_)) => None,
    }
}

fn confidence(confidence: Confidence) -> out::Confidence {
    match confidence {
        Confidence::Reference => out::Confidence::Reference,
        Confidence::BeyondThreshold => out::Confidence::BeyondThreshold,
        Confidence::WithinComparable => out::Confidence::WithinComparable,
        Confidence::StraddlesBoundary => out::Confidence::StraddlesBoundary,
        Confidence::Undetermined => out::Confidence::Undetermined,
    }
}

fn profile_ref(choice: &WeightingChoice<'_>) -> out::ProfileRef {
    match choice {
        WeightingChoice::Profile(WeightingProfile { id, version, .. }) => out::ProfileRef {
            id: id.to_string(),
            version: Some(*version),
            site: None,
        },
        WeightingChoice::Custom(_) => out::ProfileRef {
            id: "custom".into(),
            version: None,
            site: None,
        },
        WeightingChoice::Site { profile, echo } => out::ProfileRef {
            id: profile.id.to_string(),
            version: Some(profile.version),
            site: Some(echo.as_ref().clone()),
        },
    }
}

/// The summary (`detail: summary`) of a computed assessment.
pub(crate) fn tvi_summary(
    request: &TviRequest,
    parsed: &ParsedTviRequest<'_>,
    result: &AssessmentResult,
) -> out::TviSummary {
    let id = |index: usize| request.vehicles[index].id.clone();
    out::TviSummary {
        detail: out::SummaryDetail::Summary,
        profile: profile_ref(&parsed.weighting),
        reference_vehicle: id(parsed.choices.reference_vehicle),
        vehicles: result
            .vehicles
            .iter()
            .enumerate()
            .map(|(index, v)| out::VehicleSummary {
                id: id(index),
                label: request.vehicles[index].label.clone(),
                tvi: out::TviPair {
                    vibration_db: v.tvi_db.vibration,
                    noise_dba: v.tvi_db.noise,
                },
                delta_tvi: out::DeltaPair {
                    vibration_db: v.delta_tvi_db.vibration,
                    noise_db: v.delta_tvi_db.noise,
                },
                class: Classes {
                    vibration: class(v.class.vibration),
                    noise: class(v.class.noise),
                },
                rank: out::Ranks {
                    vibration: v.rank.vibration,
                    noise: v.rank.noise,
                },
            })
            .collect(),
        ranking: ranking(request, &result.ranking),
        notes: Vec::new(),
        transposed_to: parsed
            .transposition
            .as_ref()
            .map(|run| run.target_name.clone()),
    }
}

fn ranking(request: &TviRequest, ranking: &PerIndicator<Vec<usize>>) -> out::Ranking {
    let id = |index: usize| request.vehicles[index].id.clone();
    out::Ranking {
        vibration: ranking.vibration.iter().map(|&i| id(i)).collect(),
        noise: ranking.noise.iter().map(|&i| id(i)).collect(),
    }
}

/// The response for a computed assessment.
/// One vehicle's result in the full answer: the parsing's warnings about it first, then the
/// assessment's.
fn vehicle_result(
    request: &TviRequest,
    parsed: &ParsedTviRequest<'_>,
    index: usize,
    v: VehicleResult,
    bands_used: &PerIndicator<Vec<Band>>,
) -> out::VehicleResult {
    // Notes of the parse that point into this vehicle are its own (most requests have none).
    let vehicle_pointer = if parsed.notes.is_empty() {
        String::new()
    } else {
        format!("/vehicles/{index}/")
    };
    out::VehicleResult {
        id: request.vehicles[index].id.clone(),
        label: request.vehicles[index].label.clone(),
        force_density: spectrum(&v.force_density),
        measurement_count: match &parsed.vehicles[index].source {
            ForceDensitySource::Measurements(m) => m.len(),
            ForceDensitySource::Given(_) | ForceDensitySource::Predicted(_) => 0,
        },
        tvi: out::Tvi {
            vibration_db: v.tvi_db.vibration,
            noise_dba: v.tvi_db.noise,
            vibration_mean_db: v.uncertainty.tvi.vibration.mean,
            noise_mean_dba: v.uncertainty.tvi.noise.mean,
            vibration_std_db: v.uncertainty.tvi.vibration.std_dev,
            noise_std_db: v.uncertainty.tvi.noise.std_dev,
            count: v.uncertainty.tvi.vibration.count,
        },
        delta_tvi: out::DeltaTvi {
            vibration_db: v.delta_tvi_db.vibration,
            noise_db: v.delta_tvi_db.noise,
            vibration_ci95_db: interval(&v.uncertainty.delta_ci95_db.vibration),
            noise_ci95_db: interval(&v.uncertainty.delta_ci95_db.noise),
            vibration_ci95_reason: interval_reason(&v.uncertainty.delta_ci95_db.vibration),
            noise_ci95_reason: interval_reason(&v.uncertainty.delta_ci95_db.noise),
        },
        class: Classes {
            vibration: class(v.class.vibration),
            noise: class(v.class.noise),
        },
        confidence: out::Confidences {
            vibration: confidence(v.uncertainty.confidence.vibration),
            noise: confidence(v.uncertainty.confidence.noise),
        },
        force_density_statistics: Some(
            v.uncertainty
                .force_density
                .iter()
                .map(|(band, s)| out::BandStatistics {
                    frequency_hz: band.nominal_hz(),
                    mean_db: s.mean,
                    std_db: s.std_dev,
                    count: s.count,
                })
                .collect(),
        ),
        measurement_tvi: v
            .uncertainty
            .measurement_tvi_db
            .iter()
            .map(|t| out::MeasurementTvi {
                vibration_db: t.vibration,
                noise_dba: t.noise,
            })
            .collect(),
        rank: out::Ranks {
            vibration: v.rank.vibration,
            noise: v.rank.noise,
        },
        bands: out::PerIndicatorBandList {
            vibration: nominal_hz(&bands_used.vibration),
            noise: nominal_hz(&bands_used.noise),
        },
        warnings: parsed
            .notes
            .iter()
            .filter(|note| note.pointer.starts_with(&vehicle_pointer))
            .cloned()
            .chain(v.warnings.iter().flat_map(|w| warning(index, w)))
            .collect(),
        model_parameters: parsed.model_parameters[index].clone(),
    }
}

pub(crate) fn tvi_response(
    request: &TviRequest,
    parsed: &ParsedTviRequest<'_>,
    result: AssessmentResult,
) -> out::TviResponse {
    let id = |index: usize| request.vehicles[index].id.clone();
    let vehicles = result
        .vehicles
        .into_iter()
        .enumerate()
        .map(|(index, v)| vehicle_result(request, parsed, index, v, &result.bands_used))
        .collect();
    let bands_used = |indicator: Indicator| out::BandsUsed {
        used_hz: nominal_hz(result.bands_used.get(indicator)),
        left_out_hz: nominal_hz(result.bands_left_out.get(indicator)),
    };
    out::TviResponse {
        detail: out::ResponseDetail::Full,
        profile: profile_ref(&parsed.weighting),
        reference_vehicle: id(parsed.choices.reference_vehicle),
        band_policy: request.band_policy,
        mean: request.mean,
        thresholds_db: out::ThresholdsUsed {
            vibration: parsed.choices.thresholds.vibration.db(),
            noise: parsed.choices.thresholds.noise.db(),
        },
        bands: out::PerIndicatorBands {
            vibration: bands_used(Indicator::Vibration),
            noise: bands_used(Indicator::Noise),
        },
        vehicles,
        ranking_neighbours_distinguishable: out::NeighboursDistinguishable {
            vibration: result.distinguishable_from_next.vibration.clone(),
            noise: result.distinguishable_from_next.noise.clone(),
        },
        ranking: ranking(request, &result.ranking),
        notes: Vec::new(),
        transposition: parsed.transposition.as_ref().and_then(|run| {
            let as_measured = run.as_measured_result.as_ref()?;
            Some(transposition_answer(request, run, as_measured))
        }),
    }
}

/// An assessment error of `POST /tvi` as field errors.
pub(crate) fn assessment_error(
    error: AssessmentError,
    request: &TviRequest,
    parsed: &ParsedTviRequest<'_>,
) -> ApiError {
    let ids: Vec<&str> = request.vehicles.iter().map(|v| v.id.as_str()).collect();
    vehicles_assessment_error(error, &ids, &parsed.vehicles, parsed.weighting.weighting())
}
