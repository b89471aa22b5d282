//! The `POST /force-density/predict` use case: a train over unevenness on a site, through the
//! vehicle–track interaction model, to axle forces and force density.

use std::time::Instant;

use crate::api::http::limits::RefusalAnswer;
use crate::domain::force_density::reference_offset_db;
use crate::domain::interaction::{BandForces, contact_receptance_db, predict_forces};
use crate::domain::profile::profile_bands;
use crate::machinery::model_cache::ModelCache;

use crate::api::force_density::dto::AxleForce;
use crate::api::force_density::dto::ForceDensityRequest;
use crate::api::force_density::dto::ForceDensityResponse;
use crate::api::force_density::dto::ForceDensityUsed;
use crate::api::http::body::json_to_json;
use crate::api::http::problem::{ApiError, FieldError};
use crate::api::input::parser::Parser;
use crate::api::input::prediction::dto::PredictRequest;
use crate::api::input::site::dto::SiteInput;
use crate::api::input::site::parse as site;
use crate::api::input::spectrum::Spectrum;
use crate::api::input::vehicle_model::parse::{ParsedVehicleModel, vehicle_model};
use crate::api::model_runs::receptance::ensure_finite;
use crate::api::model_runs::receptance::rail_receptance_table;
use crate::api::model_runs::receptance::uncached_receptance;
use crate::domain::interaction::INTERACTION_MODEL_VERSION;
use crate::machinery::model_budget::ModelBudget;

/// Band forces as the API gives them: the force density and the bands as a spectrum.
pub(crate) fn force_density_spectrum(forces: &[BandForces]) -> Spectrum {
    spectrum_of(forces, |b| b.force_density_db, "1 N/m^0.5")
}

fn spectrum_of(
    forces: &[BandForces],
    level: impl Fn(&BandForces) -> f64,
    reference: &str,
) -> Spectrum {
    Spectrum {
        frequencies_hz: forces.iter().map(|b| b.band.nominal_hz()).collect(),
        levels_db: forces.iter().map(level).collect(),
        reference: Some(reference.into()),
    }
}

struct ParsedRequest {
    model: ParsedVehicleModel,
    site: crate::domain::profile::SiteModel,
    /// Receiver distance for the passage's velocity level, if asked for.
    distance_m: Option<f64>,
    site_echo: SiteInput,
}

fn parse(request: &ForceDensityRequest) -> Result<ParsedRequest, ApiError> {
    let mut parser = Parser::default();
    let model = vehicle_model(
        &mut parser,
        &request.vehicle,
        request.speed_km_h,
        &request.unevenness,
        "",
    );
    let given_site = request.site.clone().unwrap_or_default();
    if given_site.building.is_some() {
        parser.error(
            "/site/building",
            "building terms do not enter a force density; use POST /tvi with a site for levels \
             in a building",
        );
    }
    if given_site.vibration_weighting.is_some() {
        parser.error(
            "/site/vibration_weighting",
            "a W_m convention does not enter a force density; use POST /tvi with a site, or \
             POST /levels, for weighted levels",
        );
    }
    // Every field left out is the nominal site's (profile `nominal` v3).
    let site = site::site(&mut parser, &given_site, "/site");
    let parsed = match (model, site) {
        (Some(model), Some(site)) => {
            let distance_m = given_site.distance_m.map(|_| site.distance_m);
            Some(ParsedRequest {
                model,
                site_echo: SiteInput {
                    distance_m,
                    ..site.echo
                },
                site: site.model,
                distance_m,
            })
        }
        _ => None,
    };
    parser.finish(parsed)
}

/// The `POST /transfer-mobility/predict` request for the TM_L to the receiver, if the request
/// asks for a velocity level: the site at its distance over the profile bands (those of the
/// force density).
fn receiver_request(parsed: &ParsedRequest) -> Option<PredictRequest> {
    let distance_m = parsed.distance_m?;
    let echo = &parsed.site_echo;
    Some(PredictRequest {
        track: echo.track.clone(),
        ground: echo.ground.clone(),
        distances_m: vec![distance_m],
        bands_hz: Some(profile_bands().iter().map(|b| b.nominal_hz()).collect()),
        band_averaging: echo.band_averaging,
        frequencies_per_band: echo.frequencies_per_band,
        coupling: echo.coupling,
    })
}

