//! The `POST /levels` use case (paper §7, Table 6): the vehicles' force densities combined with
//! each situation's TM_L at each distance and its building's terms, giving floor vibration and
//! room noise, their differences to the reference vehicle, and checks against criteria.

use std::collections::{BTreeMap, HashSet};
use std::time::Instant;

use crate::api::http::limits::RefusalAnswer;
use crate::domain::assessment::{Assessment, AssessmentResult, BandPolicy, Vehicle};
use crate::domain::building::{self, BuildingTerms};
use crate::domain::classification::Threshold;
use crate::domain::criteria::din_4150_2::{self, DinCriterion, Verdict};
use crate::domain::criteria::fta::{self, EventFrequency, FtaCriterion, LandUse};
use crate::domain::force_density::MeanKind;
use crate::domain::ground::LineLength;
use crate::domain::indicator::PerIndicator;
use crate::domain::profile::{
    ProfileCatalogue, ProfileIdentity, SITE_MODEL_VERSION, SiteModel, WeightingProfile, assemble,
    building_levels,
};
use crate::domain::weighting::WmConvention;
use crate::machinery::model_cache::ModelCache;
use crate::machinery::work_ledger::WorkClaim;

use crate::api::http::body::{json_to_json, parse_json};
use crate::api::http::canonical_request::CanonicalRequest;
use crate::api::http::limits::RequestLimits;
use crate::api::http::problem::{ApiError, FieldError};
use crate::api::input::assessment::vehicles_assessment_error;
use crate::api::input::assessment::warning;
use crate::api::input::building::BuildingChoice;
use crate::api::input::parser::Parser;
use crate::api::input::site::dto::SiteInput;
use crate::api::input::site::echo::site_echo;
use crate::api::input::site::echo::wm_convention_echo;
use crate::api::input::site::parse as site;
use crate::api::input::spectrum::Spectrum;
use crate::api::input::spectrum::spectrum;
use crate::api::input::vehicle_model::dto::VehicleModelUsed;
use crate::api::input::vehicles::ParsedVehicle;
use crate::api::input::warning::Warning;
use crate::api::levels::dto::{
    BuildingUsed, CriteriaInput, CriterionResult, CriterionSource, DinArea, DinPeriod, DinVerdict,
    DistanceLevels, FtaEvents, FtaLandUse, LevelsRequest, LevelsResponse, ModelForceDensitySite,
    SituationLevels, VehicleLevels,
};
use crate::api::levels::report::levels_report;
use crate::api::model_runs::ModelCost;
use crate::api::model_runs::line_transfer_mobilities::SiteAtDistances;
use crate::api::model_runs::receptance::uncached_receptance;
use crate::api::model_runs::vehicles::vehicles_on_site;
use crate::domain::profile::WeightingSet;
use crate::domain::progress::announced;
use crate::machinery::model_budget::ModelBudget;

/// Most vehicles in one request: every one is reported at every situation and distance.
pub(crate) const MAX_VEHICLES: usize = 50;

struct ParsedSituation {
    id: String,
    model: SiteModel,
    /// The site as used, without a distance.
    echo: SiteInput,
    /// As given.
    distances_m: Vec<f64>,
    building: BuildingTerms,
    /// The catalogue id, or `given`.
    building_id: String,
}

impl ParsedSituation {
    /// The distances in ascending order: what is solved and cached, whatever the given order.
    fn sorted_distances(&self) -> Vec<f64> {
        let mut sorted = self.distances_m.clone();
        sorted.sort_by(f64::total_cmp);
        sorted
    }

    /// The site at its sorted distances, as the model runs take it.
    fn at<'s>(&'s self, sorted_distances_m: &'s [f64]) -> SiteAtDistances<'s> {
        SiteAtDistances {
            model: &self.model,
            echo: &self.echo,
            sorted_distances_m,
        }
    }
}

#[derive(Default)]
struct Criteria {
    fta: Option<FtaCriterion>,
    din: Option<DinCriterion>,
}

struct ParsedLevels<'p> {
    ids: Vec<String>,
    vehicles: Vec<ParsedVehicle>,
    reference: usize,
    situations: Vec<ParsedSituation>,
    model_site: ModelForceDensitySite,
    nominal_site: &'p SiteModel,
    band_policy: BandPolicy,
    mean: MeanKind,
    criteria: Criteria,
    wm_convention: WmConvention,
    notes: Vec<Warning>,
}

