//! The body `POST /tvi` answers with.

use std::collections::BTreeMap;

use crate::api::input::ground_identification::dto::SiteIdentification;
use crate::api::input::site::dto::{CouplingInput, GroundInput, TrackInput};
use crate::api::input::vehicle_model::dto::VehicleModelUsed;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::api::input::site::dto::SiteInput;

use crate::api::input::assessment::BandPolicy;
use crate::api::input::assessment::Classes;
use crate::api::input::assessment::Mean;
use crate::api::input::spectrum::Spectrum;
use crate::api::input::warning::Warning;
use crate::api::tvi::dto::request::Detail;

/// The answer of `POST /tvi`: a TviResponse (`detail` full or standard) or a TviSummary (`detail` summary).
#[derive(Clone, Debug, Serialize, ToSchema)]
#[serde(untagged)]
pub enum TviAnswer {
    Response(Box<TviResponse>),
    Summary(Box<TviSummary>),
}

impl TviAnswer {
    /// Adds notes on the input.
    pub(crate) fn with_notes(mut self, notes: Vec<String>) -> Self {
        match &mut self {
            TviAnswer::Response(response) => response.notes.extend(notes),
            TviAnswer::Summary(summary) => summary.notes.extend(notes),
        }
        self
    }
}

/// What `detail: summary` answers: the classification and ranking without the spectra,
/// statistics and intervals.
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct TviSummary {
    /// Always `summary`.
    pub detail: SummaryDetail,
    pub profile: ProfileRef,
    pub reference_vehicle: String,
    /// In request order.
    pub vehicles: Vec<VehicleSummary>,
    pub ranking: Ranking,
    /// Notes on the input, such as CSV rows left out with `outside_bands=ignore`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
    /// With `transposition`: where the force densities were transposed to (`nominal`, a site
    /// id or `described`); the TVIs, classes and ranks are the transposed ones.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transposed_to: Option<String>,
}

/// The `detail` of a summary.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum SummaryDetail {
    #[default]
    Summary,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct VehicleSummary {
    pub id: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    pub tvi: TviPair,
    pub delta_tvi: DeltaPair,
    pub class: Classes,
    pub rank: Ranks,
}

impl From<&VehicleResult> for VehicleSummary {
    fn from(vehicle: &VehicleResult) -> Self {
        VehicleSummary {
            id: vehicle.id.clone(),
            label: vehicle.label.clone(),
            tvi: TviPair {
                vibration_db: vehicle.tvi.vibration_db,
                noise_dba: vehicle.tvi.noise_dba,
            },
            delta_tvi: DeltaPair {
                vibration_db: vehicle.delta_tvi.vibration_db,
                noise_db: vehicle.delta_tvi.noise_db,
            },
            class: vehicle.class,
            rank: vehicle.rank,
        }
    }
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, ToSchema)]
pub struct TviPair {
    /// TVI_1, dB(W_m) re 5e-8 m/s.
    pub vibration_db: f64,
    /// TVI_2, dB(A) re 2e-5 Pa.
    pub noise_dba: f64,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, ToSchema)]
pub struct DeltaPair {
    pub vibration_db: f64,
    pub noise_db: f64,
}

/// The `detail` of a full answer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum ResponseDetail {
    Standard,
    Full,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct TviResponse {
    /// `full`, or `standard` (without `force_density_statistics`).
    pub detail: ResponseDetail,
    pub profile: ProfileRef,
    /// Id of the reference vehicle.
    pub reference_vehicle: String,
    pub band_policy: BandPolicy,
    pub mean: Mean,
    /// Thresholds the classes were decided with.
    pub thresholds_db: ThresholdsUsed,
    /// Bands each indicator was summed over, and those of the weighting's range left out.
    pub bands: PerIndicatorBands,
    /// In request order.
    pub vehicles: Vec<VehicleResult>,
    /// Vehicle ids by ascending TVI (quietest first).
    pub ranking: Ranking,
    /// For each pair of neighbours in `ranking` (entry i: `ranking[i]` and `ranking[i+1]`),
    /// whether the 95 % Welch interval of their difference in mean per-measurement TVI excludes
    /// 0; null when either has fewer than two measurements.
    pub ranking_neighbours_distinguishable: NeighboursDistinguishable,
    /// Notes on the input, such as CSV rows left out with `outside_bands=ignore`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
    /// With `transposition`: the target, the sites (grounds identified), and per measured
    /// vehicle its corrections and TVIs as measured; the TVIs, classes and ranks above are the
    /// transposed ones.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transposition: Option<TranspositionAnswer>,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct NeighboursDistinguishable {
    pub vibration: Vec<Option<bool>>,
    pub noise: Vec<Option<bool>>,
}

