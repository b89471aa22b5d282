//! The `POST /studies/robustness` use case (paper §6, Table 5): the vehicles' force densities
//! predicted at each site, weighted with one profile, and how much their ΔTVI and classes move.

use std::collections::BTreeMap;
use std::time::Instant;

use crate::api::http::limits::RefusalAnswer;
use crate::domain::assessment::{
    Assessment, AssessmentError, BandPolicy, ForceDensitySource, Vehicle,
};
use crate::domain::classification::Threshold;
use crate::domain::force_density::MeanKind;
use crate::domain::indicator::PerIndicator;
use crate::domain::profile::{ProfileCatalogue, WeightingProfile};
use crate::domain::reference::ForceDensity;
use crate::domain::spectrum::BandSpectrum;
use crate::machinery::model_cache::ModelCache;

use crate::api::http::body::json_to_json;
use crate::api::http::problem::{ApiError, FieldError, escape_pointer_token};
use crate::api::input::assessment::Classes;
use crate::api::input::assessment::class;
use crate::api::input::ground_identification::answer::site_identification;
use crate::api::input::ground_identification::dto::SiteIdentification;
use crate::api::input::ground_identification::parse::ParsedIdentify;
use crate::api::input::parser::Parser;
use crate::api::input::site::echo::ground_echo;
use crate::api::input::site::parse::{self as site, ParsedSite};
use crate::api::input::spectrum::Spectrum;
use crate::api::input::transposition::parse::{
    GroundSource, ground_source, identifies_ground, refuse_identification_data,
};
use crate::api::input::vehicle_model::dto::{VehicleModelInput, VehicleModelUsed};
use crate::api::input::vehicle_model::parse::{ParsedVehicleModel, vehicle_model};
use crate::api::model_runs::ModelCost;
use crate::api::model_runs::ground_identification::{identified, uncached_identification};
use crate::api::model_runs::receptance::predicted_force_density;
use crate::api::model_runs::receptance::rail_receptance_table;
use crate::api::model_runs::receptance::uncached_receptance;
use crate::api::studies::dto::{
    RobustnessRequest, RobustnessResponse, SiteResult, SiteVehicle, StudySite, StudyVehicle,
    TransposedStudy, TranspositionInput, VehicleSpread,
};
use crate::domain::progress::announced;
use crate::machinery::model_budget::ModelBudget;

/// Most sites in one study: each may need its own receptance table (seconds).
pub(crate) const MAX_SITES: usize = 10;
/// Most vehicles in one study.
pub(crate) const MAX_VEHICLES: usize = 50;

/// Where a vehicle's force density at each site comes from.
enum StudySource {
    Model(Box<ParsedVehicleModel>),
    /// One per site, in the study's site order.
    Obtained(Vec<BandSpectrum<ForceDensity>>),
}

struct ParsedStudy<'p> {
    vehicles: Vec<(String, StudySource)>,
    reference: usize,
    sites: Vec<(String, ParsedSite)>,
    profile: &'p WeightingProfile,
    thresholds: PerIndicator<Threshold>,
    /// The reference site's index and the model whose predictions correct the force densities.
    transposition: Option<(usize, Box<ParsedVehicleModel>)>,
    /// Per site: its ground's identification from its TM_L, when it is to be identified.
    identify: Vec<Option<Box<ParsedIdentify>>>,
}