impl ParsedLevels<'_> {
    fn has_models(&self) -> bool {
        self.vehicles
            .iter()
            .any(|v| matches!(v, ParsedVehicle::Model(_)))
    }
}

fn parse<'p>(
    request: &LevelsRequest,
    catalogue: &'p ProfileCatalogue,
    limits: RequestLimits,
) -> Result<ParsedLevels<'p>, ApiError> {
    let mut parser = Parser::default();
    if !(1..=MAX_VEHICLES).contains(&request.vehicles.len()) {
        parser.error(
            "/vehicles",
            format!(
                "give 1 to {MAX_VEHICLES} vehicles, got {}",
                request.vehicles.len()
            ),
        );
    }
    let max_situations = limits.max_level_situations;
    if !(1..=max_situations).contains(&request.situations.len()) {
        parser.error(
            "/situations",
            format!(
                "give 1 to {max_situations} situations (--max-level-situations), got {}",
                request.situations.len()
            ),
        );
    }
    if parser.error_count() > 0 {
        return Err(parser.into_error());
    }
    parser.unique_ids(request.vehicles.iter().map(|v| v.id.as_str()), "/vehicles");
    parser.bounded_labels(
        request.vehicles.iter().map(|v| v.label.as_deref()),
        "/vehicles",
    );
    let vehicles: Vec<Option<ParsedVehicle>> = request
        .vehicles
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let pointer = format!("/vehicles/{i}");
            parser.no_transposition_fields(v, &pointer, "POST /levels");
            parser.vehicle(v, &pointer)
        })
        .collect();
    let reference = parser.reference_vehicle(
        request.reference_vehicle.as_deref(),
        request.vehicles.iter().map(|v| v.id.as_str()),
    );
    parser.unique_ids(
        request.situations.iter().map(|s| s.id.as_str()),
        "/situations",
    );
    let model_on_situation = request.model_force_density == ModelForceDensitySite::Situation
        && request.vehicles.iter().any(|v| v.model.is_some());
    let situations: Vec<Option<ParsedSituation>> = request
        .situations
        .iter()
        .enumerate()
        .map(|(j, s)| {
            let situation = situation(&mut parser, s, j, limits.max_level_distances)?;
            if model_on_situation && situation.model.site.track.rail().is_none() {
                parser.error(
                    format!("/situations/{j}/site/track"),
                    "model vehicles predicted on the situation (model_force_density \
                     \"situation\") need a track to run on: this site has track `none`",
                );
                return None;
            }
            Some(situation)
        })
        .collect();
    let nominal_site = catalogue.resolve("nominal").and_then(|p| p.site.as_ref());
    if nominal_site.is_none() {
        parser.error(
            "/model_force_density",
            "the nominal site (the latest profile nominal) is not available",
        );
    }
    let criteria = request
        .criteria
        .map(|given| criteria(&mut parser, given))
        .unwrap_or_default();
    let vehicles: Option<Vec<ParsedVehicle>> = vehicles.into_iter().collect();
    let situations: Option<Vec<ParsedSituation>> = situations.into_iter().collect();
    let parsed = match (vehicles, reference, situations, nominal_site) {
        (Some(vehicles), Some(reference), Some(situations), Some(nominal_site)) => {
            Some(ParsedLevels {
                ids: request.vehicles.iter().map(|v| v.id.clone()).collect(),
                vehicles,
                reference,
                situations,
                model_site: request.model_force_density,
                nominal_site,
                band_policy: request.band_policy.into(),
                mean: request.mean.into(),
                criteria,
                wm_convention: site::wm_convention(request.vibration_weighting),
                notes: std::mem::take(&mut parser.notes),
            })
        }
        _ => None,
    };
    parser.finish(parsed)
}