/// The weighting profile used.
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct ProfileRef {
    /// `nominal`, `custom` for weighting supplied in the request, or `site` for a site profile
    /// (its version is that of site profiles: the track–ground model's defaults and the W_m
    /// convention's, 3 since the W_m curve became the default).
    #[schema(example = "nominal")]
    pub id: String,
    /// Version of a named profile; absent for `custom`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(example = 1)]
    pub version: Option<u32>,
    /// For `site`: every parameter of the site as used, defaults filled in.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub site: Option<SiteInput>,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, ToSchema)]
pub struct ThresholdsUsed {
    pub vibration: f64,
    pub noise: f64,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct PerIndicatorBands {
    pub vibration: BandsUsed,
    pub noise: BandsUsed,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct BandsUsed {
    /// Nominal band centres the indicator was summed over.
    pub used_hz: Vec<f64>,
    /// Bands of the weighting's range left out (only under `band_policy: common`).
    pub left_out_hz: Vec<f64>,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct VehicleResult {
    pub id: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    /// The vehicle's force density: mean over its measurements, or as given.
    pub force_density: Spectrum,
    /// Number of measurements the force density is the mean of (0 when given directly).
    pub measurement_count: usize,
    pub tvi: Tvi,
    pub delta_tvi: DeltaTvi,
    pub class: Classes,
    /// Whether the 95 % interval of ΔTVI lies beyond the threshold, within the comparable band
    /// or straddles a boundary.
    pub confidence: Confidences,
    pub rank: Ranks,
    /// Band centres each indicator was summed over.
    pub bands: PerIndicatorBandList,
    /// Per band: mean, sample standard deviation and count of the measurements' force densities
    /// (empty for a force density given directly); absent with `detail: standard`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force_density_statistics: Option<Vec<BandStatistics>>,
    /// TVIs of each measurement, in request order (empty for a force density given directly).
    pub measurement_tvi: Vec<MeasurementTvi>,
    /// What a careful engineer should know; never a silent change.
    pub warnings: Vec<Warning>,
    /// For a `model` vehicle: every parameter its force density was predicted with.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_parameters: Option<crate::api::input::vehicle_model::dto::VehicleModelUsed>,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, ToSchema)]
pub struct BandStatistics {
    pub frequency_hz: f64,
    pub mean_db: f64,
    /// Sample standard deviation (n − 1); null for one measurement.
    pub std_db: Option<f64>,
    pub count: usize,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, ToSchema)]
pub struct MeasurementTvi {
    pub vibration_db: f64,
    pub noise_dba: f64,
}

/// Where the interval of ΔTVI lies: `reference`, `beyond_threshold` (surely lower or higher),
/// `within_comparable` (surely comparable), `straddles_boundary`, or `undetermined` (no interval).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Confidence {
    Reference,
    BeyondThreshold,
    WithinComparable,
    StraddlesBoundary,
    Undetermined,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, ToSchema)]
pub struct Confidences {
    pub vibration: Confidence,
    pub noise: Confidence,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, ToSchema)]
pub struct Tvi {
    /// TVI_1 of the vehicle's (mean) force density, in dB(W_m) re 5e-8 m/s.
    #[schema(example = 51.6)]
    pub vibration_db: f64,
    /// TVI_2 of the vehicle's (mean) force density, in dB(A) re 2e-5 Pa.
    #[schema(example = 46.1)]
    pub noise_dba: f64,
    /// Mean of the per-measurement TVI_1 (equal to `vibration_db` for one measurement).
    pub vibration_mean_db: f64,
    /// Mean of the per-measurement TVI_2.
    pub noise_mean_dba: f64,
    /// Sample standard deviation (n − 1) of the per-measurement TVI_1; null when `count` < 2.
    pub vibration_std_db: Option<f64>,
    /// Sample standard deviation (n − 1) of the per-measurement TVI_2; null when `count` < 2.
    pub noise_std_db: Option<f64>,
    /// Number of measurements (1 for a force density given directly).
    pub count: usize,
}

/// TVI of the vehicle minus that of the reference vehicle, with 95 % intervals.
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct DeltaTvi {
    pub vibration_db: f64,
    pub noise_db: f64,
    /// Welch 95 % interval [low, high] of mean per-measurement TVI_1 minus the reference's;
    /// null when it cannot be given (`vibration_ci95_reason` says why).
    pub vibration_ci95_db: Option<[f64; 2]>,
    pub noise_ci95_db: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vibration_ci95_reason: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_ci95_reason: Option<String>,
}

/// 1 = quietest; equal TVIs share a rank (1, 2, 2, 4).
#[derive(Clone, Copy, Debug, Deserialize, Serialize, ToSchema)]
pub struct Ranks {
    pub vibration: usize,
    pub noise: usize,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct PerIndicatorBandList {
    pub vibration: Vec<f64>,
    pub noise: Vec<f64>,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct Ranking {
    pub vibration: Vec<String>,
    pub noise: Vec<String>,
}

impl TviResponse {
    /// The answer for `detail` `full` or `standard` (a summary is made elsewhere, from the
    /// assessment).
    pub(crate) fn with_detail(mut self, detail: Detail) -> TviAnswer {
        if detail == Detail::Standard {
            self.detail = ResponseDetail::Standard;
            for vehicle in &mut self.vehicles {
                vehicle.force_density_statistics = None;
            }
        }
        TviAnswer::Response(Box::new(self))
    }
}

/// What a transposition did: the target, the sites as modelled, and per measured vehicle its
/// corrections and TVIs as measured.
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct TranspositionAnswer {
    /// `nominal`, the id of one of `sites`, or `described` (the site given in `to`).
    #[schema(example = "nominal")]
    pub to: String,
    /// The target's model when it is not one of `sites`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_site: Option<TranspositionSite>,
    /// Every measurement site, by id.
    pub sites: BTreeMap<String, TranspositionSite>,
    /// Per measured vehicle (the request's order).
    pub vehicles: Vec<TransposedVehicle>,
}

/// A site as the transposition modelled it.
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct TranspositionSite {
    pub track: TrackInput,
    pub coupling: CouplingInput,
    /// The ground given, or identified from the site's TM_L (as `POST /ground/identify`).
    pub ground: GroundInput,
    /// Present when the ground was identified.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub identification: Option<SiteIdentification>,
    pub track_receptance_cached: bool,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct TransposedVehicle {
    pub id: String,
    /// The model vehicle whose predictions made the corrections, every parameter.
    pub model_parameters: VehicleModelUsed,
    /// Where that model was given: its `transposition_model`, the reference vehicle's `model`,
    /// or `/transposition` (the default intercity at 100 km/h).
    pub model_from: String,
    /// TVIs, ΔTVI and classes of the force densities as measured, before the transposition.
    pub as_measured: AsMeasured,
    /// Per measurement: its site and the correction added to its force density, dB.
    pub measurements: Vec<MeasurementCorrection>,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct AsMeasured {
    pub tvi: TviPair,
    pub delta_tvi: DeltaPair,
    pub class: Classes,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct MeasurementCorrection {
    pub site: String,
    /// L_F,model(to) − L_F,model(site) per band, dB.
    pub correction_db: Spectrum,
}