fn parse<'p>(
    request: &RobustnessRequest,
    catalogue: &'p ProfileCatalogue,
) -> Result<ParsedStudy<'p>, ApiError> {
    let mut parser = Parser::default();
    check_limits(&mut parser, request);
    if parser.error_count() > 0 {
        return Err(parser.into_error());
    }
    parser.unique_ids(request.vehicles.iter().map(|v| v.id.as_str()), "/vehicles");
    parser.bounded_labels(
        request.vehicles.iter().map(|v| v.label.as_deref()),
        "/vehicles",
    );
    parser.unique_ids(request.sites.iter().map(|s| s.id.as_str()), "/sites");
    let site_index: Vec<&str> = request.sites.iter().map(|s| s.id.as_str()).collect();
    let vehicles: Vec<Option<(String, StudySource)>> = request
        .vehicles
        .iter()
        .enumerate()
        .map(|(i, v)| study_vehicle(&mut parser, v, &site_index, &format!("/vehicles/{i}")))
        .collect();
    let reference = parser.reference_vehicle(
        request.reference_vehicle.as_deref(),
        request.vehicles.iter().map(|v| v.id.as_str()),
    );
    let sites: Vec<Option<StudySiteParsed>> = request
        .sites
        .iter()
        .enumerate()
        .map(|(j, s)| study_site(&mut parser, s, &format!("/sites/{j}")))
        .collect();
    let profile = study_profile(&mut parser, request.profile.as_deref(), catalogue);
    let thresholds = parser.thresholds(request.thresholds_db);
    let transposition = request
        .transposition
        .as_ref()
        .and_then(|given| transposition(&mut parser, request, given, &site_index, reference));
    let vehicles: Option<Vec<_>> = vehicles.into_iter().collect();
    let sites: Option<Vec<_>> = sites.into_iter().collect();
    let parsed = match (vehicles, reference, sites, profile) {
        (Some(vehicles), Some(reference), Some(sites), Some(profile))
            if request.transposition.is_none() || transposition.is_some() =>
        {
            let (sites, identify) = sites
                .into_iter()
                .map(|(id, site, identify)| ((id, site), identify))
                .unzip();
            Some(ParsedStudy {
                vehicles,
                reference,
                sites,
                profile,
                thresholds,
                transposition,
                identify,
            })
        }
        _ => None,
    };
    parser.finish(parsed)
}

/// How many vehicles and sites a study may have: past these, nothing else is parsed.
fn check_limits(parser: &mut Parser, request: &RobustnessRequest) {
    if !(2..=MAX_VEHICLES).contains(&request.vehicles.len()) {
        parser.error(
            "/vehicles",
            format!(
                "give 2 to {MAX_VEHICLES} vehicles, got {}",
                request.vehicles.len()
            ),
        );
    }
    if !(1..=MAX_SITES).contains(&request.sites.len()) {
        parser.error(
            "/sites",
            format!("give 1 to {MAX_SITES} sites, got {}", request.sites.len()),
        );
    }
}

/// One vehicle (at `pointer`): its model, or its force densities obtained at every site.
fn study_vehicle(
    parser: &mut Parser,
    vehicle: &StudyVehicle,
    site_index: &[&str],
    pointer: &str,
) -> Option<(String, StudySource)> {
    let source = match (&vehicle.model, &vehicle.force_densities) {
        (Some(m), None) => vehicle_model(
            parser,
            &m.vehicle,
            m.speed_km_h,
            &m.unevenness,
            &format!("{pointer}/model"),
        )
        .map(|parsed| StudySource::Model(Box::new(parsed))),
        (None, Some(given)) => obtained(
            parser,
            given,
            site_index,
            &format!("{pointer}/force_densities"),
        )
        .map(StudySource::Obtained),
        _ => {
            parser.error(pointer, "give one of model and force_densities");
            None
        }
    };
    source.map(|source| (vehicle.id.clone(), source))
}

/// A site's id, its parse, and its ground's identification when it is to be identified.
type StudySiteParsed = (String, ParsedSite, Option<Box<ParsedIdentify>>);

/// One site (at `pointer`), which must have a track for the vehicles to run on, and its
/// ground's identification when it is to be identified from the site's TM_L.
fn study_site(parser: &mut Parser, given: &StudySite, pointer: &str) -> Option<StudySiteParsed> {
    let parsed = site::site(parser, &given.site_input(), pointer)?;
    if parsed.model.site.track.rail().is_none() {
        parser.error(
            format!("{pointer}/track"),
            "vehicles need a track to run on: this site has track `none`",
        );
        return None;
    }
    let measured = given.measurement_site();
    let identify = if identifies_ground(&measured) {
        match ground_source(parser, &measured, pointer)? {
            GroundSource::Identify(identify) => Some(identify),
            GroundSource::Given(_) => None,
        }
    } else {
        refuse_identification_data(parser, &measured, pointer);
        None
    };
    Some((given.id.clone(), parsed, identify))
}