fn situation(
    parser: &mut Parser,
    given: &crate::api::levels::dto::Situation,
    j: usize,
    max_distances: usize,
) -> Option<ParsedSituation> {
    let pointer = format!("/situations/{j}");
    let site_input = given.site.clone().unwrap_or_default().site_input();
    let site = site::site(parser, &site_input, &format!("{pointer}/site"));
    let distances_pointer = format!("{pointer}/distances_m");
    let before = parser.error_count();
    if given.distances_m.is_empty() || given.distances_m.len() > max_distances {
        parser.error(
            &distances_pointer,
            format!(
                "give 1 to {max_distances} distances (--max-level-distances), got {}",
                given.distances_m.len()
            ),
        );
    }
    site::receiver_distances(parser, &given.distances_m, &distances_pointer);
    let distances_ok = parser.error_count() == before;
    let building_pointer = format!("{pointer}/building");
    let (building, building_id) = match given.building.clone().unwrap_or_default() {
        BuildingChoice::Catalogue(id) => match building::building(&id) {
            Some(b) => (Some(BuildingTerms::Catalogued(b)), id),
            None => {
                let known: Vec<&str> = building::buildings().iter().map(|b| b.id).collect();
                parser.error(
                    &building_pointer,
                    format!(
                        "unknown building \"{id}\"; known (GET /buildings): {}",
                        known.join(", ")
                    ),
                );
                (None, id)
            }
        },
        BuildingChoice::Given(terms) => (
            crate::api::input::building::building_terms(parser, &terms, &building_pointer),
            "given".to_string(),
        ),
    };
    let site = site?;
    Some(ParsedSituation {
        id: given.id.clone(),
        model: site.model,
        echo: SiteInput {
            distance_m: None,
            ..site.echo
        },
        distances_m: distances_ok.then(|| given.distances_m.clone())?,
        building: building?,
        building_id,
    })
}

fn criteria(parser: &mut Parser, given: CriteriaInput) -> Criteria {
    let criteria = Criteria {
        fta: given.fta.map(|f| FtaCriterion {
            land_use: match f.land_use {
                FtaLandUse::VibrationSensitive => LandUse::VibrationSensitive,
                FtaLandUse::Residential => LandUse::Residential,
                FtaLandUse::Institutional => LandUse::Institutional,
            },
            events: match f.events {
                FtaEvents::Frequent => EventFrequency::Frequent,
                FtaEvents::Occasional => EventFrequency::Occasional,
                FtaEvents::Infrequent => EventFrequency::Infrequent,
            },
        }),
        din: given.din_4150_2.map(|d| DinCriterion {
            area: match d.area {
                DinArea::Industrial => din_4150_2::Area::Industrial,
                DinArea::Commercial => din_4150_2::Area::Commercial,
                DinArea::Mixed => din_4150_2::Area::Mixed,
                DinArea::Residential => din_4150_2::Area::Residential,
                DinArea::Sensitive => din_4150_2::Area::Sensitive,
            },
            period: match d.period {
                DinPeriod::Day => din_4150_2::Period::Day,
                DinPeriod::Night => din_4150_2::Period::Night,
            },
            passages: d.passages,
        }),
    };
    if let Some(din) = criteria.din {
        let intervals = din.period.clock_intervals();
        if din.passages.is_some_and(|n| f64::from(n) > intervals) {
            parser.error(
                "/criteria/din_4150_2/passages",
                format!(
                    "at most {intervals} passages: DIN 4150-2 counts one 30 s clock interval per \
                     passage, and the period has {intervals}"
                ),
            );
        }
    }
    criteria
}

/// Everything not yet cached, estimated together and admitted against the request timeout
/// before any work; the claim holds the work as admitted until it is dropped.
fn admit_whole_request(
    parsed: &ParsedLevels<'_>,
    cache: &ModelCache,
    budget: &ModelBudget,
) -> Result<(WorkClaim, usize), ApiError> {
    let mut seen = HashSet::new();
    let mut total = ModelCost::NONE;
    for situation in &parsed.situations {
        let sorted = situation.sorted_distances();
        let site = situation.at(&sorted);
        // Identical situations are computed once.
        if seen.insert(site.cache_key()) {
            total += site.uncached_cost(cache);
        }
    }
    if parsed.has_models() {
        let mut sites = HashSet::new();
        let mut receptance = |model: &SiteModel| {
            let key = serde_json::to_string(&site_echo(model, 0.0)).expect("serialises");
            if sites.insert(key) {
                total += uncached_receptance(model, cache);
            }
        };
        match parsed.model_site {
            ModelForceDensitySite::NominalSite => receptance(parsed.nominal_site),
            ModelForceDensitySite::Situation => {
                parsed.situations.iter().for_each(|s| receptance(&s.model))
            }
        }
    }
    let claim = budget.admit(total.seconds).map_err(|refusal| {
        refusal.at("/situations", |reason| {
            format!(
                "the sites not yet cached together: {reason}; or send fewer situations or \
                 distances at once (computed sites stay cached)"
            )
        })
    })?;
    Ok((claim, total.frequencies))
}

