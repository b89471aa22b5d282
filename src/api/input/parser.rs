//! The parser core: collects every error at its JSON pointer, and warnings, while request shapes
//! are parsed into domain types (parse, don't validate).

use crate::domain::readable::Readable;

use crate::api::http::problem::ApiError;
use crate::api::http::problem::FieldError;
use crate::api::http::problem::FieldErrors;
use crate::api::input::identifier;
use crate::api::input::spectrum::Spectrum;
use crate::api::input::warning::Warning;
use crate::domain::bands::Band;
use crate::domain::reference::Quantity;
use crate::domain::reference::Reference;
use crate::domain::spectrum::BandSpectrum;
use crate::domain::spectrum::SpectrumError;
use crate::machinery::model_budget::ModelBudget;
use std::collections::HashMap;
use std::collections::hash_map::Entry;

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// Longest id of a vehicle, site or situation: ids are echoed in every answer and in logs.
pub(crate) const MAX_ID_CHARS: usize = 128;

/// Longest label of a vehicle, in characters: a label is printed in every answer, table and
/// report row of its vehicle (3 KB labels on 10,000 vehicles once made a 115 MB report).
pub(crate) const MAX_LABEL_CHARS: usize = 200;

/// `refuse` (default): a spectrum outside its quantity's plausible range is a 422 naming the
/// likely cause (linear values, the opposite sign, another reference). `warn`: it is computed,
/// with an `implausible_input` warning at the spectrum.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Plausibility {
    #[default]
    Refuse,
    Warn,
}

/// Collects field errors, and warnings, while parsing.
#[derive(Default)]
pub struct Parser {
    errors: FieldErrors,
    /// Warnings found while parsing, passed on with the result.
    pub notes: Vec<Warning>,
    /// What to do with an implausible spectrum.
    pub plausibility: Plausibility,
    /// What the time-history analyses met while parsing may take: the budget of the request,
    /// whose timeout runs from its arrival and bounds them all; none: no limit.
    pub analysis_budget: Option<ModelBudget>,
    /// The timeout an analysis ran into: the request is answered 503, not 422.
    timed_out: Option<ApiError>,
}

impl Parser {
    /// A parser whose time-history analyses share `budget`.
    pub(crate) fn with_budget(budget: &ModelBudget) -> Self {
        Self {
            analysis_budget: Some(budget.clone()),
            ..Self::default()
        }
    }

    /// The analysis budget (its deadline and the time left follow from the request's arrival).
    pub(crate) fn analysis_budget(&self) -> ModelBudget {
        self.analysis_budget
            .clone()
            .unwrap_or_else(ModelBudget::unlimited)
    }

    /// An analysis ran past the request timeout: `timeout` is the answer.
    pub(crate) fn time_out(&mut self, timeout: ApiError) {
        self.timed_out = Some(timeout);
    }

    /// The timeout an analysis ran into, if one did.
    pub fn timeout(&self) -> Option<ApiError> {
        self.timed_out.clone()
    }

    pub fn error(&mut self, pointer: impl Into<String>, detail: impl Into<String>) {
        self.errors.push(FieldError::new(pointer, detail));
    }

    /// How many errors have been found so far.
    pub(crate) fn error_count(&self) -> usize {
        self.errors.len()
    }

    /// Every error found so far (or the timeout an analysis ran into), for a parse that stops
    /// here.
    pub(crate) fn into_error(self) -> ApiError {
        self.finish::<()>(None)
            .expect_err("a parse stopped on its errors has some")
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
        self.reference_at::<Q>(label, || pointer.to_owned())
    }