/// The profile `selector` names (default `nominal`); one without a track is an error, but is
/// still returned.
fn study_profile<'p>(
    parser: &mut Parser,
    selector: Option<&str>,
    catalogue: &'p ProfileCatalogue,
) -> Option<&'p WeightingProfile> {
    let selector = selector.unwrap_or("nominal");
    let profile = catalogue.resolve(selector);
    match profile {
        None => parser.error(
            "/profile",
            format!(
                "unknown profile \"{selector}\"; known: {}",
                catalogue.selectors().join(", ")
            ),
        ),
        // As in POST /tvi: force densities predicted on a track are weighted with a track's TM_L.
        Some(p) if p.site.is_none() => parser.error(
            "/profile",
            format!(
                "profile {}@{} has no track (soil only); a study weights force densities obtained \
                 on tracks: use nominal (version 4), nominal@3 or nominal@2",
                p.id, p.version
            ),
        ),
        Some(_) => {}
    }
    profile
}

/// The reference site's index and the parsed model vehicle of the transposition.
fn transposition(
    parser: &mut Parser,
    request: &RobustnessRequest,
    given: &TranspositionInput,
    site_index: &[&str],
    reference: Option<usize>,
) -> Option<(usize, Box<ParsedVehicleModel>)> {
    let Some(site) = site_index.iter().position(|id| *id == given.reference_site) else {
        parser.error(
            "/transposition/reference_site",
            format!("no site has id \"{}\"", given.reference_site),
        );
        return None;
    };
    let (model, pointer) = transposition_model(request, given, reference);
    vehicle_model(
        parser,
        &model.vehicle,
        model.speed_km_h,
        &model.unevenness,
        &pointer,
    )
    .map(|model| (site, Box::new(model)))
}

/// The transposition's model vehicle and where it was given.
fn transposition_model(
    request: &RobustnessRequest,
    given: &TranspositionInput,
    reference: Option<usize>,
) -> (VehicleModelInput, String) {
    // The reference vehicle's model by default, else the intercity coach at 100 km/h.
    let reference_model = reference
        .and_then(|r| request.vehicles.get(r))
        .and_then(|v| v.model.clone());
    match (&given.model, reference_model) {
        (Some(model), _) => (model.clone(), "/transposition/model".to_string()),
        (None, Some(model)) => (model, format!("/vehicles/{}/model", reference.unwrap_or(0))),
        (None, None) => (
            VehicleModelInput {
                speed_km_h: 100.0,
                ..VehicleModelInput::default()
            },
            "/transposition".to_string(),
        ),
    }
}

/// Force densities obtained at every site, by site id, in the study's site order.
fn obtained(
    parser: &mut Parser,
    given: &BTreeMap<String, Spectrum>,
    sites: &[&str],
    pointer: &str,
) -> Option<Vec<BandSpectrum<ForceDensity>>> {
    for id in given.keys().filter(|id| !sites.contains(&id.as_str())) {
        parser.error(
            format!("{pointer}/{}", escape_pointer_token(id)),
            "no site of the study has this id",
        );
    }
    let spectra: Vec<Option<BandSpectrum<ForceDensity>>> = sites
        .iter()
        .map(|id| match given.get(*id) {
            Some(spectrum) => {
                parser.spectrum(spectrum, &format!("{pointer}/{}", escape_pointer_token(id)))
            }
            None => {
                parser.error(pointer, format!("no force density for site \"{id}\""));
                None
            }
        })
        .collect();
    spectra.into_iter().collect()
}

/// Every vehicle's force density at every site (`[site][vehicle]`), the transposition model's
/// per site, and whether each site's receptance was cached.
type SiteForceDensities = (
    Vec<Vec<BandSpectrum<ForceDensity>>>,
    Vec<BandSpectrum<ForceDensity>>,
    Vec<bool>,
);