fn profile_at(
    situation: &ParsedSituation,
    wm_convention: WmConvention,
    j: usize,
    distance_m: f64,
    tm_l: &crate::domain::spectrum::BandSpectrum<crate::domain::reference::LineTransferMobility>,
) -> Result<WeightingProfile, ApiError> {
    assemble(
        ProfileIdentity {
            id: "site",
            version: SITE_MODEL_VERSION,
            description: "A situation of POST /levels.",
            limitations: "",
            distance_m,
            line_length: LineLength::Infinite,
            site: Some(situation.model.clone()),
            wm_convention,
        },
        tm_l,
        String::new(),
        &situation.building,
        Instant::now(),
    )
    .map_err(|e| {
        ApiError::invalid(vec![FieldError::new(
            format!("/situations/{j}/building"),
            e.to_string(),
        )])
    })
}

/// Every check of one vehicle's levels, DIN 4150-2's verdict and the names of those exceeded.
fn assess(
    criteria: &Criteria,
    levels: &crate::domain::profile::BuildingLevels,
    noise_dba: f64,
) -> (Vec<CriterionResult>, Option<DinVerdict>, Vec<String>) {
    let mut checks = Vec::new();
    if let Some(fta) = criteria.fta {
        checks.extend(fta.check(&levels.floor_velocity, noise_dba));
    }
    let mut verdict = None;
    if let Some(din) = criteria.din
        && let Some((din_checks, din_verdict)) = din.check(&levels.floor_velocity)
    {
        checks.extend(din_checks);
        verdict = Some(match din_verdict {
            Verdict::Met => DinVerdict::Met,
            Verdict::NotMet => DinVerdict::NotMet,
            Verdict::NeedsPassages => DinVerdict::NeedsPassages,
        });
    }
    let exceeds = checks
        .iter()
        .filter(|c| c.exceeded)
        .map(|c| c.criterion.clone())
        .collect();
    let results = checks
        .into_iter()
        .map(|c| CriterionResult {
            criterion: c.criterion,
            quantity: c.quantity.to_string(),
            unit: c.unit.to_string(),
            level: c.level,
            limit: c.limit,
            exceeded: c.exceeded,
        })
        .collect();
    (results, verdict, exceeds)
}

fn vehicle_levels(
    parsed: &ParsedLevels<'_>,
    profile: &WeightingProfile,
    result: &AssessmentResult,
) -> Vec<VehicleLevels> {
    result
        .vehicles
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let levels = building_levels(&v.force_density, profile);
            let (criteria, din_4150_2, exceeds) = assess(&parsed.criteria, &levels, v.tvi_db.noise);
            VehicleLevels {
                id: parsed.ids[i].clone(),
                vibration_db: v.tvi_db.vibration,
                noise_dba: v.tvi_db.noise,
                delta_vibration_db: v.delta_tvi_db.vibration,
                delta_noise_db: v.delta_tvi_db.noise,
                floor_velocity: spectrum(&levels.floor_velocity),
                room_noise: spectrum(&levels.room_noise),
                weighted_floor_velocity: spectrum(&levels.weighted_floor_velocity),
                weighted_room_noise: spectrum(&levels.weighted_room_noise),
                criteria,
                din_4150_2,
                exceeds,
            }
        })
        .collect()
}

fn building_used(situation: &ParsedSituation, profile: &WeightingProfile) -> BuildingUsed {
    BuildingUsed {
        id: situation.building_id.clone(),
        floor_coupling_db: Spectrum {
            frequencies_hz: profile.bands.iter().map(|b| b.band.nominal_hz()).collect(),
            levels_db: profile.bands.iter().map(|b| b.floor_coupling_db).collect(),
            reference: None,
        },
        room_radiation_db: situation.building.room_radiation_db(),
    }
}

