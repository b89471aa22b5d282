//! `POST /tvi` with `sites` and `transposition`: every measurement's force density corrected
//! from its site to the target (method §6), with the grounds of the sites identified from
//! their TM_L where they are not given.

use std::collections::BTreeMap;

use crate::domain::assessment::{AssessmentResult, ForceDensitySource, Vehicle};
use crate::domain::bands::Band;
use crate::domain::profile::ProfileCatalogue;

use crate::api::http::problem::{ApiError, escape_pointer_token};
use crate::api::input::parser::Parser;
use crate::api::input::transposition::dto::MeasurementSite;
use crate::api::input::transposition::parse::{
    ParsedMeasurementSite, ParsedTarget, measurement_site, target,
};
use crate::api::input::vehicle_model::dto::{VehicleModelInput, VehicleModelUsed};
use crate::api::input::vehicle_model::parse::{ParsedVehicleModel, vehicle_model};
use crate::api::model_runs::ModelCost;
use crate::api::model_runs::receptance::rail_receptance_table;
use crate::api::model_runs::transposition::{SiteRun, correction, run_site, uncached_site};
use crate::api::tvi::dto::request::TviRequest;
use crate::machinery::model_budget::ModelBudget;
use crate::machinery::model_cache::ModelCache;

/// Most measurement sites in one request: each may need an identification and a receptance.
pub(crate) const MAX_SITES: usize = 10;

/// A vehicle's part in the transposition: its model and the site of each measurement.
pub struct VehicleTransposition {
    pub model: Box<ParsedVehicleModel>,
    /// Where the model was given (or the default's explanation).
    pub model_pointer: String,
    /// Per measurement, the index of its site in [`PendingTransposition::sites`].
    pub measurement_sites: Vec<usize>,
}

/// The transposition of a parsed request, before any model runs.
pub struct PendingTransposition {
    pub sites: Vec<(String, ParsedMeasurementSite)>,
    pub target: ParsedTarget,
    /// Per vehicle (the request's order): none for a vehicle without measurements.
    pub vehicles: Vec<Option<VehicleTransposition>>,
}

/// The transposition's model of a vehicle: its own `transposition_model`, the reference
/// vehicle's `model`, or the intercity preset at 100 km/h; with where it was given.
fn model_of(request: &TviRequest, vehicle: usize, reference: usize) -> (VehicleModelInput, String) {
    let own = request.vehicles[vehicle].transposition_model.clone();
    let reference_model = request
        .vehicles
        .get(reference)
        .and_then(|v| v.model.clone());
    match (own, reference_model) {
        (Some(model), _) => (model, format!("/vehicles/{vehicle}/transposition_model")),
        (None, Some(model)) => (model, format!("/vehicles/{reference}/model")),
        (None, None) => (
            VehicleModelInput {
                speed_km_h: 100.0,
                ..VehicleModelInput::default()
            },
            "/transposition".to_string(),
        ),
    }
}

/// Errors at a measurement's `site` or a vehicle's `transposition_model` in a request without
/// a transposition: nothing would use them.
fn unused_fields(parser: &mut Parser, request: &TviRequest) {
    for (i, vehicle) in request.vehicles.iter().enumerate() {
        if vehicle.transposition_model.is_some() {
            parser.error(
                format!("/vehicles/{i}/transposition_model"),
                "used only to transpose: the request has no `transposition`",
            );
        }
        for (j, measurement) in vehicle.measurements.iter().flatten().enumerate() {
            if measurement.site.is_some() {
                parser.error(
                    format!("/vehicles/{i}/measurements/{j}/site"),
                    "names a site, but the request has no `transposition` (and no `sites`)",
                );
            }
        }
    }
}