fn force_densities(
    study: &ParsedStudy<'_>,
    cache: &ModelCache,
    budget: &ModelBudget,
) -> Result<SiteForceDensities, ApiError> {
    let needs_model = study.transposition.is_some()
        || study
            .vehicles
            .iter()
            .any(|(_, source)| matches!(source, StudySource::Model(_)));
    let (mut all, mut transposition, mut cached) = (Vec::new(), Vec::new(), Vec::new());
    for (j, (_, site)) in study.sites.iter().enumerate() {
        let pointer = format!("/sites/{j}");
        // One request timeout for all sites: each gets what the previous ones left.
        let table = if needs_model {
            let (table, hit) =
                rail_receptance_table(&site.model, cache, budget, &format!("{pointer}/track"))?;
            cached.push(hit);
            Some(table)
        } else {
            cached.push(false);
            None
        };
        let mut at_site = Vec::with_capacity(study.vehicles.len());
        for (i, (_, source)) in study.vehicles.iter().enumerate() {
            let pointer = format!("/vehicles/{i}/model");
            at_site.push(match (source, &table) {
                (StudySource::Obtained(spectra), _) => spectra[j].clone(),
                (StudySource::Model(model), Some(table)) => {
                    predicted_force_density(model, table, &pointer)?
                }
                // `needs_model` holds whenever a vehicle is a model, so the table is there.
                (StudySource::Model(_), None) => {
                    return Err(ApiError::invalid(vec![FieldError::new(
                        pointer,
                        "no receptance table for this site",
                    )]));
                }
            });
        }
        if let (Some((_, model)), Some(table)) = (&study.transposition, &table) {
            transposition.push(predicted_force_density(model, table, "/transposition")?);
        }
        all.push(at_site);
    }
    Ok((all, transposition, cached))
}

/// One site's force densities weighted with the study's profile.
fn site_result(
    study: &ParsedStudy<'_>,
    j: usize,
    spectra: &[BandSpectrum<ForceDensity>],
    cached: bool,
    identification: Option<&SiteIdentification>,
) -> Result<SiteResult, ApiError> {
    let (id, site) = &study.sites[j];
    let vehicles: Vec<Vehicle> = spectra
        .iter()
        .map(|s| Vehicle {
            source: ForceDensitySource::Predicted(s.clone()),
        })
        .collect();
    let assessment = Assessment {
        vehicles: &vehicles,
        reference_vehicle: study.reference,
        weighting: &study.profile.weighting,
        band_policy: BandPolicy::Strict,
        mean: MeanKind::Arithmetic,
        thresholds: study.thresholds.clone(),
    };
    let result = assessment.evaluate().map_err(|error| {
        // Predicted force densities cover every band; obtained ones may not.
        let pointer = match &error {
            AssessmentError::MissingBands(missing) => missing
                .first()
                .map(|m| {
                    format!(
                        "/vehicles/{}/force_densities/{}",
                        m.vehicle,
                        escape_pointer_token(id)
                    )
                })
                .unwrap_or_default(),
            _ => format!("/sites/{j}"),
        };
        ApiError::invalid(vec![FieldError::new(
            pointer,
            format!("{error} at site {id}"),
        )])
    })?;
    Ok(SiteResult {
        id: id.clone(),
        site: site.echo.clone(),
        track_receptance_cached: cached,
        identification: identification.cloned(),
        vehicles: result
            .vehicles
            .iter()
            .zip(&study.vehicles)
            .map(|(v, (id, _))| SiteVehicle {
                id: id.clone(),
                vibration_db: v.tvi_db.vibration,
                noise_dba: v.tvi_db.noise,
                delta_vibration_db: v.delta_tvi_db.vibration,
                delta_noise_db: v.delta_tvi_db.noise,
                class: Classes {
                    vibration: class(v.class.vibration),
                    noise: class(v.class.noise),
                },
            })
            .collect(),
    })
}

/// Per vehicle: the spread of its ΔTVI over the sites and whether its class changes.
fn spreads(study: &ParsedStudy<'_>, sites: &[SiteResult]) -> Vec<VehicleSpread> {
    study
        .vehicles
        .iter()
        .enumerate()
        .map(|(i, (id, _))| {
            let at = |s: &SiteResult| s.vehicles[i].clone();
            VehicleSpread {
                id: id.clone(),
                delta_vibration_spread_db: spread(sites.iter().map(|s| at(s).delta_vibration_db)),
                delta_noise_spread_db: spread(sites.iter().map(|s| at(s).delta_noise_db)),
                vibration_class_changes: sites
                    .windows(2)
                    .any(|w| at(&w[0]).class.vibration != at(&w[1]).class.vibration),
                noise_class_changes: sites
                    .windows(2)
                    .any(|w| at(&w[0]).class.noise != at(&w[1]).class.noise),
            }
        })
        .collect()
}