fn warnings(parsed: &ParsedLevels<'_>, first: Option<&AssessmentResult>) -> Vec<Warning> {
    let from_parsing = parsed.notes.iter().cloned();
    // Warnings about measurements do not depend on the situation: those of the first.
    let from_assessment = first.into_iter().flat_map(|result| {
        result
            .vehicles
            .iter()
            .enumerate()
            .flat_map(|(i, v)| v.warnings.iter().flat_map(move |w| warning(i, w)))
    });
    from_parsing.chain(from_assessment).collect()
}

/// The vehicles assessed with `weighting` (the indicators' default thresholds: classes are not
/// part of the levels).
fn assess_vehicles(
    parsed: &ParsedLevels<'_>,
    vehicles: &[Vehicle],
    weighting: &WeightingSet,
) -> Result<AssessmentResult, ApiError> {
    let assessment = Assessment {
        vehicles,
        reference_vehicle: parsed.reference,
        weighting,
        band_policy: parsed.band_policy,
        mean: parsed.mean,
        thresholds: PerIndicator {
            vibration: Threshold::VIBRATION_DEFAULT,
            noise: Threshold::NOISE_DEFAULT,
        },
    };
    assessment.evaluate().map_err(|error| {
        let ids: Vec<&str> = parsed.ids.iter().map(String::as_str).collect();
        vehicles_assessment_error(error, &ids, vehicles, weighting)
    })
}

/// The sources of the criteria the request asks for.
fn criteria_sources(parsed: &ParsedLevels<'_>) -> Vec<CriterionSource> {
    let mut criteria_sources = Vec::new();
    if parsed.criteria.fta.is_some() {
        criteria_sources.push(CriterionSource {
            criterion: "FTA".into(),
            source: fta::SOURCE.into(),
        });
    }
    if parsed.criteria.din.is_some() {
        criteria_sources.push(CriterionSource {
            criterion: "DIN 4150-2".into(),
            source: din_4150_2::SOURCE.into(),
        });
    }
    criteria_sources
}

/// Every situation's levels at its distances, with the first assessment (for the warnings)
/// and each model vehicle's parameters as used.
type SituationsComputed = (
    Vec<SituationLevels>,
    Option<AssessmentResult>,
    Vec<Option<VehicleModelUsed>>,
);

fn situation_levels(
    parsed: &ParsedLevels<'_>,
    cache: &ModelCache,
    budget: &ModelBudget,
) -> Result<SituationsComputed, ApiError> {
    let mut model_parameters = vec![None; parsed.vehicles.len()];
    let on_nominal_site = match parsed.model_site {
        ModelForceDensitySite::Situation if parsed.has_models() => None,
        _ => Some(vehicles_on_site(
            &parsed.vehicles,
            Some((parsed.nominal_site, "/model_force_density")),
            cache,
            budget,
            &mut model_parameters,
        )?),
    };
    let mut situations = Vec::with_capacity(parsed.situations.len());
    let mut first_result = None;
    for (j, situation) in parsed.situations.iter().enumerate() {
        let vehicles: Vec<Vehicle> = match &on_nominal_site {
            Some(vehicles) => vehicles.clone(),
            None => vehicles_on_site(
                &parsed.vehicles,
                Some((&situation.model, &format!("/situations/{j}/site/track"))),
                cache,
                budget,
                &mut model_parameters,
            )?,
        };
        let sorted = situation.sorted_distances();
        let (tm_ls, cached) = situation.at(&sorted).line_transfer_mobilities(
            &format!("/situations/{j}/site"),
            cache,
            budget,
        )?;
        let mut distances = Vec::with_capacity(sorted.len());
        let mut building = None;
        for &distance_m in &situation.distances_m {
            let at = sorted
                .iter()
                .position(|&d| d == distance_m)
                .expect("a given distance is among the sorted ones");
            let profile = profile_at(situation, parsed.wm_convention, j, distance_m, &tm_ls[at])?;
            let result = assess_vehicles(parsed, &vehicles, &profile.weighting)?;
            distances.push(DistanceLevels {
                distance_m,
                line_transfer_mobility: spectrum(&tm_ls[at]),
                vehicles: vehicle_levels(parsed, &profile, &result),
            });
            building.get_or_insert_with(|| building_used(situation, &profile));
            first_result.get_or_insert(result);
        }
        situations.push(SituationLevels {
            id: situation.id.clone(),
            site: situation.echo.clone(),
            building: building.expect("a situation has at least one distance"),
            line_transfer_mobility_cached: cached,
            distances,
        });
    }
    Ok((situations, first_result, model_parameters))
}