/// The request's sites and transposition parsed; `Some(None)` when it has neither, `None`
/// when they have errors (collected in `parser`).
pub(crate) fn parse_transposition(
    parser: &mut Parser,
    request: &TviRequest,
    reference: Option<usize>,
) -> Option<Option<PendingTransposition>> {
    let (sites, transposition) = match (&request.sites, &request.transposition) {
        (None, None) => {
            unused_fields(parser, request);
            return Some(None);
        }
        (Some(_), None) => {
            parser.error(
                "/sites",
                "sites are where vehicles were measured, for a `transposition`: give one \
                 (`\"transposition\": {\"to\": \"nominal\"}`)",
            );
            return None;
        }
        (None, Some(_)) => {
            parser.error(
                "/transposition",
                "a transposition corrects each measurement from its site: give `sites`, and \
                 the `site` of every measurement",
            );
            return None;
        }
        (Some(sites), Some(transposition)) => (sites, transposition),
    };
    if sites.is_empty() || sites.len() > MAX_SITES {
        parser.error(
            "/sites",
            format!("give 1 to {MAX_SITES} sites, got {}", sites.len()),
        );
        return None;
    }
    let ids: Vec<&str> = sites.keys().map(String::as_str).collect();
    let parsed_sites: Vec<Option<(String, ParsedMeasurementSite)>> = sites
        .iter()
        .map(|(id, site)| parse_site(parser, id, site))
        .collect();
    let target = target(parser, &transposition.to, &ids, "/transposition/to");
    let reference = reference?;
    let mut named = vec![false; ids.len()];
    if let Some(ParsedTarget::Site(index)) = &target {
        named[*index] = true;
    }
    let vehicles: Vec<Option<Option<VehicleTransposition>>> = (0..request.vehicles.len())
        .map(|i| vehicle_transposition(parser, request, i, reference, &ids, &mut named))
        .collect();
    for (id, used) in ids.iter().zip(&named) {
        if !used {
            parser.error(
                format!("/sites/{}", escape_pointer_token(id)),
                "no measurement names this site (nor is it the transposition's target)",
            );
        }
    }
    let sites: Option<Vec<_>> = parsed_sites.into_iter().collect();
    let vehicles: Option<Vec<_>> = vehicles.into_iter().collect();
    Some(Some(PendingTransposition {
        sites: sites?,
        target: target?,
        vehicles: vehicles?,
    }))
}

fn parse_site(
    parser: &mut Parser,
    id: &str,
    site: &MeasurementSite,
) -> Option<(String, ParsedMeasurementSite)> {
    let pointer = format!("/sites/{}", escape_pointer_token(id));
    measurement_site(parser, site, &pointer).map(|parsed| (id.to_string(), parsed))
}

/// Vehicle `i`'s model and measurement sites; `Some(None)` for a vehicle without measurements.
fn vehicle_transposition(
    parser: &mut Parser,
    request: &TviRequest,
    i: usize,
    reference: usize,
    ids: &[&str],
    named: &mut [bool],
) -> Option<Option<VehicleTransposition>> {
    let vehicle = &request.vehicles[i];
    let Some(measurements) = &vehicle.measurements else {
        if vehicle.transposition_model.is_some() {
            parser.error(
                format!("/vehicles/{i}/transposition_model"),
                "only measured force densities are transposed: this vehicle has no measurements",
            );
            return None;
        }
        return Some(None);
    };
    let mut measurement_sites = Vec::with_capacity(measurements.len());
    for (j, measurement) in measurements.iter().enumerate() {
        let pointer = format!("/vehicles/{i}/measurements/{j}/site");
        match measurement.site.as_deref() {
            None => parser.error(
                format!("/vehicles/{i}/measurements/{j}"),
                "with a transposition every measurement names the `site` it was measured at",
            ),
            Some(id) => match ids.iter().position(|known| *known == id) {
                Some(index) => {
                    named[index] = true;
                    measurement_sites.push(index);
                }
                None => parser.error(
                    pointer,
                    format!(
                        "no site of `sites` has id \"{id}\" (known: {})",
                        ids.join(", ")
                    ),
                ),
            },
        }
    }
    let (model, model_pointer) = model_of(request, i, reference);
    let parsed = vehicle_model(
        parser,
        &model.vehicle,
        model.speed_km_h,
        &model.unevenness,
        &model_pointer,
    )?;
    (measurement_sites.len() == measurements.len()).then_some(Some(VehicleTransposition {
        model: Box::new(parsed),
        model_pointer,
        measurement_sites,
    }))
}