/// `spectrum` + (reference − at_site) band by band, over the bands all three share.
fn transposed(
    spectrum: &BandSpectrum<ForceDensity>,
    reference: &BandSpectrum<ForceDensity>,
    at_site: &BandSpectrum<ForceDensity>,
) -> BandSpectrum<ForceDensity> {
    BandSpectrum::from_canonical(spectrum.iter().filter_map(|(band, level)| {
        Some((band, level + reference.get(band)? - at_site.get(band)?))
    }))
}

/// Every site's ground to identify, identified (through the cache) and put in its model and
/// echo; per site, what the identification reports.
fn identify_grounds(
    study: &mut ParsedStudy<'_>,
    cache: &ModelCache,
    budget: &ModelBudget,
) -> Result<Vec<Option<SiteIdentification>>, ApiError> {
    let mut reports = Vec::with_capacity(study.sites.len());
    for (j, ((_, site), identify)) in study.sites.iter_mut().zip(&study.identify).enumerate() {
        let Some(identify) = identify else {
            reports.push(None);
            continue;
        };
        let pointer = format!("/sites/{j}");
        let (found, cached) = identified(
            identify,
            cache,
            budget,
            &format!("{pointer}/line_transfer_mobilities"),
        )?;
        site.model.site.ground = found.ground.clone();
        site.echo.ground = Some(ground_echo(&found.ground));
        reports.push(Some(site_identification(&found, cached, &pointer)));
    }
    Ok(reports)
}

/// max − min.
fn spread(values: impl Iterator<Item = f64> + Clone) -> f64 {
    values.clone().fold(f64::NEG_INFINITY, f64::max) - values.fold(f64::INFINITY, f64::min)
}

pub fn compute(
    request: &RobustnessRequest,
    catalogue: &ProfileCatalogue,
    cache: &ModelCache,
    budget: &ModelBudget,
) -> Result<RobustnessResponse, ApiError> {
    let started = Instant::now();
    let mut study = parse(request, catalogue)?;
    // Every new site's receptance together against the request timeout, before any work.
    let needs_model = study.transposition.is_some()
        || study
            .vehicles
            .iter()
            .any(|(_, source)| matches!(source, StudySource::Model(_)));
    let receptances: ModelCost = if needs_model {
        study
            .sites
            .iter()
            .map(|(_, site)| uncached_receptance(&site.model, cache))
            .sum()
    } else {
        ModelCost::NONE
    };
    let identifications: ModelCost = (study.identify.iter().flatten())
        .map(|identify| uncached_identification(identify, cache))
        .sum();
    let total = receptances + identifications;
    let claim = budget.admit(total.seconds).map_err(|refusal| {
        refusal.at("/sites", |reason| {
            format!(
                "the sites not yet cached together: {reason}; or send fewer sites at once \
                 (computed sites stay cached)"
            )
        })
    })?;
    // The whole plan announced before the first site starts: a job's progress never goes back.
    let (identified, (spectra, transposition_spectra, cached)) =
        announced(total.frequencies, || {
            let identified = identify_grounds(&mut study, cache, &budget.admitted())?;
            let spectra = force_densities(&study, cache, &budget.admitted())?;
            Ok::<_, ApiError>((identified, spectra))
        })?;
    claim.completed();
    let sites = (0..study.sites.len())
        .map(|j| site_result(&study, j, &spectra[j], cached[j], identified[j].as_ref()))
        .collect::<Result<Vec<_>, _>>()?;
    let transposed_study = match &study.transposition {
        None => None,
        Some((reference_site, model)) => {
            let reference = &transposition_spectra[*reference_site];
            let corrected = (0..study.sites.len())
                .map(|j| {
                    let at_site = &transposition_spectra[j];
                    let spectra: Vec<_> = spectra[j]
                        .iter()
                        .map(|s| transposed(s, reference, at_site))
                        .collect();
                    site_result(&study, j, &spectra, cached[j], identified[j].as_ref())
                })
                .collect::<Result<Vec<_>, _>>()?;
            Some(TransposedStudy {
                reference_site: study.sites[*reference_site].0.clone(),
                model_parameters: model.used.clone(),
                vehicles: spreads(&study, &corrected),
                sites: corrected,
            })
        }
    };
    let model_parameters: BTreeMap<String, VehicleModelUsed> = study
        .vehicles
        .iter()
        .filter_map(|(id, source)| match source {
            StudySource::Model(model) => Some((id.clone(), model.used.clone())),
            StudySource::Obtained(_) => None,
        })
        .collect();
    Ok(RobustnessResponse {
        profile: format!("{}@{}", study.profile.id, study.profile.version),
        reference_vehicle: study.vehicles[study.reference].0.clone(),
        vehicles: spreads(&study, &sites),
        sites,
        transposed: transposed_study,
        model_parameters,
        computation_time_ms: started.elapsed().as_secs_f64() * 1e3,
    })
}

