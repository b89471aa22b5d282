//! Parsing API requests into validated domain types, collecting every offending field with its
//! JSON pointer (parse, don't validate).

use std::collections::HashMap;
use std::sync::Arc;

use crate::domain::assessment::{BandPolicy, ForceDensitySource, Measurement, Vehicle};
use crate::domain::bands::Band;
use crate::domain::classification::Threshold;
use crate::domain::force_density::MeanKind;
use crate::domain::indicator::PerIndicator;
use crate::domain::line_transfer_mobility::{
    Impact, ImpactError, LineFromImpacts, line_from_impacts,
};
use crate::domain::profile::{
    ProfileCatalog, SiteProfileError, WeightingProfile, WeightingSet, site_profile,
};
use crate::domain::reference::{
    ForceDensity, LineTransferMobility, PointTransferMobility, Quantity, Reference, Velocity,
};
use crate::domain::spectrum::{BandSpectrum, SpectrumError};
use crate::model_cache::ModelCache;

use crate::api::http::limits::{BudgetRefusal, ModelBudget, RequestLimits};
use crate::api::http::problem::{ApiError, FieldError, FieldErrors};
use crate::api::input::site::dto::SiteInput;
use crate::api::input::spectrum::Spectrum;
use crate::api::input::time_history::dto as dto_time_history;
use crate::api::input::time_history::parse as time_history;
use crate::api::input::vehicle_model::dto::VehicleModelUsed;
use crate::api::input::vehicle_model::parse::{
    ParsedVehicleModel, predicted_force_density, rail_receptance_table,
    uncached_receptance_seconds, vehicle_model,
};
use crate::api::tvi::request::{self as dto, TviRequest};

/// Where the weighting of an assessment comes from.
// One per request: its size does not matter.
#[allow(clippy::large_enum_variant)]
pub enum WeightingChoice<'p> {
    Profile(&'p WeightingProfile),
    Custom(WeightingSet),
    /// A site profile computed (or cached) for the request, with its parameters as used.
    Site {
        profile: Arc<WeightingProfile>,
        echo: Box<SiteInput>,
    },
}

impl WeightingChoice<'_> {
    pub fn weighting(&self) -> &WeightingSet {
        match self {
            WeightingChoice::Profile(profile) => &profile.weighting,
            WeightingChoice::Custom(set) => set,
            WeightingChoice::Site { profile, .. } => &profile.weighting,
        }
    }
}

/// Where the profiles of `POST /tvi` come from: the built-in catalogue, and the track–ground
/// model (through its cache) for site profiles.
#[derive(Clone, Copy)]
pub struct ProfileSources<'p> {
    pub catalog: &'p ProfileCatalog,
    pub model_cache: &'p ModelCache,
    /// What a site profile's computation may use.
    pub model_budget: &'p ModelBudget,
}

/// A `POST /tvi` request in domain terms.
pub struct ParsedTviRequest<'p> {
    pub vehicles: Vec<Vehicle>,
    /// Warnings found while parsing, each with a pointer under `/vehicles/{i}`.
    pub notes: Vec<Note>,
    pub reference_vehicle: usize,
    pub weighting: WeightingChoice<'p>,
    pub band_policy: BandPolicy,
    pub mean: MeanKind,
    pub thresholds: PerIndicator<Threshold>,
    /// Per vehicle: the parameters a `model` vehicle's force density was predicted with.
    pub model_parameters: Vec<Option<VehicleModelUsed>>,
}

/// Longest id of a vehicle, site or situation: ids are echoed in every answer and in logs.
pub const MAX_ID_CHARS: usize = 128;

/// Most `model` vehicles in one `POST /tvi`: each takes a few milliseconds once the site's
/// receptance is known; identical ones are computed once.
pub const MAX_MODEL_VEHICLES: usize = 200;

/// A vehicle as parsed: ready, or a model whose force density needs the weighting's site.
// A ready vehicle holds its spectra inline (no allocation); a model one is rarer and boxed.
#[allow(clippy::large_enum_variant)]
pub enum ParsedVehicle {
    Ready(Vehicle),
    Model(Box<ParsedVehicleModel>),
}

