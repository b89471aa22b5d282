//! What a transposition did, as `POST /tvi` answers it: the target, each site's ground (with
//! its identification), and per measured vehicle its model, corrections and TVIs as measured.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use crate::domain::assessment::AssessmentResult;

use crate::api::input::assessment::{Classes, class};
use crate::api::input::ground_identification::answer::site_identification;
use crate::api::input::ground_identification::dto::SiteIdentification;
use crate::api::input::site::dto::{CouplingInput, GroundInput, TrackInput};
use crate::api::input::site::echo::{coupling_echo, ground_echo, track_echo};
use crate::api::input::spectrum::Spectrum;
use crate::api::input::vehicle_model::dto::VehicleModelUsed;
use crate::api::model_runs::transposition::SiteRun;
use crate::api::tvi::request::TviRequest;
use crate::api::tvi::response::{DeltaPair, TviPair};
use crate::api::tvi::transposition::TranspositionRun;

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

fn site_answer(run: &SiteRun, pointer: &str) -> TranspositionSite {
    TranspositionSite {
        track: track_echo(&run.model.site.track),
        coupling: coupling_echo(run.model.site.coupling),
        ground: ground_echo(&run.model.site.ground),
        identification: run
            .identification
            .as_ref()
            .map(|(found, cached)| site_identification(found, *cached, pointer)),
        track_receptance_cached: run.receptance_cached,
    }
}

/// The answer's `transposition`; `as_measured` is the assessment of the vehicles as measured.
pub fn transposition_answer(
    request: &TviRequest,
    run: &TranspositionRun,
    as_measured: &AssessmentResult,
) -> TranspositionAnswer {
    let vehicles = run
        .vehicles
        .iter()
        .enumerate()
        .filter_map(|(i, vehicle)| {
            let vehicle = vehicle.as_ref()?;
            let assessed = as_measured.vehicles.get(i)?;
            Some(TransposedVehicle {
                id: request.vehicles[i].id.clone(),
                model_parameters: vehicle.model_used.clone(),
                model_from: vehicle.model_pointer.clone(),
                as_measured: AsMeasured {
                    tvi: TviPair {
                        vibration_db: assessed.tvi_db.vibration,
                        noise_dba: assessed.tvi_db.noise,
                    },
                    delta_tvi: DeltaPair {
                        vibration_db: assessed.delta_tvi_db.vibration,
                        noise_db: assessed.delta_tvi_db.noise,
                    },
                    class: Classes {
                        vibration: class(assessed.class.vibration),
                        noise: class(assessed.class.noise),
                    },
                },
                measurements: vehicle
                    .corrections
                    .iter()
                    .map(|(site, delta)| MeasurementCorrection {
                        site: site.clone(),
                        correction_db: Spectrum {
                            frequencies_hz: delta.iter().map(|(b, _)| b.nominal_hz()).collect(),
                            levels_db: delta.iter().map(|(_, d)| *d).collect(),
                            reference: None,
                        },
                    })
                    .collect(),
            })
        })
        .collect();
    TranspositionAnswer {
        to: run.target_name.clone(),
        target_site: run
            .target
            .as_ref()
            .map(|target| site_answer(target, "/transposition/to")),
        sites: run
            .sites
            .iter()
            .map(|(id, site)| {
                let pointer = format!(
                    "/sites/{}",
                    crate::api::http::problem::escape_pointer_token(id)
                );
                (id.clone(), site_answer(site, &pointer))
            })
            .collect(),
        vehicles,
    }
}
