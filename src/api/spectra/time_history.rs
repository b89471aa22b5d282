//! `POST /spectra/time-history`: the analysis of a record and its answer (JSON or CSV).

use crate::domain::readable::Readable;

use crate::api::http::problem::ApiError;
use crate::api::input::parser::Parser;
use crate::api::input::time_history::analysis::dropped;
use crate::api::input::time_history::analysis::run;
use crate::api::input::time_history::analysis::spectrum_of;
use crate::api::input::time_history::dto::SignalQuantity;
use crate::api::input::time_history::dto::TimeHistoryRequest;
use crate::api::input::time_history::parse::ParsedTimeHistory;
use crate::api::input::time_history::parse::parse_with_samples;
use crate::api::spectra::dto::BandAnalysis;
use crate::api::spectra::dto::BandNote;
use crate::api::spectra::dto::MaxSpectrum;
use crate::api::spectra::dto::RecordUsed;
use crate::api::spectra::dto::TimeHistoryResponse;
use crate::api::spectra::dto::WindowUsed;
use crate::domain::reference::Quantity as _;
use crate::domain::reference::Velocity;
use crate::domain::time_history::Analysis;
use crate::domain::time_history::BandWarning;
use crate::domain::time_history::Quantity;
use crate::domain::time_history::TimeWeighting;
use crate::domain::time_history::Window;
use crate::domain::time_history::filter_bank;
use crate::machinery::model_budget::ModelBudget;

/// What a warning's entry says.
pub fn warning(warning: &BandWarning) -> BandNote {
    match warning {
        BandWarning::StartTransient {
            band,
            settling_time_s,
            bias_db,
        } => BandNote {
            frequency_hz: Some(band.nominal_hz()),
            kind: "start_transient".into(),
            detail: format!(
                "the window starts before the band's filter has settled ({settling_time_s:.2} s after the first sample): for a steady signal the level is about {:.2} dB low; record more before the passage",
                -bias_db
            ),
        },
        BandWarning::ShortWindow {
            band,
            bandwidth_time_product,
            standard_deviation_db,
        } => BandNote {
            frequency_hz: Some(band.nominal_hz()),
            kind: "short_window".into(),
            detail: format!(
                "bandwidth × window is {bandwidth_time_product:.1}: a noise-like signal's level scatters by about {standard_deviation_db:.1} dB"
            ),
        },
    }
}

/// The warning of a WAV record read without `?calibration=`: a WAV file holds numbers relative to
/// its full scale, not a velocity, so every level is only as right as the assumed full scale.
fn uncalibrated(unit: crate::api::input::time_history::dto::SignalUnit) -> BandNote {
    let unit = serde_json::to_value(unit)
        .ok()
        .and_then(|v| v.as_str().map(String::from))
        .unwrap_or_default();
    BandNote {
        frequency_hz: None,
        kind: "uncalibrated".into(),
        detail: format!(
            "no ?calibration= was given: full scale was taken as 1 {unit}, so every level is \
             relative to that; give the value of full scale in {unit} (from the recorder's \
             sensitivity and gain) for absolute levels"
        ),
    }
}

/// The answer for an analysed record.
pub fn answer(analysis: &Analysis, parsed: &ParsedTimeHistory) -> TimeHistoryResponse {
    let record = &parsed.record;
    let max_spectrum = (parsed.options.time_weighting != TimeWeighting::Leq).then(|| {
        let with_max: Vec<_> = analysis
            .bands
            .iter()
            .filter(|b| b.max_db.is_some())
            .collect();
        MaxSpectrum {
            time_weighting: parsed.time_weighting,
            spectrum: spectrum_of(
                with_max
                    .iter()
                    .map(|b| (b.band, b.max_db.unwrap_or(b.leq_db))),
            ),
            times_s: with_max
                .iter()
                .map(|b| b.max_time_s.unwrap_or(0.0))
                .collect(),
        }
    });
    let (kind, rule) = match parsed.options.window {
        Window::Whole => ("whole", None),
        Window::Interval { .. } => ("interval", None),
        Window::Passage { threshold_db } => (
            "passage",
            Some(format!(
                "from the first to the last moment the Fast-weighted (τ = 0.125 s) velocity level summed over the bands is within {} dB of its maximum",
                Readable(threshold_db)
            )),
        ),
    };
    TimeHistoryResponse {
        quantity: Velocity::NAME.to_string(),
        spectrum: spectrum_of(analysis.bands.iter().map(|b| (b.band, b.leq_db))),
        max_spectrum,
        window: WindowUsed {
            kind: kind.to_string(),
            start_s: analysis.start_s,
            end_s: analysis.end_s,
            duration_s: analysis.end_s - analysis.start_s,
            rule,
        },
        record: RecordUsed {
            sampling_rate_hz: record.rate_hz(),
            samples: record.samples().len(),
            duration_s: record.duration_s(),
            quantity: match record.quantity() {
                Quantity::Velocity => SignalQuantity::Velocity,
                Quantity::Acceleration => SignalQuantity::Acceleration,
            },
            unit: parsed.unit,
        },
        bands: analysis
            .bands
            .iter()
            .map(|b| BandAnalysis {
                frequency_hz: b.band.nominal_hz(),
                sample_rate_hz: b.rate_hz,
                settling_time_s: b.settling_time_s,
                bandwidth_time_product: b.bandwidth_time_product,
            })
            .collect(),
        dropped: analysis.dropped.iter().map(dropped).collect(),
        warnings: analysis.warnings.iter().map(warning).collect(),
        filter: format!(
            "IEC 61260-1:2014 class 1: order-{} Butterworth band-passes at the exact base-10 band edges, as second-order sections in f64, each at the lowest rate of a half-band decimation cascade ({}-tap Kaiser half-bands, {} dB) that holds its band, at least {} Hz",
            filter_bank::BUTTERWORTH_ORDER,
            analysis.halfband_taps,
            filter_bank::HALFBAND_ATTENUATION_DB,
            filter_bank::MIN_LEVEL_RATE_HZ
        ),
        integration: (record.quantity() == Quantity::Acceleration).then(|| {
            "band by band: the velocity mean square is the acceleration mean square divided by (2π f_m)², f_m the exact mid-band frequency (exact for an acceleration spectrum flat within the band)".to_string()
        }),
    }
}