/// A warning found while parsing, passed on with the result.
#[derive(Clone, Debug, PartialEq)]
pub struct Note {
    pub code: String,
    pub pointer: String,
    pub detail: String,
    pub bands_hz: Vec<f64>,
}

/// Collects field errors, and warnings, while parsing.
#[derive(Default)]
pub struct Parser {
    errors: FieldErrors,
    pub notes: Vec<Note>,
    /// What the time-history analyses met while parsing may take: the budget of the request,
    /// whose timeout runs from its arrival and bounds them all; none: no limit.
    pub analysis_budget: Option<ModelBudget>,
    /// The request timeout (s) an analysis ran past: the request is answered 503, not 422.
    timed_out: Option<f64>,
}

impl Parser {
    /// A parser whose time-history analyses share `budget`.
    pub fn with_budget(budget: &ModelBudget) -> Self {
        Self {
            analysis_budget: Some(budget.clone()),
            ..Self::default()
        }
    }

    /// The analysis budget (its deadline and the time left follow from the request's arrival).
    pub fn analysis_budget(&self) -> ModelBudget {
        self.analysis_budget
            .clone()
            .unwrap_or_else(ModelBudget::unlimited)
    }

    /// An analysis ran past the request timeout of `limit_seconds`.
    pub fn time_out(&mut self, limit_seconds: f64) {
        self.timed_out = Some(limit_seconds);
    }

    /// The timeout an analysis ran into, if one did.
    pub fn timeout(&self) -> Option<ApiError> {
        self.timed_out
            .map(|limit_seconds| ApiError::Timeout { limit_seconds })
    }

    pub fn error(&mut self, pointer: impl Into<String>, detail: impl Into<String>) {
        self.errors.push(FieldError::new(pointer, detail));
    }

    /// How many errors have been found so far.
    pub fn error_count(&self) -> usize {
        self.errors.len()
    }

    /// `Ok(value)` when nothing was wrong, else every error found (or the timeout an analysis
    /// ran into).
    pub fn finish<T>(self, value: Option<T>) -> Result<T, ApiError> {
        if let Some(timeout) = self.timeout() {
            return Err(timeout);
        }
        match value {
            Some(value) if self.errors.is_empty() => Ok(value),
            _ => Err(ApiError::Invalid(self.errors)),
        }
    }

    /// The reference a label names for quantity `Q` (its canonical one when absent).
    pub fn reference<Q: Quantity>(
        &mut self,
        label: Option<&str>,
        pointer: &str,
    ) -> Option<Reference> {
        let Some(label) = label else {
            return Some(Q::canonical_reference());
        };
        let parsed = Q::parse_reference(label);
        if parsed.is_none() {
            let accepted: Vec<String> = Q::references()
                .iter()
                .map(|r| format!("\"{}\"", r.label))
                .collect();
            self.error(
                pointer,
                format!(
                    "unknown reference \"{label}\" for a {}; accepted: {}",
                    Q::NAME,
                    accepted.join(", ")
                ),
            );
        }
        parsed
    }

