//! Assessment options shared by `POST /tvi`, `/levels` and `/studies/robustness`: band policy,
//! mean, thresholds and classes; and the assessment's errors and warnings as the API reports them.

use crate::domain::readable::Readable;

/// `strict`: every band of the weighting's range must be present. `common`: all vehicles are
/// summed over the bands they all share within the range.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum BandPolicy {
    #[default]
    Strict,
    Common,
}

use crate::api::http::problem::ApiError;
use crate::api::http::problem::FieldError;
use crate::api::input::parser::Parser;
use crate::api::input::spectrum::nominal_hz;
use crate::api::input::warning as out;
use crate::domain::assessment::AssessmentError;
use crate::domain::assessment::ForceDensitySource;
use crate::domain::assessment::NonFinite;
use crate::domain::bands::Band;
use crate::domain::classification;
use crate::domain::classification::Threshold;
use crate::domain::indicator::Indicator;
use crate::domain::indicator::PerIndicator;
use crate::domain::profile::WeightingSet;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::domain::assessment;
use crate::domain::assessment::Vehicle;
use crate::domain::assessment::Warning;
use crate::domain::force_density::MeanKind;

/// How the force densities of several measurements of one vehicle are averaged per band.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum Mean {
    #[default]
    Arithmetic,
    Energetic,
}

/// Classification thresholds in dB, each finite and positive.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Thresholds {
    #[serde(default)]
    #[schema(example = 1.0)]
    pub vibration: Option<f64>,
    #[serde(default)]
    #[schema(example = 1.5)]
    pub noise: Option<f64>,
}

impl From<BandPolicy> for assessment::BandPolicy {
    fn from(policy: BandPolicy) -> Self {
        match policy {
            BandPolicy::Strict => assessment::BandPolicy::Strict,
            BandPolicy::Common => assessment::BandPolicy::Common,
        }
    }
}

impl From<Mean> for MeanKind {
    fn from(mean: Mean) -> Self {
        match mean {
            Mean::Arithmetic => MeanKind::Arithmetic,
            Mean::Energetic => MeanKind::Energetic,
        }
    }
}

/// `lower` if ΔTVI ≤ −t, `higher` if ΔTVI ≥ +t, else `comparable`; `reference` for the reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum Class {
    Reference,
    Lower,
    Comparable,
    Higher,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, ToSchema)]
pub struct Classes {
    pub vibration: Class,
    pub noise: Class,
}

pub fn class(class: classification::Class) -> Class {
    match class {
        classification::Class::Reference => Class::Reference,
        classification::Class::Lower => Class::Lower,
        classification::Class::Comparable => Class::Comparable,
        classification::Class::Higher => Class::Higher,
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

/// An assessment error as field errors at the vehicles of the request (`/vehicles/{i}`, by id),
/// weighted with `weighting`.
pub(crate) fn vehicles_assessment_error(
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
                    "velocity level at {} m but transfer mobility at {} m: L_v and TM_L must be for the same receiver",
                    Readable(*velocity_distance_m),
                    Readable(*transfer_mobility_distance_m)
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

impl Parser {
    /// `thresholds_db` with the defaults filled in (method §7: 1.0 and 1.5 dB).
    pub fn thresholds(&mut self, given: Option<Thresholds>) -> PerIndicator<Threshold> {
        let given = given.unwrap_or(Thresholds {
            vibration: None,
            noise: None,
        });
        PerIndicator {
            vibration: self.threshold(
                given.vibration,
                Threshold::VIBRATION_DEFAULT,
                "/thresholds_db/vibration",
            ),
            noise: self.threshold(
                given.noise,
                Threshold::NOISE_DEFAULT,
                "/thresholds_db/noise",
            ),
        }
    }

    fn threshold(&mut self, value: Option<f64>, default: Threshold, pointer: &str) -> Threshold {
        match value {
            None => default,
            Some(db) => Threshold::new(db).unwrap_or_else(|| {
                self.error(
                    pointer,
                    format!("must be a positive number of dB, got {}", Readable(db)),
                );
                default
            }),
        }
    }
}
