//! What a transposition did, as `POST /tvi` answers it: the target, each site's ground (with
//! its identification), and per measured vehicle its model, corrections and TVIs as measured.

use crate::domain::assessment::AssessmentResult;

use crate::api::input::assessment::{Classes, class};
use crate::api::input::ground_identification::answer::site_identification;
use crate::api::input::site::echo::{coupling_echo, ground_echo, track_echo};
use crate::api::input::spectrum::Spectrum;
use crate::api::model_runs::transposition::SiteRun;
use crate::api::tvi::dto::request::TviRequest;
use crate::api::tvi::dto::response::{
    AsMeasured, DeltaPair, MeasurementCorrection, TransposedVehicle, TranspositionAnswer,
    TranspositionSite, TviPair,
};
use crate::api::tvi::transposition::TranspositionRun;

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
pub(crate) fn transposition_answer(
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