    /// A spectrum of quantity `Q` at `pointer`.
    pub fn spectrum<Q: Quantity>(
        &mut self,
        spectrum: &Spectrum,
        pointer: &str,
    ) -> Option<BandSpectrum<Q>> {
        let errors_before = self.errors.len();
        let reference = self.reference::<Q>(
            spectrum.reference.as_deref(),
            &format!("{pointer}/reference"),
        );
        if spectrum.frequencies_hz.is_empty() {
            self.error(
                format!("{pointer}/frequencies_hz"),
                "must list at least one band",
            );
        }
        if spectrum.frequencies_hz.len() != spectrum.levels_db.len() {
            self.error(
                format!("{pointer}/levels_db"),
                format!(
                    "has {} values but frequencies_hz has {}; give one level per band",
                    spectrum.levels_db.len(),
                    spectrum.frequencies_hz.len()
                ),
            );
        }
        let mut bands = Vec::with_capacity(spectrum.frequencies_hz.len());
        for (index, &frequency) in spectrum.frequencies_hz.iter().enumerate() {
            match Band::from_frequency(frequency) {
                Ok(band) => bands.push(band),
                Err(error) => self.error(
                    format!("{pointer}/frequencies_hz/{index}"),
                    error.to_string(),
                ),
            }
        }
        if self.errors.len() > errors_before {
            return None;
        }
        let reference = reference?;
        match BandSpectrum::from_levels(
            bands.into_iter().zip(spectrum.levels_db.iter().copied()),
            reference,
        ) {
            Ok(parsed) => Some(parsed),
            Err(errors) => {
                for error in errors {
                    match error {
                        SpectrumError::DuplicateBand { index, .. } => self.error(
                            format!("{pointer}/frequencies_hz/{index}"),
                            error.to_string(),
                        ),
                        SpectrumError::LevelOutOfRange { index, .. } => {
                            self.error(format!("{pointer}/levels_db/{index}"), error.to_string())
                        }
                    }
                }
                None
            }
        }
    }

