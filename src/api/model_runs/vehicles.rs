//! Vehicles made ready for an assessment: each `model` vehicle's force density predicted on its
//! site.

use crate::api::http::problem::ApiError;
use crate::api::http::problem::FieldError;
use crate::api::input::vehicle_model::dto::VehicleModelUsed;
use crate::api::input::vehicle_model::parse::ParsedVehicleModel;
use crate::api::input::vehicles::ParsedVehicle;
use crate::api::model_runs::receptance::predicted_force_density;
use crate::api::model_runs::receptance::rail_receptance_table;
use crate::domain::assessment::ForceDensitySource;
use crate::domain::assessment::Vehicle;
use crate::domain::reference::ForceDensity;
use crate::domain::spectrum::BandSpectrum;
use crate::machinery::model_budget::ModelBudget;
use crate::machinery::model_cache::ModelCache;

/// The vehicles ready for an assessment: every `model` vehicle's force density predicted on
/// `site` (identical models once; `site_pointer` is where a site without a track is reported),
/// its parameters put in `model_parameters`.
pub(crate) fn vehicles_on_site(
    vehicles: &[ParsedVehicle],
    site: Option<(&crate::domain::profile::SiteModel, &str)>,
    cache: &ModelCache,
    budget: &ModelBudget,
    model_parameters: &mut [Option<VehicleModelUsed>],
) -> Result<Vec<Vehicle>, ApiError> {
    let table = match site {
        Some((site, pointer))
            if vehicles
                .iter()
                .any(|v| matches!(v, ParsedVehicle::Model(_))) =>
        {
            Some(rail_receptance_table(site, cache, budget, pointer)?.0)
        }
        _ => None,
    };
    // Identical models (the same parameters, speed and spectrum, compared as domain values) are
    // computed once.
    let mut computed: Vec<(&ParsedVehicleModel, BandSpectrum<ForceDensity>)> = Vec::new();
    let mut ready = Vec::with_capacity(vehicles.len());
    for (index, vehicle) in vehicles.iter().enumerate() {
        let model = match vehicle {
            ParsedVehicle::Ready(v) => {
                ready.push(v.clone());
                continue;
            }
            ParsedVehicle::Model(model) => model.as_ref(),
        };
        let pointer = format!("/vehicles/{index}/model");
        let Some(table) = &table else {
            return Err(ApiError::invalid(vec![FieldError::new(
                pointer,
                "no site to predict this force density on",
            )]));
        };
        let same = |other: &ParsedVehicleModel| {
            other.vehicle == model.vehicle
                && other.speed_m_s == model.speed_m_s
                && other.unevenness == model.unevenness
        };
        let spectrum = match computed.iter().find(|(other, _)| same(other)) {
            Some((_, spectrum)) => spectrum.clone(),
            None => {
                let spectrum = predicted_force_density(model, table, &pointer)?;
                computed.push((model, spectrum.clone()));
                spectrum
            }
        };
        model_parameters[index] = Some(model.used.clone());
        ready.push(Vehicle {
            source: ForceDensitySource::Predicted(spectrum),
        });
    }
    Ok(ready)
}
