//! Domain results to API responses, and domain errors to field errors.

use crate::domain::assessment::uncertainty::Interval;
use crate::domain::assessment::{
    AssessmentError, AssessmentResult, Confidence, ForceDensitySource, NonFinite, Vehicle, Warning,
};
use crate::domain::bands::Band;
use crate::domain::building::CouplingSource;
use crate::domain::classification::Class;
use crate::domain::indicator::{Indicator, PerIndicator};
use crate::domain::profile::{WeightingProfile, WeightingSet};
use crate::domain::reference::{Quantity, Reference};
use crate::domain::spectrum::BandSpectrum;

use crate::api::catalogue::profile_dto::FloorCouplingSource;
use crate::api::http::problem::{ApiError, FieldError};
use crate::api::input::spectrum::Spectrum;
use crate::api::tvi::parse::{ParsedTviRequest, WeightingChoice};
use crate::api::tvi::request::TviRequest;
use crate::api::tvi::response as out;

pub fn nominal_hz(bands: &[Band]) -> Vec<f64> {
    bands.iter().map(|b| b.nominal_hz()).collect()
}

/// A spectrum re the canonical reference of its quantity, bands by nominal label.
pub fn spectrum<Q: Quantity>(spectrum: &BandSpectrum<Q>) -> Spectrum {
    spectrum_re(spectrum, Q::canonical_reference())
}

/// A spectrum re `reference`, bands by nominal label.
pub fn spectrum_re<Q: Quantity>(spectrum: &BandSpectrum<Q>, reference: Reference) -> Spectrum {
    let (frequencies_hz, levels_db) = spectrum
        .levels_re(reference)
        .map(|(b, l)| (b.nominal_hz(), l))
        .unzip();
    Spectrum {
        frequencies_hz,
        levels_db,
        reference: Some(reference.label.to_string()),
    }
}

pub fn floor_coupling_source(source: CouplingSource) -> FloorCouplingSource {
    match source {
        CouplingSource::Tabulated => FloorCouplingSource::Tabulated,
        CouplingSource::HeldFromLowestBand => FloorCouplingSource::HeldFromLowestBand,
        CouplingSource::HeldFromHighestBand => FloorCouplingSource::HeldFromHighestBand,
        CouplingSource::Given => FloorCouplingSource::Given,
    }
}

pub fn class(class: Class) -> out::Class {
    match class {
        Class::Reference => out::Class::Reference,
        Class::Lower => out::Class::Lower,
        Class::Comparable => out::Class::Comparable,
        Class::Higher => out::Class::Higher,
    }
}

fn range_text(set: &WeightingSet, indicator: Indicator) -> String {
    let bands: Vec<Band> = match indicator {
        Indicator::Vibration => set.vibration.bands().collect(),
        Indicator::Noise => set.noise.bands().collect(),
    };
    match (bands.first(), bands.last()) {
        (Some(first), Some(last)) => format!("{}–{} Hz", first.nominal_hz(), last.nominal_hz()),
        _ => "empty".to_string(),
    }
}