    pub fn vehicle(&mut self, vehicle: &dto::Vehicle, pointer: &str) -> Option<ParsedVehicle> {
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
            (_, Some(force_density)) => ForceDensitySource::Given(
                self.spectrum::<ForceDensity>(force_density, &format!("{pointer}/force_density"))?,
            ),
            (Some(measurements), None) => {
                if measurements.is_empty() {
                    self.error(
                        format!("{pointer}/measurements"),
                        "must hold at least one measurement",
                    );
                    return None;
                }
                let parsed: Vec<Option<Measurement>> = measurements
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
        Some(ParsedVehicle::Ready(Vehicle { source }))
    }

    /// A positive finite distance in metres, if given.
    pub fn distance(&mut self, value: Option<f64>, pointer: &str) -> Option<f64> {
        let distance = value?;
        if distance.is_finite() && distance > 0.0 {
            Some(distance)
        } else {
            self.error(
                pointer,
                format!("must be a positive distance in metres, got {distance}"),
            );
            None
        }
    }

    /// TM_L from impacts along the line (`POST /transfer-mobility/line` and measurements).
    pub fn impact_line(
        &mut self,
        line: &dto::ImpactLine,
        pointer: &str,
    ) -> Option<LineFromImpacts> {
        let impacts: Vec<Option<Impact>> = line
            .impacts
            .iter()
            .enumerate()
            .map(|(index, impact)| {
                let spectrum = self.spectrum::<PointTransferMobility>(
                    &impact.point_transfer_mobility,
                    &format!("{pointer}/impacts/{index}/point_transfer_mobility"),
                )?;
                Some(Impact {
                    position_m: impact.position_m,
                    point_transfer_mobility: spectrum,
                })
            })
            .collect();
        let impacts: Vec<Impact> = impacts.into_iter().collect::<Option<_>>()?;
        match line_from_impacts(&impacts) {
            Ok(line) => {
                if !line.partial_bands.is_empty() {
                    self.note(
                        "partial_impact_bands",
                        format!("{pointer}/impacts"),
                        "bands some impacts lack, left out of the line transfer mobility",
                        &line.partial_bands,
                    );
                }
                Some(line)
            }
            Err(errors) => {
                for error in errors {
                    let at = match &error {
                        ImpactError::NonFinitePosition { index, .. }
                        | ImpactError::DuplicatePosition { index, .. } => {
                            format!("{pointer}/impacts/{index}/position_m")
                        }
                        ImpactError::TooFewImpacts | ImpactError::NoCommonBand => {
                            format!("{pointer}/impacts")
                        }
                    };
                    self.error(at, error.to_string());
                }
                None
            }
        }
    }

    /// Records a warning to pass on with the result.
    pub fn note(&mut self, code: &str, pointer: String, what: &str, bands: &[Band]) {
        let list: Vec<String> = bands.iter().map(|b| b.nominal_hz().to_string()).collect();
        self.notes.push(Note {
            code: code.to_string(),
            pointer,
            detail: format!("{what}: {} Hz", list.join(", ")),
            bands_hz: bands.iter().map(|b| b.nominal_hz()).collect(),
        });
    }

    fn measurement(
        &mut self,
        measurement: &dto::Measurement,
        pointer: &str,
    ) -> Option<Measurement> {
        let velocity_distance_m =
            self.distance(measurement.distance_m, &format!("{pointer}/distance_m"));
        let mut transfer_mobility_distance_m = self.distance(
            measurement.transfer_mobility_distance_m,
            &format!("{pointer}/transfer_mobility_distance_m"),
        );
        let velocity = match (
            &measurement.velocity_level,
            &measurement.velocity_time_history,
        ) {
            (Some(spectrum), None) => {
                self.spectrum::<Velocity>(spectrum, &format!("{pointer}/velocity_level"))
            }
            (None, Some(record)) => {
                self.time_history(record, &format!("{pointer}/velocity_time_history"))
            }
            (Some(_), Some(_)) => {
                self.error(
                    pointer,
                    "give velocity_level or velocity_time_history, not both",
                );
                None
            }
            (None, None) => {
                self.error(
                    pointer,
                    "give velocity_level (band levels) or velocity_time_history (the recorded signal)",
                );
                None
            }
        };
        let transfer_mobility = match (
            &measurement.transfer_mobility,
            &measurement.point_transfer_mobilities,
        ) {
            (Some(_), Some(_)) => {
                self.error(
                    pointer,
                    "give transfer_mobility or point_transfer_mobilities, not both",
                );
                None
            }
            (None, None) => {
                self.error(pointer, "give transfer_mobility (a line transfer mobility) or point_transfer_mobilities (impacts along the line)");
                None
            }
            (Some(spectrum), None) => self.spectrum::<LineTransferMobility>(
                spectrum,
                &format!("{pointer}/transfer_mobility"),
            ),
            (None, Some(line)) => {
                let line_pointer = format!("{pointer}/point_transfer_mobilities");
                let receiver = self.distance(
                    line.receiver_distance_m,
                    &format!("{line_pointer}/receiver_distance_m"),
                );
                transfer_mobility_distance_m = transfer_mobility_distance_m.or(receiver);
                self.impact_line(line, &line_pointer)
                    .map(|l| l.line_transfer_mobility)
            }
        };
        let noise_floor = match &measurement.transfer_mobility_noise_floor {
            None => None,
            Some(floor) => Some(self.spectrum::<LineTransferMobility>(
                floor,
                &format!("{pointer}/transfer_mobility_noise_floor"),
            )?),
        };
        Some(Measurement {
            velocity: velocity?,
            transfer_mobility: transfer_mobility?,
            velocity_distance_m,
            transfer_mobility_distance_m,
            transfer_mobility_noise_floor: noise_floor,
        })
    }

    /// The velocity levels of a recorded passage (as `POST /spectra/time-history` computes
    /// them), with notes on the bands left out or uncertain.
    fn time_history(
        &mut self,
        input: &dto_time_history::TimeHistoryRequest,
        pointer: &str,
    ) -> Option<BandSpectrum<Velocity>> {
        let parsed = time_history::parse(self, input, pointer)?;
        let analysis = time_history::run(self, &parsed, pointer)?;
        let dropped: Vec<Band> = analysis.dropped.iter().map(|d| d.band()).collect();
        if !dropped.is_empty() {
            self.note(
                "time_history_bands_left_out",
                pointer.to_string(),
                "bands the record cannot give (sampling rate, record length or silence; POST /spectra/time-history says which)",
                &dropped,
            );
        }
        let uncertain: Vec<Band> = analysis.warnings.iter().map(|w| w.band()).collect();
        if !uncertain.is_empty() {
            self.note(
                "time_history_bands_uncertain",
                pointer.to_string(),
                "bands whose level is uncertain (filter not settled at the window's start, or a short window for the bandwidth)",
                &uncertain,
            );
        }
        Some(time_history::velocity_spectrum(&analysis, &parsed))
    }

    /// An error at `{prefix}/{i}/id` for every empty, over-long or control-character id and
    /// every repeat of an earlier one.
    pub fn unique_ids<'a>(&mut self, ids: impl Iterator<Item = &'a str>, prefix: &str) {
        let mut first_by_id: HashMap<&str, usize> = HashMap::new();
        for (index, id) in ids.enumerate() {
            if id.trim().is_empty() {
                self.error(format!("{prefix}/{index}/id"), "must not be empty");
            } else if id.chars().count() > MAX_ID_CHARS {
                self.error(
                    format!("{prefix}/{index}/id"),
                    format!(
                        "must be at most {MAX_ID_CHARS} characters, got {}",
                        id.chars().count()
                    ),
                );
            } else if id.chars().any(char::is_control) {
                self.error(
                    format!("{prefix}/{index}/id"),
                    "must not contain control characters (line breaks, tabs, escapes)",
                );
            } else if let Some(first) = first_by_id.get(id) {
                self.error(
                    format!("{prefix}/{index}/id"),
                    format!("duplicate id \"{id}\" (first at {prefix}/{first}/id)"),
                );
            } else {
                first_by_id.insert(id, index);
            }
        }
    }