/// The passage's velocity level at the receiver: L_F + TM_L, TM_L from the track–ground model
/// (through the cache of `POST /transfer-mobility/predict`).
fn velocity_level(
    receiver: Option<&PredictRequest>,
    forces: &[BandForces],
    cache: &ModelCache,
    budget: &ModelBudget,
) -> Result<Option<Spectrum>, ApiError> {
    let Some(request) = receiver else {
        return Ok(None);
    };
    let prediction = crate::api::model_runs::prediction::compute(request, cache, budget)?;
    let tm_l = &prediction.transfer_mobilities[0].line_transfer_mobility;
    // L_v = L_F + TM_L − (the offset of L_F = L_v − TM_L + offset), +146.02 dB (method §2).
    let reference_change = -reference_offset_db();
    Ok(Some(Spectrum {
        frequencies_hz: tm_l.frequencies_hz.clone(),
        levels_db: forces
            .iter()
            .zip(&tm_l.levels_db)
            .map(|(b, tm)| b.force_density_db + tm + reference_change)
            .collect(),
        reference: Some("5e-8 m/s".into()),
    }))
}

pub fn compute(
    request: &ForceDensityRequest,
    cache: &ModelCache,
    budget: &ModelBudget,
) -> Result<ForceDensityResponse, ApiError> {
    let parsed = parse(request)?;
    // Both stages, the receptance and the TM_L to the receiver, admitted together before either
    // starts: one request timeout bounds them.
    let receiver = receiver_request(&parsed);
    let total = uncached_receptance(&parsed.site, cache).seconds
        + receiver.as_ref().map_or(0.0, |r| {
            crate::api::model_runs::prediction::uncached_seconds(r, cache)
        });
    let claim = budget
        .admit(total)
        .map_err(|refusal| refusal.at("/site", |reason| reason))?;
    let budget = &budget.admitted();
    let (table, cached) = rail_receptance_table(&parsed.site, cache, budget, "/site/track")?;
    let started = Instant::now();
    let model = &parsed.model;
    let forces = predict_forces(&model.vehicle, model.speed_m_s, &model.unevenness, &table)
        .map_err(|error| {
            ApiError::invalid(vec![FieldError::new(
                &model.unevenness_pointer,
                error.to_string(),
            )])
        })?;
    ensure_finite(&forces, "")?;
    let computation_time_ms = started.elapsed().as_secs_f64() * 1e3
        + if cached {
            0.0
        } else {
            table.computation_seconds * 1e3
        };
    let axle_forces = model
        .vehicle
        .axle_positions_m()
        .iter()
        .enumerate()
        .map(|(j, &position_m)| AxleForce {
            axle: j + 1,
            position_m,
            force: spectrum_of(&forces, |b| b.axle_force_db[j], "1 N"),
        })
        .collect();
    let velocity_level = velocity_level(receiver.as_ref(), &forces, cache, budget)?;
    claim.completed();
    Ok(ForceDensityResponse {
        force_density: force_density_spectrum(&forces),
        axle_forces,
        vehicle_receptance: spectrum_of(&forces, |b| b.vehicle_receptance_db, "1 m/N"),
        track_receptance: spectrum_of(&forces, |b| b.track_receptance_db, "1 m/N"),
        contact_receptance_db: contact_receptance_db(&model.vehicle),
        unevenness: spectrum_of(&forces, |b| b.unevenness_db, "1 um"),
        velocity_level,
        parameters_used: ForceDensityUsed {
            model: model.used.clone(),
            site: parsed.site_echo.clone(),
        },
        model_version: INTERACTION_MODEL_VERSION,
        computation_time_ms,
        track_receptance_cached: cached,
    })
}

pub fn compute_json(
    body: &[u8],
    cache: &ModelCache,
    budget: &ModelBudget,
) -> Result<Vec<u8>, ApiError> {
    json_to_json(body, |request: &ForceDensityRequest| {
        compute(request, cache, budget)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_site_left_out_is_the_nominal_profiles_site() {
        // The receptance cached at start-up for the nominal site (that of the default profile) is
        // the one a request without a site uses: the same parsed site model.
        let parsed = parse(&ForceDensityRequest {
            speed_km_h: 100.0,
            ..ForceDensityRequest::default()
        })
        .expect("valid");
        assert_eq!(parsed.site, crate::domain::profile::nominal_site());
        assert_eq!(parsed.distance_m, None);
    }
}