pub fn compute(
    request: &LevelsRequest,
    catalogue: &ProfileCatalogue,
    cache: &ModelCache,
    budget: &ModelBudget,
    limits: RequestLimits,
) -> Result<LevelsResponse, ApiError> {
    let started = Instant::now();
    let parsed = parse(request, catalogue, limits)?;
    let (claim, frequencies) = admit_whole_request(&parsed, cache, budget)?;
    // The whole plan announced before the first situation starts: a job's progress never goes
    // back.
    let (situations, first_result, model_parameters) = announced(frequencies, || {
        situation_levels(&parsed, cache, &budget.admitted())
    })?;
    // Only the uncached work was claimed; it is done.
    claim.completed();
    Ok(LevelsResponse {
        reference_vehicle: parsed.ids[parsed.reference].clone(),
        warnings: warnings(&parsed, first_result.as_ref()),
        situations,
        model_parameters: parsed
            .ids
            .iter()
            .zip(model_parameters)
            .filter_map(|(id, used)| Some((id.clone(), used?)))
            .collect::<BTreeMap<_, _>>(),
        model_force_density: parsed.model_site,
        vibration_weighting: wm_convention_echo(parsed.wm_convention),
        criteria_sources: criteria_sources(&parsed),
        computation_time_ms: started.elapsed().as_secs_f64() * 1e3,
    })
}

pub fn compute_json(
    body: &[u8],
    catalogue: &ProfileCatalogue,
    cache: &ModelCache,
    budget: &ModelBudget,
    limits: RequestLimits,
) -> Result<Vec<u8>, ApiError> {
    json_to_json(body, |request: &LevelsRequest| {
        compute(request, catalogue, cache, budget, limits)
    })
}

/// The printable report (`Accept: text/html`) of a JSON body, naming the request by its
/// canonical form.
pub(crate) fn compute_report(
    body: &[u8],
    catalogue: &ProfileCatalogue,
    cache: &ModelCache,
    budget: &ModelBudget,
    limits: RequestLimits,
) -> Result<Vec<u8>, ApiError> {
    let request: LevelsRequest = parse_json(body)?;
    let response = compute(&request, catalogue, cache, budget, limits)?;
    let canonical = CanonicalRequest::of_json(body)?;
    levels_report(&request, &response, &canonical).map(String::into_bytes)
}

#[cfg(test)]
mod tests {
    use serde_json::{Value, json};

    use super::*;
    use crate::domain::reference::LineTransferMobility;
    use crate::domain::spectrum::BandSpectrum;

    /// The one-third-octave bands 1–250 Hz, as `POST /levels` takes a force density.
    const BANDS_HZ: [f64; 25] = [
        1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5,
        40.0, 50.0, 63.0, 80.0, 100.0, 125.0, 160.0, 200.0, 250.0,
    ];

    /// A vehicle given by its force density, `level_db` in every band, `tilt_db` more per band.
    fn vehicle(id: &str, level_db: f64, tilt_db: f64) -> Value {
        let levels: Vec<f64> = (0..BANDS_HZ.len())
            .map(|i| level_db + tilt_db * i as f64)
            .collect();
        json!({"id": id, "force_density": {"frequencies_hz": BANDS_HZ, "levels_db": levels}})
    }

    fn request(body: Value) -> LevelsRequest {
        serde_json::from_value(body).expect("a levels request's shape")
    }

    /// The TM_L of the nominal profile (version 4, 16 m), lowered by `drop_db` in every band.
    fn nominal_tm_l(
        catalogue: &ProfileCatalogue,
        drop_db: f64,
    ) -> BandSpectrum<LineTransferMobility> {
        let nominal = catalogue.resolve("nominal").expect("the nominal profile");
        BandSpectrum::from_canonical(
            nominal
                .bands
                .iter()
                .map(|b| (b.band, b.line_transfer_mobility_db - drop_db)),
        )
    }