    /// The index of the vehicle `given` names among `ids` (method §7: default the first).
    pub fn reference_vehicle<'a>(
        &mut self,
        given: Option<&str>,
        mut ids: impl Iterator<Item = &'a str>,
    ) -> Option<usize> {
        let Some(id) = given else { return Some(0) };
        let found = ids.position(|v| v == id);
        if found.is_none() {
            self.error("/reference_vehicle", format!("no vehicle has id \"{id}\""));
        }
        found
    }

    /// `thresholds_db` with the defaults filled in (method §7: 1.0 and 1.5 dB).
    pub fn thresholds(&mut self, given: Option<dto::Thresholds>) -> PerIndicator<Threshold> {
        let given = given.unwrap_or(dto::Thresholds {
            vibration: None,
            noise: None,
        });
        PerIndicator {
            vibration: self.threshold(
                given.vibration,
                Threshold::VIBRATION_DEFAULT,
                "/thresholds_db/vibration",
            ),
            noise: self.threshold(
                given.noise,
                Threshold::NOISE_DEFAULT,
                "/thresholds_db/noise",
            ),
        }
    }

    fn threshold(&mut self, value: Option<f64>, default: Threshold, pointer: &str) -> Threshold {
        match value {
            None => default,
            Some(db) => Threshold::new(db).unwrap_or_else(|| {
                self.error(
                    pointer,
                    format!("must be a positive number of dB, got {db}"),
                );
                default
            }),
        }
    }
}

/// The vehicles with every `model` vehicle's force density predicted on the weighting's site
/// (identical models once), or the errors of those that cannot be.
fn predict_models(
    vehicles: Vec<Option<ParsedVehicle>>,
    weighting: &WeightingChoice<'_>,
    sources: ProfileSources<'_>,
    budget: &ModelBudget,
    model_parameters: &mut [Option<VehicleModelUsed>],
) -> Result<Option<Vec<Vehicle>>, ApiError> {
    let vehicles: Vec<ParsedVehicle> = match vehicles.into_iter().collect() {
        Some(vehicles) => vehicles,
        None => return Ok(None),
    };
    let Some(first_model) = vehicles
        .iter()
        .position(|v| matches!(v, ParsedVehicle::Model(_)))
    else {
        return vehicles_on_site(
            &vehicles,
            None,
            sources.model_cache,
            budget,
            model_parameters,
        )
        .map(Some);
    };
    let site = match weighting {
        WeightingChoice::Profile(profile) => profile.site.as_ref().ok_or_else(|| {
            format!(
                "profile {}@{} has no track (soil only) to predict a force density on; use \
                 profile nominal (version 4), nominal@3, nominal@2 or a site",
                profile.id, profile.version
            )
        }),
        WeightingChoice::Site { profile, .. } => profile
            .site
            .as_ref()
            .ok_or_else(|| "the site profile has no track model".to_string()),
        WeightingChoice::Custom(_) => Err("a custom weighting has no site to predict a force \
            density on; use a profile with a track (nominal, nominal@2) or a site"
            .to_string()),
    };
    let pointer = format!("/vehicles/{first_model}/model");
    let site = site.map_err(|detail| ApiError::invalid(vec![FieldError::new(&pointer, detail)]))?;
    vehicles_on_site(
        &vehicles,
        Some((site, &pointer)),
        sources.model_cache,
        budget,
        model_parameters,
    )
    .map(Some)
}