    /// [`Parser::reference`] with its pointer written only for an error: most requests have
    /// none, and a pointer is an allocation.
    pub(crate) fn reference_at<Q: Quantity>(
        &mut self,
        label: Option<&str>,
        pointer: impl FnOnce() -> String,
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
                pointer(),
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
        let reference = self.reference_at::<Q>(spectrum.reference.as_deref(), || {
            format!("{pointer}/reference")
        });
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
        if Band::are_khz_of_served_bands(&spectrum.frequencies_hz) {
            // Said once for the spectrum, not once per band.
            self.error(
                format!("{pointer}/frequencies_hz"),
                khz_detail(&spectrum.frequencies_hz),
            );
        } else {
            for (index, &frequency) in spectrum.frequencies_hz.iter().enumerate() {
                match Band::from_frequency(frequency) {
                    Ok(band) => bands.push(band),
                    Err(error) => self.error(
                        format!("{pointer}/frequencies_hz/{index}"),
                        error.to_string(),
                    ),
                }
            }
        }
        if Band::are_octave_centres(&bands) {
            let listed: Vec<String> = bands.iter().map(|b| b.nominal_hz().to_string()).collect();
            self.error(
                format!("{pointer}/frequencies_hz"),
                format!(
                    "{} Hz are 1/1-octave bands: the method needs one-third-octave levels (an \
                     octave's level read as a third octave's loses two bands in three); analyse \
                     the signal in third octaves, or give its narrowband spectrum to POST \
                     /spectra/third-octave",
                    listed.join(", ")
                ),
            );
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

    /// A positive finite distance in metres, if given.
    pub fn distance(&mut self, value: Option<f64>, pointer: &str) -> Option<f64> {
        self.distance_at(value, || pointer.to_owned())
    }

    /// [`Parser::distance`] with its pointer written only for an error.
    pub(crate) fn distance_at(
        &mut self,
        value: Option<f64>,
        pointer: impl FnOnce() -> String,
    ) -> Option<f64> {
        let distance = value?;
        if distance.is_finite() && distance > 0.0 {
            Some(distance)
        } else {
            self.error(
                pointer(),
                format!(
                    "must be a positive distance in metres, got {}",
                    Readable(distance)
                ),
            );
            None
        }
    }

    /// Records a warning to pass on with the result.
    pub fn note(&mut self, code: &str, pointer: String, what: &str, bands: &[Band]) {
        let list: Vec<String> = bands.iter().map(|b| b.nominal_hz().to_string()).collect();
        self.notes.push(Warning {
            code: code.to_string(),
            pointer,
            detail: format!("{what}: {} Hz", list.join(", ")),
            bands_hz: bands.iter().map(|b| b.nominal_hz()).collect(),
        });
    }

    /// An error at `{prefix}/{i}/id` for every empty, over-long or control-character id and
    /// every repeat of an earlier one.
    pub(crate) fn unique_ids<'a>(&mut self, ids: impl Iterator<Item = &'a str>, prefix: &str) {
        let mut first_by_id: HashMap<String, usize> = HashMap::new();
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
            } else if let Some(reason) = identifier::refusal(id) {
                self.error(format!("{prefix}/{index}/id"), reason);
            } else {
                match first_by_id.entry(identifier::canonical(id)) {
                    Entry::Occupied(first) => self.error(
                        format!("{prefix}/{index}/id"),
                        format!(
                            "duplicate id \"{id}\" (first at {prefix}/{}/id; ids are compared \
                             in Unicode NFC)",
                            first.get()
                        ),
                    ),
                    Entry::Vacant(place) => {
                        place.insert(index);
                    }
                }
            }
        }
    }

    /// An error at `{prefix}/{i}/label` for every label over [`MAX_LABEL_CHARS`] or with
    /// control characters.
    pub(crate) fn bounded_labels<'a>(
        &mut self,
        labels: impl Iterator<Item = Option<&'a str>>,
        prefix: &str,
    ) {
        for (index, label) in labels.enumerate() {
            if let Some(problem) = label.and_then(unbounded_text) {
                self.error(format!("{prefix}/{index}/label"), problem);
            }
        }
    }

    /// An error at `pointer` for a text of more than [`MAX_LABEL_CHARS`] characters or with a
    /// control character: what a report prints must fit a line.
    pub(crate) fn bounded_text(&mut self, text: &str, pointer: &str) {
        if let Some(problem) = unbounded_text(text) {
            self.error(pointer, problem);
        }
    }

    /// The index of the vehicle `given` names among `ids` (method §7: default the first).
    pub fn reference_vehicle<'a>(
        &mut self,
        given: Option<&str>,
        mut ids: impl Iterator<Item = &'a str>,
    ) -> Option<usize> {
        let Some(id) = given else { return Some(0) };
        let wanted = identifier::canonical(id);
        let found = ids.position(|v| identifier::canonical(v) == wanted);
        if found.is_none() {
            self.error("/reference_vehicle", format!("no vehicle has id \"{id}\""));
        }
        found
    }
}

/// What to say of frequencies that are the service's bands in kHz.
pub(crate) fn khz_detail(frequencies_hz: &[f64]) -> String {
    let (low, high) = frequencies_hz
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &f| {
            (lo.min(f), hi.max(f))
        });
    format!(
        "all {} frequencies, {}–{} Hz, are outside the service's 1–315 Hz; they are its bands in \
         kHz: give them in Hz ({}–{} Hz)",
        frequencies_hz.len(),
        Readable(low),
        Readable(high),
        nominal_hz(low * 1e3),
        nominal_hz(high * 1e3)
    )
}

/// The nominal label of the band `frequency_hz` names (the frequency itself if none).
fn nominal_hz(frequency_hz: f64) -> Readable {
    Readable(Band::from_frequency(frequency_hz).map_or(frequency_hz, Band::nominal_hz))
}

/// What is wrong with a text that a report prints on a line: more than [`MAX_LABEL_CHARS`]
/// characters, or a control character.
fn unbounded_text(text: &str) -> Option<String> {
    let chars = text.chars().count();
    if chars > MAX_LABEL_CHARS {
        Some(format!(
            "must be at most {MAX_LABEL_CHARS} characters, got {chars}"
        ))
    } else if text.chars().any(char::is_control) {
        Some("must not contain control characters (line breaks, tabs, escapes)".into())
    } else {
        None
    }
}