    /// Every vehicle's levels at the first situation with `tm_l` at `distance_m`, with no model
    /// run: the given force densities combined with the TM_L and the building.
    fn levels_with(
        parsed: &ParsedLevels<'_>,
        distance_m: f64,
        tm_l: &BandSpectrum<LineTransferMobility>,
    ) -> Vec<VehicleLevels> {
        let vehicles: Vec<Vehicle> = parsed
            .vehicles
            .iter()
            .map(|v| match v {
                ParsedVehicle::Ready(v) => v.clone(),
                ParsedVehicle::Model(_) => panic!("a model vehicle needs a model run"),
            })
            .collect();
        let situation = &parsed.situations[0];
        let profile = profile_at(situation, parsed.wm_convention, 0, distance_m, tm_l)
            .expect("the building covers the bands");
        let result = assess_vehicles(parsed, &vehicles, &profile.weighting).expect("assessed");
        vehicle_levels(parsed, &profile, &result)
    }

    fn three_vehicles_at_one_situation() -> LevelsRequest {
        request(json!({
            "vehicles": [vehicle("A", 60.0, 0.0), vehicle("B", 63.0, 0.0), vehicle("C", 55.0, 0.4)],
            "reference_vehicle": "A",
            "situations": [{"id": "X", "distances_m": [16, 32]}],
        }))
    }

    #[test]
    fn the_reference_vehicle_differs_from_itself_by_0_db_and_an_offset_one_by_its_offset() {
        // ΔL = L_i − L_ref (paper §7): the reference's own difference is 0 dB exactly, and a
        // force density 3 dB higher in every band is 3 dB louder in vibration and noise alike.
        let catalogue = ProfileCatalogue::built_in();
        let given = three_vehicles_at_one_situation();
        let parsed = parse(&given, &catalogue, RequestLimits::default()).expect("valid");
        assert_eq!(parsed.reference, 0);
        let levels = levels_with(&parsed, 16.0, &nominal_tm_l(&catalogue, 0.0));
        assert_eq!(levels[0].id, "A");
        assert_eq!(levels[0].delta_vibration_db, 0.0);
        assert_eq!(levels[0].delta_noise_db, 0.0);
        assert!((levels[1].delta_vibration_db - 3.0).abs() < 1e-9);
        assert!((levels[1].delta_noise_db - 3.0).abs() < 1e-9);
        assert!((levels[1].vibration_db - levels[0].vibration_db - 3.0).abs() < 1e-9);
    }

    #[test]
    fn a_tm_l_lower_by_6_db_farther_away_lowers_every_level_by_6_db_but_no_difference() {
        // The building levels are L_F + TM_L + the building's terms, band by band: a TM_L that
        // decays by 6 dB from 16 m to 32 m lowers the floor velocity and room noise of every
        // band, and the overall levels, by 6 dB; the differences between vehicles stay.
        let catalogue = ProfileCatalogue::built_in();
        let given = three_vehicles_at_one_situation();
        let parsed = parse(&given, &catalogue, RequestLimits::default()).expect("valid");
        let near = levels_with(&parsed, 16.0, &nominal_tm_l(&catalogue, 0.0));
        let far = levels_with(&parsed, 32.0, &nominal_tm_l(&catalogue, 6.0));
        for (n, f) in near.iter().zip(&far) {
            assert!(
                (n.vibration_db - f.vibration_db - 6.0).abs() < 1e-9,
                "{}",
                n.id
            );
            assert!((n.noise_dba - f.noise_dba - 6.0).abs() < 1e-9, "{}", n.id);
            assert!((n.delta_vibration_db - f.delta_vibration_db).abs() < 1e-9);
            assert!((n.delta_noise_db - f.delta_noise_db).abs() < 1e-9);
            for (a, b) in [
                (&n.floor_velocity, &f.floor_velocity),
                (&n.room_noise, &f.room_noise),
            ] {
                assert_eq!(a.frequencies_hz, b.frequencies_hz);
                for (a, b) in a.levels_db.iter().zip(&b.levels_db) {
                    assert!((a - b - 6.0).abs() < 1e-9, "{a} vs {b}");
                }
            }
        }
    }