fn band_list(bands: &[Band]) -> String {
    bands
        .iter()
        .map(|b| b.nominal_hz().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The pointer to where a vehicle's force density comes from.
fn source_pointer(vehicles: &[Vehicle], vehicle: usize) -> String {
    match vehicles[vehicle].source {
        ForceDensitySource::Given(_) => format!("/vehicles/{vehicle}/force_density"),
        ForceDensitySource::Predicted(_) => format!("/vehicles/{vehicle}/model"),
        ForceDensitySource::Measurements(_) => format!("/vehicles/{vehicle}/measurements"),
    }
}

/// An assessment error of `POST /tvi` as field errors.
pub fn assessment_error(
    error: AssessmentError,
    request: &TviRequest,
    parsed: &ParsedTviRequest<'_>,
) -> ApiError {
    let ids: Vec<&str> = request.vehicles.iter().map(|v| v.id.as_str()).collect();
    vehicles_assessment_error(error, &ids, &parsed.vehicles, parsed.weighting.weighting())
}

/// An assessment error as field errors at the vehicles of the request (`/vehicles/{i}`, by id),
/// weighted with `weighting`.
pub fn vehicles_assessment_error(
    error: AssessmentError,
    ids: &[&str],
    vehicles: &[Vehicle],
    weighting: &WeightingSet,
) -> ApiError {
    let source_pointer = |vehicle: usize| source_pointer(vehicles, vehicle);
    let range_text = |indicator: Indicator| range_text(weighting, indicator);
    let fields = match error {
        AssessmentError::MissingBands(missing) => missing
            .into_iter()
            .map(|m| {
                FieldError::new(
                    source_pointer(m.vehicle),
                    format!(
                        "vehicle \"{}\" lacks bands of the {} range ({}): {} Hz; give them, or use band_policy \"common\"",
                        ids[m.vehicle],
                        m.indicator.name(),
                        range_text(m.indicator),
                        band_list(&m.bands)
                    ),
                )
            })
            .collect(),
        AssessmentError::NoCommonBands(indicator) => vec![FieldError::new(
            "/vehicles",
            format!(
                "no band of the {} range ({}) is shared by all vehicles' force densities",
                indicator.name(),
                range_text(indicator)
            ),
        )],
        AssessmentError::NonFinite(places) => places
            .into_iter()
            .map(|place| match place {
                NonFinite::ForceDensity { vehicle, measurement: Some(m), band } => FieldError::new(
                    format!("/vehicles/{vehicle}/measurements/{m}"),
                    format!("the force density at {band} is not a finite number; check the levels"),
                ),
                NonFinite::ForceDensity { vehicle, measurement: None, band } => FieldError::new(
                    source_pointer(vehicle),
                    format!("the mean force density at {band} is not a finite number; check the levels"),
                ),
                NonFinite::Indicator { vehicle, indicator } => FieldError::new(
                    source_pointer(vehicle),
                    format!("the {} indicator or its difference is not a finite number; check the levels", indicator.name()),
                ),
            })
            .collect(),
    };
    ApiError::invalid(fields)
}

pub fn warning(vehicle: usize, warning: &Warning) -> Vec<out::Warning> {
    let make = |code: &str, pointer: String, what: &str, bands: &[Band]| out::Warning {
        code: code.into(),
        pointer,
        detail: format!("{what}: {} Hz", band_list(bands)),
        bands_hz: nominal_hz(bands),
    };
    match warning {
        Warning::UnpairedBands {
            measurement,
            velocity_only,
            transfer_mobility_only,
        } => {
            let pointer = format!("/vehicles/{vehicle}/measurements/{measurement}");
            [
                (
                    "velocity_level",
                    "bands without transfer mobility, left out of this measurement's force density",
                    velocity_only,
                ),
                (
                    "transfer_mobility",
                    "bands without velocity level, left out of this measurement's force density",
                    transfer_mobility_only,
                ),
            ]
            .into_iter()
            .filter(|(_, _, bands)| !bands.is_empty())
            .map(|(field, what, bands)| {
                make("unpaired_bands", format!("{pointer}/{field}"), what, bands)
            })
            .collect()
        }
        Warning::ForceDensityOutlier {
            measurement,
            band,
            level_db,
            others_mean_db,
            others_std_db,
        } => {
            vec![out::Warning {
                code: "force_density_outlier".into(),
                pointer: format!("/vehicles/{vehicle}/measurements/{measurement}"),
                detail: format!(
                    "force density {level_db:.1} dB at {band} lies outside the 3σ (99.73 %) prediction interval of the other measurements: mean {others_mean_db:.1} dB, s = {others_std_db:.2} dB"
                ),
                bands_hz: vec![band.nominal_hz()],
            }]
        }
        Warning::DistanceMismatch {
            measurement,
            velocity_distance_m,
            transfer_mobility_distance_m,
        } => {
            vec![out::Warning {
                code: "distance_mismatch".into(),
                pointer: format!("/vehicles/{vehicle}/measurements/{measurement}"),
                detail: format!(
                    "velocity level at {velocity_distance_m} m but transfer mobility at {transfer_mobility_distance_m} m: L_v and TM_L must be for the same receiver"
                ),
                bands_hz: Vec::new(),
            }]
        }
        Warning::BelowNoiseFloor { measurement, bands } => vec![make(
            "below_noise_floor",
            format!("/vehicles/{vehicle}/measurements/{measurement}/transfer_mobility"),
            "transfer mobility below the given noise floor",
            bands,
        )],
        Warning::BandsNotInEveryMeasurement { bands } => vec![make(
            "bands_not_in_every_measurement",
            format!("/vehicles/{vehicle}/measurements"),
            "bands some measurements lack, left out of the vehicle's mean force density",
            bands,
        )],
    }
}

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
pub fn tvi_summary(
    request: &TviRequest,
    parsed: &ParsedTviRequest<'_>,
    result: &AssessmentResult,
) -> out::TviSummary {
    let id = |index: usize| request.vehicles[index].id.clone();
    out::TviSummary {
        detail: out::SummaryDetail::Summary,
        profile: profile_ref(&parsed.weighting),
        reference_vehicle: id(parsed.reference_vehicle),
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
                class: out::Classes {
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
pub fn tvi_response(
    request: &TviRequest,
    parsed: &ParsedTviRequest<'_>,
    result: AssessmentResult,
) -> out::TviResponse {
    let id = |index: usize| request.vehicles[index].id.clone();
    let vehicles = result
        .vehicles
        .into_iter()
        .enumerate()
        .map(|(index, v)| out::VehicleResult {
            id: id(index),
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
            class: out::Classes {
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
                vibration: nominal_hz(&result.bands_used.vibration),
                noise: nominal_hz(&result.bands_used.noise),
            },
            warnings: parsed
                .notes
                .iter()
                .filter(|note| note.pointer.starts_with(&format!("/vehicles/{index}/")))
                .map(|note| out::Warning {
                    code: note.code.clone(),
                    pointer: note.pointer.clone(),
                    detail: note.detail.clone(),
                    bands_hz: note.bands_hz.clone(),
                })
                .chain(v.warnings.iter().flat_map(|w| warning(index, w)))
                .collect(),
            model_parameters: parsed.model_parameters[index].clone(),
        })
        .collect();
    let bands_used = |indicator: Indicator| out::BandsUsed {
        used_hz: nominal_hz(result.bands_used.get(indicator)),
        left_out_hz: nominal_hz(result.bands_left_out.get(indicator)),
    };
    out::TviResponse {
        detail: out::ResponseDetail::Full,
        profile: profile_ref(&parsed.weighting),
        reference_vehicle: id(parsed.reference_vehicle),
        band_policy: request.band_policy,
        mean: request.mean,
        thresholds_db: out::ThresholdsUsed {
            vibration: parsed.thresholds.vibration.db(),
            noise: parsed.thresholds.noise.db(),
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
    }
}