pub fn compute_json(
    body: &[u8],
    catalogue: &ProfileCatalogue,
    cache: &ModelCache,
    budget: &ModelBudget,
) -> Result<Vec<u8>, ApiError> {
    json_to_json(body, |request: &RobustnessRequest| {
        compute(request, catalogue, cache, budget)
    })
}

#[cfg(test)]
mod tests {
    use serde_json::{Value, json};

    use super::*;
    use crate::domain::bands::Band;

    /// The one-third-octave bands 1–250 Hz, over which a study weights force densities.
    const BANDS_HZ: [f64; 25] = [
        1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5,
        40.0, 50.0, 63.0, 80.0, 100.0, 125.0, 160.0, 200.0, 250.0,
    ];

    /// A force density of `level_db` in every band, `tilt_db` more per band.
    fn force_density(level_db: f64, tilt_db: f64) -> Value {
        let levels: Vec<f64> = (0..BANDS_HZ.len())
            .map(|i| level_db + tilt_db * i as f64)
            .collect();
        json!({"frequencies_hz": BANDS_HZ, "levels_db": levels})
    }

    fn request(body: Value) -> RobustnessRequest {
        serde_json::from_value(body).expect("a study's shape")
    }

    /// A study of obtained force densities only: no vehicle model, so no model run.
    fn computed(body: Value) -> RobustnessResponse {
        compute(
            &request(body),
            &ProfileCatalogue::built_in(),
            &ModelCache::new(0),
            &ModelBudget::unlimited(),
        )
        .expect("a valid study")
    }

    #[test]
    fn a_difference_the_same_at_every_site_has_no_spread_and_the_reference_none() {
        // Paper §6, Table 5: the spread of a vehicle's ΔTVI is max − min over the sites. B is
        // 3 dB above the reference A at both sites (0 dB spread), C 3 dB above at S1 and 5 dB
        // at S2 (2 dB spread); A's own ΔTVI is 0 dB at every site.
        let answer = computed(json!({
            "vehicles": [
                {"id": "A", "force_densities": {"S1": force_density(60.0, 0.0), "S2": force_density(58.0, 0.2)}},
                {"id": "B", "force_densities": {"S1": force_density(63.0, 0.0), "S2": force_density(61.0, 0.2)}},
                {"id": "C", "force_densities": {"S1": force_density(63.0, 0.0), "S2": force_density(63.0, 0.2)}},
            ],
            "sites": [{"id": "S1"}, {"id": "S2", "track": {"type": "slab"}}],
        }));
        assert_eq!(answer.reference_vehicle, "A");
        assert_eq!(answer.profile, "nominal@4");
        assert_eq!(answer.sites.len(), 2);
        for site in &answer.sites {
            assert_eq!(site.vehicles[0].delta_vibration_db, 0.0, "{}", site.id);
            assert_eq!(site.vehicles[0].delta_noise_db, 0.0, "{}", site.id);
            assert!((site.vehicles[1].delta_vibration_db - 3.0).abs() < 1e-9);
            // Nothing was predicted, so no receptance table was asked for.
            assert!(!site.track_receptance_cached);
        }
        let spread = |i: usize| {
            let v = &answer.vehicles[i];
            (v.delta_vibration_spread_db, v.delta_noise_spread_db)
        };
        assert_eq!(spread(0), (0.0, 0.0));
        assert!(spread(1).0.abs() < 1e-9 && spread(1).1.abs() < 1e-9);
        assert!(!answer.vehicles[1].vibration_class_changes);
        assert!((spread(2).0 - 2.0).abs() < 1e-9 && (spread(2).1 - 2.0).abs() < 1e-9);
        assert!(answer.model_parameters.is_empty());
    }