/// The vehicles ready for an assessment: every `model` vehicle's force density predicted on
/// `site` (identical models once; `site_pointer` is where a site without a track is reported),
/// its parameters put in `model_parameters`.
pub fn vehicles_on_site(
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

/// Parses a `POST /tvi` request against the profiles of `sources`; a site profile is computed
/// (or taken from the cache) only once everything else in the request is valid.
pub fn parse_tvi_request<'p>(
    request: &TviRequest,
    sources: ProfileSources<'p>,
    limits: RequestLimits,
) -> Result<ParsedTviRequest<'p>, ApiError> {
    let catalog = sources.catalog;
    let mut parser = Parser::with_budget(sources.model_budget);
    // Limits first: a request over them is refused before any work is done on it.
    let measurements: usize = request
        .vehicles
        .iter()
        .map(|v| v.measurements.as_ref().map_or(0, Vec::len))
        .sum();
    if request.vehicles.len() > limits.max_vehicles {
        parser.error(
            "/vehicles",
            format!(
                "{} vehicles exceed the limit of {} per request (--max-vehicles)",
                request.vehicles.len(),
                limits.max_vehicles
            ),
        );
    }
    let models = request
        .vehicles
        .iter()
        .filter(|v| v.model.is_some())
        .count();
    if models > MAX_MODEL_VEHICLES {
        parser.error(
            "/vehicles",
            format!("{models} model vehicles exceed the limit of {MAX_MODEL_VEHICLES} per request"),
        );
    }
    if measurements > limits.max_measurements {
        parser.error(
            "/vehicles",
            format!("{measurements} measurements exceed the limit of {} per request (--max-measurements)", limits.max_measurements),
        );
    }
    if !parser.errors.is_empty() {
        return Err(parser.finish::<()>(None).unwrap_err());
    }

    if request.vehicles.is_empty() {
        parser.error("/vehicles", "must hold at least one vehicle");
    }
    parser.unique_ids(request.vehicles.iter().map(|v| v.id.as_str()), "/vehicles");
    let vehicles: Vec<Option<ParsedVehicle>> = request
        .vehicles
        .iter()
        .enumerate()
        .map(|(index, vehicle)| parser.vehicle(vehicle, &format!("/vehicles/{index}")))
        .collect();
    if let Some(timeout) = parser.timeout() {
        return Err(timeout);
    }

    let reference_vehicle = parser.reference_vehicle(
        request.reference_vehicle.as_deref(),
        request.vehicles.iter().map(|v| v.id.as_str()),
    );

    let alternatives = [
        request.profile.is_some(),
        request.weighting.is_some(),
        request.site.is_some(),
    ];
    let mut pending_site = None;
    let weighting = match (&request.profile, &request.weighting) {
        _ if alternatives.iter().filter(|&&given| given).count() > 1 => {
            let pointer = if request.site.is_some() {
                "/site"
            } else {
                "/weighting"
            };
            parser.error(
                pointer,
                "profile, weighting and site are alternatives: give one of them",
            );
            None
        }
        _ if request.site.is_some() => {
            pending_site = request.site.as_ref().and_then(|given| {
                crate::api::input::site::parse::site(&mut parser, given, "/site")
            });
            None
        }
        (_, Some(weighting)) => {
            let vibration = parser.spectrum(&weighting.vibration, "/weighting/vibration");
            let noise = parser.spectrum(&weighting.noise, "/weighting/noise");
            match (vibration, noise) {
                (Some(vibration), Some(noise)) => {
                    Some(WeightingChoice::Custom(WeightingSet { vibration, noise }))
                }
                _ => None,
            }
        }
        (selector, None) => {
            let selector = selector.as_deref().unwrap_or("nominal");
            let profile = catalog.resolve(selector);
            if profile.is_none() {
                parser.error(
                    "/profile",
                    format!(
                        "unknown profile \"{selector}\"; known: {}",
                        catalog.selectors().join(", ")
                    ),
                );
            }
            profile.map(WeightingChoice::Profile)
        }
    };

    let thresholds = parser.thresholds(request.thresholds_db);

    // A model vehicle needs a track to run on: say so before computing a site without one.
    let models_given = vehicles
        .iter()
        .any(|v| matches!(v, Some(ParsedVehicle::Model(_))));
    if models_given
        && pending_site
            .as_ref()
            .is_some_and(|site| site.model.site.track.rail().is_none())
    {
        parser.error(
            "/site/track",
            "model vehicles need a track to run on: this site has track `none`",
        );
    }

    // The costly part last, and only for an otherwise valid request that fits its budget: the
    // site's TM_L and, for model vehicles, its rail receptance, admitted together.
    let budget = sources.model_budget;
    let mut claim = None;
    if let Some(site) = pending_site.as_ref().filter(|_| parser.error_count() == 0) {
        let receptance = if models_given {
            uncached_receptance_seconds(&site.model, sources.model_cache)
        } else {
            0.0
        };
        match budget.admit(site.model.estimated_seconds(site.distance_m) + receptance) {
            Ok(admitted) => claim = Some(admitted),
            Err(BudgetRefusal::TooLong(reason)) => parser.error("/site", reason),
            Err(busy) => return Err(busy.at("/site", |reason| reason)),
        }
    }
    let budget = &match claim {
        Some(_) => budget.admitted(),
        None => budget.clone(),
    };
    let weighting = match pending_site {
        Some(site) if parser.error_count() == 0 => {
            let echo = site.profile_echo();
            let key = serde_json::to_string(&echo).expect("site parameters serialise");
            let deadline = budget.deadline();
            let computed = sources.model_cache.site_profile(key, || {
                site_profile(
                    &site.model,
                    site.distance_m,
                    &site.building,
                    site.wm_convention,
                    budget.threads,
                    deadline,
                )
            });
            match computed {
                Ok(profile) => Some(WeightingChoice::Site {
                    profile,
                    echo: Box::new(echo),
                }),
                Err(SiteProfileError::DeadlinePassed(_)) => return Err(budget.timeout()),
                Err(error) => {
                    parser.error("/site/building", error.to_string());
                    None
                }
            }
        }
        _ => weighting,
    };

    let mut model_parameters = vec![None; request.vehicles.len()];
    let vehicles = match (&weighting, parser.error_count()) {
        (Some(weighting), 0) => {
            predict_models(vehicles, weighting, sources, budget, &mut model_parameters)?
        }
        _ => None,
    };
    if let Some(claim) = claim {
        claim.completed();
    }
    let parsed = match (vehicles, reference_vehicle, weighting) {
        (Some(vehicles), Some(reference_vehicle), Some(weighting)) => Some(ParsedTviRequest {
            model_parameters,
            vehicles,
            notes: std::mem::take(&mut parser.notes),
            reference_vehicle,
            weighting,
            band_policy: match request.band_policy {
                dto::BandPolicy::Strict => BandPolicy::Strict,
                dto::BandPolicy::Common => BandPolicy::Common,
            },
            mean: match request.mean {
                dto::Mean::Arithmetic => MeanKind::Arithmetic,
                dto::Mean::Energetic => MeanKind::Energetic,
            },
            thresholds,
        }),
        _ => None,
    };
    parser.finish(parsed)
}