impl PendingTransposition {
    /// What its sites would cost now (identifications and receptances).
    pub fn uncached(&self, cache: &ModelCache) -> ModelCost {
        let target = match &self.target {
            ParsedTarget::Described(site) => uncached_site(site, cache),
            ParsedTarget::Nominal | ParsedTarget::Site(_) => ModelCost::NONE,
        };
        target
            + self
                .sites
                .iter()
                .map(|(_, site)| uncached_site(site, cache))
                .sum::<ModelCost>()
    }
}

/// What the transposition did: every site's run, the target, and per vehicle its model and
/// each measurement's correction.
pub struct TranspositionRun {
    pub sites: Vec<(String, SiteRun)>,
    /// `nominal`, a site id, or `described`.
    pub target_name: String,
    /// The target's run when it is not one of `sites` (none for a nominal whose receptance is
    /// shown by its profile).
    pub target: Option<SiteRun>,
    pub vehicles: Vec<Option<VehicleRun>>,
    /// The vehicles as measured, for their TVIs before the transposition.
    pub as_measured: Vec<Vehicle>,
    /// Their assessment, once made.
    pub as_measured_result: Option<AssessmentResult>,
}

pub struct VehicleRun {
    pub model_used: VehicleModelUsed,
    pub model_pointer: String,
    /// Per measurement: its site id and the correction per band, dB.
    pub corrections: Vec<(String, Vec<(Band, f64)>)>,
}

/// Runs the sites' models and corrects every measurement of `vehicles` in place.
pub fn transpose(
    pending: PendingTransposition,
    vehicles: &mut [Vehicle],
    catalogue: &ProfileCatalogue,
    cache: &ModelCache,
    budget: &ModelBudget,
) -> Result<TranspositionRun, ApiError> {
    let sites: Vec<(String, SiteRun)> = pending
        .sites
        .iter()
        .map(|(id, site)| Ok((id.clone(), run_site(site, cache, budget)?)))
        .collect::<Result<_, ApiError>>()?;
    let (target_name, target) = match &pending.target {
        ParsedTarget::Nominal => {
            let model = catalogue
                .resolve("nominal")
                .and_then(|p| p.site.clone())
                .ok_or_else(|| ApiError::Internal("the nominal profile has no site".into()))?;
            let (receptance, receptance_cached) =
                rail_receptance_table(&model, cache, budget, "/transposition/to")?;
            let run = SiteRun {
                model,
                identification: None,
                receptance,
                receptance_cached,
            };
            ("nominal".to_string(), Some(run))
        }
        ParsedTarget::Site(index) => (sites[*index].0.clone(), None),
        ParsedTarget::Described(site) => (
            "described".to_string(),
            Some(run_site(site, cache, budget)?),
        ),
    };
    let to = match (&pending.target, &target) {
        (ParsedTarget::Site(index), _) => &sites[*index].1.receptance,
        (_, Some(run)) => &run.receptance,
        (_, None) => {
            return Err(ApiError::Internal(
                "a transposition without its target".into(),
            ));
        }
    };
    let as_measured = vehicles.to_vec();
    let mut runs = Vec::with_capacity(vehicles.len());
    for (vehicle, part) in vehicles.iter_mut().zip(&pending.vehicles) {
        let (Some(part), ForceDensitySource::Measurements(measurements)) =
            (part, &mut vehicle.source)
        else {
            runs.push(None);
            continue;
        };
        // One correction per site the vehicle was measured at.
        let mut by_site: BTreeMap<usize, Vec<(Band, f64)>> = BTreeMap::new();
        let mut corrections = Vec::with_capacity(measurements.len());
        for (measurement, &site) in measurements.iter_mut().zip(&part.measurement_sites) {
            let delta = match by_site.get(&site) {
                Some(delta) => delta.clone(),
                None => {
                    let delta = correction(
                        &part.model,
                        &sites[site].1.receptance,
                        to,
                        &part.model_pointer,
                    )?;
                    by_site.insert(site, delta.clone());
                    delta
                }
            };
            measurement.force_density_correction_db = Some(delta.clone());
            corrections.push((sites[site].0.clone(), delta));
        }
        runs.push(Some(VehicleRun {
            model_used: part.model.used.clone(),
            model_pointer: part.model_pointer.clone(),
            corrections,
        }));
    }
    Ok(TranspositionRun {
        sites,
        target_name,
        target,
        vehicles: runs,
        as_measured,
        as_measured_result: None,
    })
}