    #[test]
    fn transposing_adds_the_models_difference_between_the_sites_band_by_band() {
        // L_F,transposed = L_F + (L_F,model at the reference site − L_F,model at this site), in
        // each band the three share; a band one of them lacks is left out.
        let band = |hz: f64| Band::from_frequency(hz).expect("a band");
        let spectrum = |levels: &[(f64, f64)]| -> BandSpectrum<ForceDensity> {
            BandSpectrum::from_canonical(levels.iter().map(|&(hz, l)| (band(hz), l)))
        };
        let obtained = spectrum(&[(10.0, 60.0), (12.5, 61.0), (16.0, 62.0)]);
        let reference = spectrum(&[(10.0, 50.0), (12.5, 52.0), (16.0, 54.0)]);
        let at_site = spectrum(&[(10.0, 48.0), (12.5, 53.0)]);
        let corrected = transposed(&obtained, &reference, &at_site);
        let bands: Vec<(Band, f64)> = corrected.iter().collect();
        assert_eq!(bands, [(band(10.0), 62.0), (band(12.5), 60.0)]);
        // At the reference site itself, nothing moves.
        assert_eq!(transposed(&obtained, &reference, &reference), obtained);
    }

    #[test]
    fn every_error_of_a_study_is_found_at_its_pointer() {
        // One parse finds them all: a force density for a site the study does not have, none
        // for one it has, a vehicle with no source, a site without a track (vehicles run on
        // one), a soil-only profile (nominal@1), an unknown reference vehicle and transposition
        // site.
        let given = request(json!({
            "vehicles": [
                {"id": "A", "force_densities": {"S1": force_density(60.0, 0.0), "S2": force_density(60.0, 0.0),
                                                "S9": force_density(60.0, 0.0)}},
                {"id": "B", "force_densities": {"S1": force_density(60.0, 0.0)}},
                {"id": "C"},
            ],
            "sites": [{"id": "S1"}, {"id": "S2", "track": {"type": "none"}}],
            "profile": "nominal@1",
            "reference_vehicle": "Q",
            "transposition": {"reference_site": "S7"},
        }));
        let catalogue = ProfileCatalogue::built_in();
        let found = parse(&given, &catalogue)
            .err()
            .expect("refused")
            .field_pointers();
        for pointer in [
            "/vehicles/0/force_densities/S9",
            "/vehicles/1/force_densities",
            "/vehicles/2",
            "/sites/1/track",
            "/profile",
            "/reference_vehicle",
            "/transposition/reference_site",
        ] {
            assert!(
                found.iter().any(|p| p == pointer),
                "{pointer} not in {found:?}"
            );
        }
    }

    #[test]
    fn a_study_compares_2_to_50_vehicles_at_1_to_10_sites() {
        // Past MAX_VEHICLES or MAX_SITES (each site may need seconds of model), or with nothing
        // to compare, the study is refused at the list before anything else is read.
        let catalogue = ProfileCatalogue::built_in();
        let vehicle = |id: String| json!({"id": id, "force_densities": {}});
        let sites: Vec<Value> = (0..=MAX_SITES)
            .map(|j| json!({"id": format!("S{j}")}))
            .collect();
        let one = request(json!({"vehicles": [vehicle("A".into())], "sites": sites}));
        assert_eq!(
            parse(&one, &catalogue)
                .err()
                .expect("refused")
                .field_pointers(),
            ["/vehicles", "/sites"]
        );
        let many: Vec<Value> = (0..=MAX_VEHICLES)
            .map(|i| vehicle(format!("V{i}")))
            .collect();
        let too_many = request(json!({"vehicles": many, "sites": []}));
        assert_eq!(
            parse(&too_many, &catalogue)
                .err()
                .expect("refused")
                .field_pointers(),
            ["/vehicles", "/sites"]
        );
        // At the limits the counts pass (what is wrong is then each vehicle's force densities).
        let at_limits =
            request(json!({"vehicles": many[..MAX_VEHICLES], "sites": sites[..MAX_SITES]}));
        let found = parse(&at_limits, &catalogue)
            .err()
            .expect("refused")
            .field_pointers();
        assert!(
            !found.iter().any(|p| p == "/vehicles" || p == "/sites"),
            "{found:?}"
        );
    }
}
