//! The body of `POST /tvi`.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::api::input::site::dto::SiteInput;
use crate::api::input::spectrum::Spectrum;
use crate::api::input::time_history::dto::TimeHistoryRequest;
use crate::api::input::vehicle_model::dto::VehicleModelInput;
use crate::api::openapi::exclusive_fields::{ExclusiveFields, Variant};

/// Vehicles to compare, each with measurements or a force density, and how to weight them.
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct TviRequest {
    /// At least one vehicle; ids unique.
    pub vehicles: Vec<Vehicle>,
    /// Id of the vehicle the others are compared with; default the first vehicle.
    #[serde(default)]
    pub reference_vehicle: Option<String>,
    /// Weighting profile: `nominal` (its latest version) or `nominal@1`. Default `nominal`.
    /// Not together with `weighting`.
    #[serde(default)]
    #[schema(example = "nominal")]
    pub profile: Option<String>,
    /// Weighting functions supplied by the caller instead of a profile; the response names the
    /// profile `custom`. Each spectrum's bands are that indicator's range.
    #[serde(default)]
    pub weighting: Option<Weighting>,
    /// A site of the caller's own (track, ground, distance, building terms) instead of a named
    /// profile: its profile is computed with the track–ground model on demand (seconds) and
    /// cached; the response names it `site` with the parameters used.
    #[serde(default)]
    pub site: Option<SiteInput>,
    #[serde(default)]
    pub band_policy: BandPolicy,
    #[serde(default)]
    pub mean: Mean,
    /// Classification thresholds; defaults 1.0 dB (vibration) and 1.5 dB (noise).
    #[serde(default)]
    pub thresholds_db: Option<Thresholds>,
    /// How much the answer holds (default `full`); also the query parameter `detail`, which
    /// must then agree.
    #[serde(default)]
    pub detail: Option<Detail>,
}

/// `full`: everything. `standard`: everything but the per-band statistics of each vehicle's
/// measurements. `summary`: per vehicle id, label, TVIs, ΔTVI, classes and ranks, and the
/// rankings.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum Detail {
    Summary,
    Standard,
    #[default]
    Full,
}

/// The query parameters of `POST /tvi`. Besides `detail`, they are the options of a `text/csv`
/// body (which has no room for them); a JSON body gives them in itself.
#[derive(Clone, Debug, Default, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct TviQuery {
    /// How much the answer holds: `summary`, `standard` or `full` (default).
    pub detail: Option<Detail>,
    /// CSV bodies only: the weighting profile, e.g. `nominal@1` (default `nominal`).
    pub profile: Option<String>,
    /// CSV bodies only: the id of the reference vehicle (default the first).
    pub reference_vehicle: Option<String>,
    /// CSV bodies only: `strict` (default) or `common`.
    pub band_policy: Option<BandPolicy>,
    /// CSV bodies only: `arithmetic` (default) or `energetic`.
    pub mean: Option<Mean>,
    /// CSV bodies only: rows of bands outside 1–315 Hz (analysers export 0.8–20,000 Hz) are
    /// `refuse`d (default: 422 at their line) or `ignore`d (left out, and said so in `notes`).
    #[param(inline)]
    pub outside_bands: Option<OutsideBands>,
}

impl TviQuery {
    /// The first parameter given that only a CSV body may take.
    pub fn csv_only_parameter(&self) -> Option<&'static str> {
        [
            ("profile", self.profile.is_some()),
            ("reference_vehicle", self.reference_vehicle.is_some()),
            ("band_policy", self.band_policy.is_some()),
            ("mean", self.mean.is_some()),
            ("outside_bands", self.outside_bands.is_some()),
        ]
        .into_iter()
        .find_map(|(name, given)| given.then_some(name))
    }
}

/// What to do with CSV rows of bands outside the service's 1–315 Hz.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum OutsideBands {
    #[default]
    Refuse,
    Ignore,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Vehicle {
    /// Unique within the request.
    #[schema(example = "T1")]
    pub id: String,
    #[serde(default)]
    #[schema(example = "IC coach, 100 km/h")]
    pub label: Option<String>,
    /// Measured passages (one or more); exactly one of `measurements`, `force_density` and
    /// `model`.
    #[serde(default)]
    pub measurements: Option<Vec<Measurement>>,
    /// Force density given directly (default reference 1 N/m^0.5).
    #[serde(default)]
    pub force_density: Option<Spectrum>,
    /// Force density predicted from the vehicle's parameters (as `POST /force-density/predict`
    /// does) on the track and ground of the profile's site: `nominal` (v4), `nominal@3`, `nominal@2` or a `site`; not with
    /// `nominal@1` (no track) or a custom `weighting` (no site).
    #[serde(default)]
    pub model: Option<VehicleModelInput>,
}

