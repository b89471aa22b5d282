//! A vehicle as `POST /tvi` and `POST /levels` take it: measurements, a force density, or a
//! model; parsed, with a model's force density left for the site it runs on.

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
    /// `POST /tvi` with `transposition`: the model vehicle whose predicted force densities at
    /// the target and at each measurement's site correct its measured ones (default the
    /// reference vehicle's `model`, else the `intercity` preset at 100 km/h). Best a model of
    /// the vehicle's own type.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transposition_model: Option<VehicleModelInput>,
}

use crate::api::http::exclusive_fields::ExclusiveFields;
use crate::api::http::exclusive_fields::Variant;
use crate::api::input::measurements::Measurement;
use crate::api::input::parser::Parser;
use crate::api::input::spectrum::Spectrum;
use crate::api::input::vehicle_model::dto::VehicleModelInput;
use crate::api::input::vehicle_model::parse::ParsedVehicleModel;
use crate::api::input::vehicle_model::parse::vehicle_model;
use crate::domain::assessment;
use crate::domain::assessment::ForceDensitySource;
use crate::domain::reference::ForceDensity;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// A vehicle's sources, of which it gives exactly one: the document shows `Vehicle` as a `oneOf`.
pub(crate) const VEHICLE_SOURCES: ExclusiveFields = ExclusiveFields {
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

/// A vehicle as parsed: ready, or a model whose force density needs the weighting's site.
// A ready vehicle holds its spectra inline (no allocation); a model one is rarer and boxed.
#[allow(clippy::large_enum_variant)]
pub enum ParsedVehicle {
    Ready(assessment::Vehicle),
    Model(Box<ParsedVehicleModel>),
}

impl Parser {
    /// Errors at the fields only `POST /tvi`'s transposition uses, for an operation that has
    /// none (`operation`): a vehicle's `transposition_model` and a measurement's `site` would
    /// otherwise be taken and ignored.
    pub(crate) fn no_transposition_fields(
        &mut self,
        vehicle: &Vehicle,
        pointer: &str,
        operation: &str,
    ) {
        if vehicle.transposition_model.is_some() {
            self.error(
                format!("{pointer}/transposition_model"),
                format!("{operation} does not transpose force densities: leave it out"),
            );
        }
        for (j, measurement) in vehicle.measurements.iter().flatten().enumerate() {
            if measurement.site.is_some() {
                self.error(
                    format!("{pointer}/measurements/{j}/site"),
                    format!(
                        "{operation} does not transpose force densities, so a measurement's \
                         site is not used: leave it out"
                    ),
                );
            }
        }
    }

    pub fn vehicle(&mut self, vehicle: &Vehicle, pointer: &str) -> Option<ParsedVehicle> {
        let given = [
            vehicle.measurements.is_some(),
            vehicle.force_density.is_some(),
            vehicle.model.is_some(),
        ];
        match given.iter().filter(|&&g| g).count() {
            0 => {
                self.error(
                    pointer,
                    "give one of measurements (one or more), force_density or model",
                );
                return None;
            }
            1 => {}
            _ => {
                self.error(
                    pointer,
                    "give one of measurements, force_density and model, not several",
                );
                return None;
            }
        }
        if let Some(model) = &vehicle.model {
            return vehicle_model(
                self,
                &model.vehicle,
                model.speed_km_h,
                &model.unevenness,
                &format!("{pointer}/model"),
            )
            .map(|m| ParsedVehicle::Model(Box::new(m)));
        }
        let source = match (&vehicle.measurements, &vehicle.force_density) {
            (_, Some(force_density)) => {
                let at = format!("{pointer}/force_density");
                let parsed = self.spectrum::<ForceDensity>(force_density, &at)?;
                self.plausible(&parsed, force_density, &at);
                ForceDensitySource::Given(parsed)
            }
            (Some(measurements), None) => {
                if measurements.is_empty() {
                    self.error(
                        format!("{pointer}/measurements"),
                        "must hold at least one measurement",
                    );
                    return None;
                }
                let parsed: Vec<Option<assessment::Measurement>> = measurements
                    .iter()
                    .enumerate()
                    .map(|(index, m)| {
                        self.measurement(m, &format!("{pointer}/measurements/{index}"))
                    })
                    .collect();
                ForceDensitySource::Measurements(parsed.into_iter().collect::<Option<Vec<_>>>()?)
            }
            (None, None) => return None,
        };
        Some(ParsedVehicle::Ready(assessment::Vehicle { source }))
    }
}