    #[test]
    fn at_the_nominal_tm_l_and_building_the_levels_are_the_nominal_profiles_tvis() {
        // Paper Eqs. 2–4 are the nominal special case of §7: the nominal site's TM_L at 16 m in
        // the nominal building gives each vehicle its TVIs under profile nominal (version 4).
        let catalogue = ProfileCatalogue::built_in();
        let given = three_vehicles_at_one_situation();
        let parsed = parse(&given, &catalogue, RequestLimits::default()).expect("valid");
        let levels = levels_with(&parsed, 16.0, &nominal_tm_l(&catalogue, 0.0));
        let nominal = catalogue.resolve("nominal").expect("the nominal profile");
        let vehicles: Vec<Vehicle> = parsed
            .vehicles
            .iter()
            .map(|v| match v {
                ParsedVehicle::Ready(v) => v.clone(),
                ParsedVehicle::Model(_) => unreachable!(),
            })
            .collect();
        let tvis = assess_vehicles(&parsed, &vehicles, &nominal.weighting).expect("assessed");
        for (levels, tvi) in levels.iter().zip(&tvis.vehicles) {
            assert!((levels.vibration_db - tvi.tvi_db.vibration).abs() < 1e-9);
            assert!((levels.noise_dba - tvi.tvi_db.noise).abs() < 1e-9);
        }
    }

    #[test]
    fn every_error_of_a_levels_request_is_found_at_its_pointer() {
        // One parse finds them all: a repeated distance, a receiver closer than 1 m, an unknown
        // building, an S-wave speed below 50 m/s, a repeated situation id, more DIN 4150-2
        // passages than the night has 30 s intervals (960), an unknown reference vehicle.
        let given = request(json!({
            "vehicles": [vehicle("A", 60.0, 0.0)],
            "reference_vehicle": "Q",
            "situations": [
                {"id": "X", "distances_m": [8, 8], "building": "castle"},
                {"id": "X", "distances_m": [0.5], "site": {"ground": {"s_wave_m_s": 10}}},
            ],
            "criteria": {"din_4150_2": {"area": "mixed", "period": "night", "passages": 961}},
        }));
        let catalogue = ProfileCatalogue::built_in();
        let error = parse(&given, &catalogue, RequestLimits::default())
            .err()
            .expect("refused");
        let found = error.field_pointers();
        for pointer in [
            "/situations/0/distances_m/1",
            "/situations/0/building",
            "/situations/1/id",
            "/situations/1/distances_m/0",
            "/situations/1/site/ground/s_wave_m_s",
            "/criteria/din_4150_2/passages",
            "/reference_vehicle",
        ] {
            assert!(
                found.iter().any(|p| p == pointer),
                "{pointer} not in {found:?}"
            );
        }
    }

    #[test]
    fn counts_past_the_limits_are_refused_at_their_pointer() {
        // MAX_VEHICLES (50) vehicles at most, and the server's --max-level-situations and
        // --max-level-distances: one more of each is refused where the list is.
        let catalogue = ProfileCatalogue::built_in();
        let limits = RequestLimits {
            max_level_situations: 2,
            max_level_distances: 3,
            ..RequestLimits::default()
        };
        let situation = |id: &str, distances: &[f64]| json!({"id": id, "distances_m": distances});
        let many: Vec<Value> = (0..=MAX_VEHICLES)
            .map(|i| vehicle(&format!("V{i}"), 60.0, 0.0))
            .collect();
        let too_many = request(json!({
            "vehicles": many,
            "situations": [situation("X", &[16.0]), situation("Y", &[16.0]), situation("Z", &[16.0])],
        }));
        let found = parse(&too_many, &catalogue, limits)
            .err()
            .expect("refused")
            .field_pointers();
        assert_eq!(found, ["/vehicles", "/situations"]);
        // At the limits, the same request is valid.
        let at_limits = request(json!({
            "vehicles": many[..MAX_VEHICLES],
            "situations": [situation("X", &[8.0, 16.0, 32.0]), situation("Y", &[16.0])],
        }));
        assert!(parse(&at_limits, &catalogue, limits).is_ok());
        let far_too_many = request(json!({
            "vehicles": [vehicle("A", 60.0, 0.0)],
            "situations": [situation("X", &[8.0, 16.0, 32.0, 64.0])],
        }));
        let found = parse(&far_too_many, &catalogue, limits)
            .err()
            .expect("refused")
            .field_pointers();
        assert_eq!(found, ["/situations/0/distances_m"]);
    }
}