/// Parses, analyses and answers a request within `budget` (its timeout runs from the request's
/// arrival).
pub fn compute(
    mut request: TimeHistoryRequest,
    budget: &ModelBudget,
) -> Result<TimeHistoryResponse, ApiError> {
    let mut parser = Parser::default();
    let samples = std::mem::take(&mut request.samples);
    let parsed = parse_with_samples(&mut parser, &request, samples, "");
    let parsed = parser.finish(parsed)?;
    let mut parser = Parser::with_budget(budget);
    let analysis = run(&mut parser, &parsed, "");
    let analysis = parser.finish(analysis)?;
    Ok(answer(&analysis, &parsed))
}

/// What a body of `POST /spectra/time-history` is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodyFormat {
    Json,
    Csv,
    Wav,
}

/// Parses a body of any accepted format, analyses it within `budget` (from the request's
/// arrival: reading the body counts) and renders the answer (JSON, or with `csv` the spectrum as a table); errors
/// point into the body's own format.
pub fn compute_body(
    body: &[u8],
    format: BodyFormat,
    query: &crate::api::spectra::dto::TimeHistoryQuery,
    csv: bool,
    budget: &ModelBudget,
) -> Result<Vec<u8>, ApiError> {
    use crate::api::spectra::samples_body::{csv_pointer, from_csv, from_wav, wav_pointer};
    let answer = match format {
        BodyFormat::Json => {
            let request: TimeHistoryRequest = crate::api::http::body::parse_json_of(
                body,
                crate::api::http::body::JSON_CSV_OR_WAV_BODY,
            )?;
            compute(request, budget)?
        }
        BodyFormat::Csv => {
            let (request, lines) = from_csv(body, query)?;
            compute(request, budget).map_err(|e| e.map_pointers(|p| csv_pointer(p, &lines)))?
        }
        BodyFormat::Wav => {
            let request = from_wav(body, query)?;
            let mut answer = compute(request, budget).map_err(|e| e.map_pointers(wav_pointer))?;
            if query.calibration.is_none() {
                answer.warnings.insert(0, uncalibrated(answer.record.unit));
            }
            answer
        }
    };
    if csv {
        Ok(
            crate::api::input::spectrum::spectra_csv(&[], &[(Vec::new(), &answer.spectrum)])
                .into_bytes(),
        )
    } else {
        serde_json::to_vec(&answer)
            .map_err(|e| ApiError::Internal(format!("serialising the response: {e}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::api::http::limits::ModelWorkAnswer;
    use crate::api::input::time_history::dto::{
        SignalQuantity, TimeWeightingInput, WindowInput, WindowName,
    };
    use std::time::Duration;

    fn request(seconds: f64) -> TimeHistoryRequest {
        TimeHistoryRequest {
            sampling_rate_hz: 1000.0,
            samples: (0..(seconds * 1000.0) as usize)
                .map(|i| (0.3 * i as f64).sin() * 1e-3)
                .collect(),
            quantity: SignalQuantity::Velocity,
            unit: None,
            window: WindowInput::Named(WindowName::Whole),
            time_weighting: TimeWeightingInput::Fast,
            passage_threshold_db: None,
        }
    }

    /// A record whose estimated analysis exceeds the time left is refused before it runs, at
    /// its samples, with the estimate and the limit; without a limit it is analysed.
    #[test]
    fn a_record_over_the_budget_is_refused_at_its_samples() {
        let tight = ModelBudget {
            threads: 2,
            time_limit: Some(Duration::from_nanos(1)),
            ..ModelBudget::unlimited()
        };
        let Err(ApiError::Invalid(errors)) = compute(request(20.0), &tight) else {
            panic!("not refused");
        };
        let error = &errors.listed()[0];
        assert_eq!(error.pointer, "/samples");
        assert!(
            error.detail.contains("one worker thread"),
            "{}",
            error.detail
        );
        assert!(compute(request(20.0), &ModelBudget::unlimited()).is_ok());
    }

    /// An analysis that ran into its deadline makes the request a timeout (503), not a field
    /// error (422), whatever else was found.
    #[test]
    fn a_timed_out_analysis_answers_as_a_timeout() {
        let mut parser = Parser::default();
        parser.error("/samples", "something else");
        let budget = ModelBudget {
            time_limit: Some(std::time::Duration::from_secs(30)),
            ..ModelBudget::unlimited()
        };
        parser.time_out(budget.timeout());
        assert!(matches!(
            parser.finish(Some(())),
            Err(ApiError::Timeout { limit_seconds, .. }) if limit_seconds == 30.0
        ));
    }
}