/// A vehicle's sources, of which it gives exactly one: the document shows `Vehicle` as a `oneOf`.
pub const VEHICLE_SOURCES: ExclusiveFields = ExclusiveFields {
    schema: "Vehicle",
    description: "A vehicle with exactly one source of its force density: measured passages, \
                  the force density itself, or the vehicle's parameters.",
    variants: &[
        Variant {
            name: "MeasuredVehicle",
            fields: &["measurements"],
            description: "A vehicle with measured passages: velocity levels with the line \
                          transfer mobilities to the same receivers.",
        },
        Variant {
            name: "ForceDensityVehicle",
            fields: &["force_density"],
            description: "A vehicle whose force density is given directly.",
        },
        Variant {
            name: "ModelledVehicle",
            fields: &["model"],
            description: "A vehicle whose force density is predicted from its parameters on the \
                          profile's site.",
        },
    ],
};

/// One passage at one receiver.
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Measurement {
    /// Free-field vibration velocity level during the passage (default re 5e-8 m/s). Exactly
    /// one of `velocity_level` and `velocity_time_history`.
    #[serde(default)]
    pub velocity_level: Option<Spectrum>,
    /// The recorded velocity (or acceleration) of the passage instead of `velocity_level`: its
    /// band levels are computed as `POST /spectra/time-history` does (the L_eq over its window,
    /// or with a time weighting the maximum running level).
    #[serde(default)]
    pub velocity_time_history: Option<TimeHistoryRequest>,
    /// Line-source transfer mobility to the same receiver (default re 1 (m/s)/(N/m^0.5)).
    /// Exactly one of `transfer_mobility` and `point_transfer_mobilities`.
    #[serde(default)]
    pub transfer_mobility: Option<Spectrum>,
    /// Hammer impacts along the line instead of `transfer_mobility`: TM_L is computed from them as
    /// `POST /transfer-mobility/line` does.
    #[serde(default)]
    pub point_transfer_mobilities: Option<ImpactLine>,
    /// Perpendicular distance of the velocity receiver to the track in metres.
    #[serde(default)]
    #[schema(example = 16)]
    pub distance_m: Option<f64>,
    /// Receiver distance of the transfer mobility, if measured separately; a difference of more
    /// than 1 % from `distance_m` is warned about.
    #[serde(default)]
    pub transfer_mobility_distance_m: Option<f64>,
    /// Noise floor of the transfer-mobility measurement (same references as
    /// `transfer_mobility`); bands below it are warned about.
    #[serde(default)]
    pub transfer_mobility_noise_floor: Option<Spectrum>,
    /// When the passage was measured (informative, echoed nowhere, kept for the caller's records).
    #[serde(default)]
    #[schema(example = "2026-05-03T10:12Z")]
    pub passage: Option<String>,
}

/// A measurement's velocity (band levels or a time signal) and its line transfer mobility (given,
/// or computed from hammer impacts along the line): one of each.
pub const MEASUREMENT_SOURCES: ExclusiveFields = ExclusiveFields {
    schema: "Measurement",
    description: "One passage at one receiver: exactly one of `velocity_level` and \
                  `velocity_time_history`, and exactly one of `transfer_mobility` and \
                  `point_transfer_mobilities`.",
    variants: &[
        Variant {
            name: "MeasurementWithLineMobility",
            fields: &["velocity_level", "transfer_mobility"],
            description: "One passage at one receiver: its velocity level, with the line \
                          transfer mobility measured to it.",
        },
        Variant {
            name: "MeasurementWithImpacts",
            fields: &["velocity_level", "point_transfer_mobilities"],
            description: "One passage at one receiver: its velocity level, with hammer impacts \
                          along the line from which its line transfer mobility is computed.",
        },
        Variant {
            name: "RecordedMeasurementWithLineMobility",
            fields: &["velocity_time_history", "transfer_mobility"],
            description: "One passage at one receiver: its recorded velocity signal, with the \
                          line transfer mobility measured to it.",
        },
        Variant {
            name: "RecordedMeasurementWithImpacts",
            fields: &["velocity_time_history", "point_transfer_mobilities"],
            description: "One passage at one receiver: its recorded velocity signal, with hammer \
                          impacts along the line from which its line transfer mobility is \
                          computed.",
        },
    ],
};

/// W_F,1 and W_F,2 in the references of the method (§2).
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Weighting {
    /// W_F,1 in dB re 5e-8 (m/s)/(N/m^0.5).
    pub vibration: Spectrum,
    /// W_F,2 in dB re 2e-5 Pa/(N/m^0.5).
    pub noise: Spectrum,
}

/// `strict`: every band of the weighting's range must be present. `common`: all vehicles are
/// summed over the bands they all share within the range.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum BandPolicy {
    #[default]
    Strict,
    Common,
}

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

/// Impacts along the track with the point transfer mobility from each to one receiver.
#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ImpactLine {
    /// Perpendicular distance of the receiver to the track in metres.
    #[schema(example = 16)]
    pub receiver_distance_m: Option<f64>,
    /// Two or more impacts at distinct positions, any spacing and order.
    pub impacts: Vec<Impact>,
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Impact {
    /// Position along the track in metres (0 opposite the receiver, or any origin).
    #[schema(example = -12.0)]
    pub position_m: f64,
    /// TM_P from this impact to the receiver (default re 1 (m/s)/N; FTA `1 (uin/s)/lbf`).
    pub point_transfer_mobility: Spectrum,
}
