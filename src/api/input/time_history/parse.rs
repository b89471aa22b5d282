//! The `POST /spectra/time-history` use case, and the time histories of `POST /tvi`
//! measurements: a [`TimeHistoryRequest`] into a validated record and options, analysed by
//! [`crate::domain::time_history`], and the analysis into its answer.

use crate::domain::bands::Band;
use crate::domain::reference::{Quantity as _, Velocity};
use crate::domain::spectrum::BandSpectrum;
use crate::domain::time_history::filter_bank::{self, FilterBank};
use crate::domain::time_history::{
    Analysis, AnalysisError, BandWarning, DroppedBand as DomainDropped, Options, Quantity, Record,
    RecordError, TimeWeighting, Window, analyse_until, cost, running::DEFAULT_PASSAGE_THRESHOLD_DB,
};
use crate::domain::units::METRES_PER_INCH;

use crate::api::http::limits::ModelBudget;
use crate::api::http::problem::ApiError;
use crate::api::input::spectrum::Spectrum;
use crate::api::input::time_history::dto::{
    BandAnalysis, BandNote, MaxSpectrum, RecordUsed, SignalQuantity, SignalUnit,
    TimeHistoryRequest, TimeHistoryResponse, TimeWeightingInput, WindowInput, WindowName,
    WindowUsed,
};
use crate::api::transfer_mobility::dto::DroppedBand;
use crate::api::tvi::parse::Parser;

/// Standard gravity, m/s² (ISO 80000-3:2019, item 3-9.1 note; CGPM 1901).
pub const STANDARD_GRAVITY_M_S2: f64 = 9.806_65;

impl SignalUnit {
    /// The SI value of 1 of this unit, and the quantity it measures.
    pub fn to_si(self) -> (f64, SignalQuantity) {
        match self {
            SignalUnit::MetresPerSecond => (1.0, SignalQuantity::Velocity),
            SignalUnit::MillimetresPerSecond => (1e-3, SignalQuantity::Velocity),
            SignalUnit::MicrometresPerSecond => (1e-6, SignalQuantity::Velocity),
            SignalUnit::InchesPerSecond => (METRES_PER_INCH, SignalQuantity::Velocity),
            SignalUnit::MetresPerSecondSquared => (1.0, SignalQuantity::Acceleration),
            SignalUnit::MillimetresPerSecondSquared => (1e-3, SignalQuantity::Acceleration),
            SignalUnit::StandardGravity => (STANDARD_GRAVITY_M_S2, SignalQuantity::Acceleration),
        }
    }

    /// The SI unit of `quantity`.
    pub fn si(quantity: SignalQuantity) -> SignalUnit {
        match quantity {
            SignalQuantity::Velocity => SignalUnit::MetresPerSecond,
            SignalQuantity::Acceleration => SignalUnit::MetresPerSecondSquared,
        }
    }
}

/// A request parsed into the domain: the record, how to analyse it, and what to echo.
pub struct ParsedTimeHistory {
    pub record: Record,
    pub options: Options,
    pub unit: SignalUnit,
    pub time_weighting: TimeWeightingInput,
}

/// Parses `input` (found at `pointer`), reporting every error to `parser`.
pub fn parse(
    parser: &mut Parser,
    input: &TimeHistoryRequest,
    pointer: &str,
) -> Option<ParsedTimeHistory> {
    parse_with_samples(parser, input, input.samples.clone(), pointer)
}

/// As [`parse`] with the samples taken out of `input`: they become the record's, scaled to SI
/// in place, without another copy of them.
pub fn parse_with_samples(
    parser: &mut Parser,
    input: &TimeHistoryRequest,
    mut samples: Vec<f64>,
    pointer: &str,
) -> Option<ParsedTimeHistory> {
    let unit = input.unit.unwrap_or(SignalUnit::si(input.quantity));
    let (to_si, unit_quantity) = unit.to_si();
    if unit_quantity != input.quantity {
        parser.error(
            format!("{pointer}/unit"),
            format!(
                "{} is a unit of {unit_quantity:?}, but quantity is {:?}",
                serde_json::to_value(unit).map_or_else(|_| "?".into(), |v| v.to_string()),
                input.quantity
            )
            .to_lowercase(),
        );
    }
    let quantity = match input.quantity {
        SignalQuantity::Velocity => Quantity::Velocity,
        SignalQuantity::Acceleration => Quantity::Acceleration,
    };
    let mut bad = 0;
    for index in Record::bad_samples(&samples) {
        parser.error(
            format!("{pointer}/samples/{index}"),
            "must be finite and at most 1e100 in magnitude",
        );
        bad += 1;
    }
    for x in &mut samples {
        *x *= to_si;
    }
    let record = if bad > 0 {
        None
    } else {
        match Record::new(input.sampling_rate_hz, samples, quantity) {
            Ok(record) => Some(record),
            Err(RecordError::Rate(_)) => {
                parser.error(
                    format!("{pointer}/sampling_rate_hz"),
                    "must be a finite number above 0 and at most 1e6 Hz",
                );
                None
            }
            Err(error @ RecordError::TooShort(_)) => {
                parser.error(format!("{pointer}/samples"), error.to_string());
                None
            }
            Err(error @ RecordError::Sample { index, .. }) => {
                parser.error(format!("{pointer}/samples/{index}"), error.to_string());
                None
            }
        }
    };
    let threshold_db = input
        .passage_threshold_db
        .unwrap_or(DEFAULT_PASSAGE_THRESHOLD_DB);
    let window = match input.window {
        WindowInput::Named(WindowName::Whole) => Some(Window::Whole),
        WindowInput::Named(WindowName::Passage) => {
            if threshold_db.is_finite() && threshold_db > 0.0 && threshold_db <= 100.0 {
                Some(Window::Passage { threshold_db })
            } else {
                parser.error(
                    format!("{pointer}/passage_threshold_db"),
                    "must be a finite number above 0 and at most 100 dB",
                );
                None
            }
        }
        WindowInput::Interval(interval) => {
            let duration_s = record.as_ref().map_or(f64::INFINITY, Record::duration_s);
            let (start, end) = (interval.start_s, interval.end_s);
            if !(start.is_finite() && start >= 0.0 && start < duration_s) {
                parser.error(
                    format!("{pointer}/window/start_s"),
                    format!("must be at least 0 s and before the record's end ({duration_s} s)"),
                );
            }
            if !(end.is_finite() && end > start && end <= duration_s * (1.0 + 1e-12)) {
                parser.error(
                    format!("{pointer}/window/end_s"),
                    format!("must be after start_s and at most the record's end ({duration_s} s)"),
                );
            }
            Some(Window::Interval {
                start_s: start,
                end_s: end,
            })
        }
    };
    if input.passage_threshold_db.is_some()
        && !matches!(input.window, WindowInput::Named(WindowName::Passage))
    {
        parser.error(
            format!("{pointer}/passage_threshold_db"),
            "only a passage window takes a threshold",
        );
    }
    let time_weighting = match input.time_weighting {
        TimeWeightingInput::Leq => TimeWeighting::Leq,
        TimeWeightingInput::Fast => TimeWeighting::Fast,
        TimeWeightingInput::Slow => TimeWeighting::Slow,
        TimeWeightingInput::OneSecond => TimeWeighting::OneSecond,
    };
    Some(ParsedTimeHistory {
        record: record?,
        options: Options {
            window: window?,
            time_weighting,
        },
        unit,
        time_weighting: input.time_weighting,
    })
}

/// Analyses a parsed record found at `pointer` within what is left of the parser's analysis
/// budget. An analysis that cannot be done, one estimated to take longer than the time left
/// (refused before it starts), or one that leaves no band at all, is reported to `parser` at its
/// field (a 422); one that runs past the deadline stops there and makes the request a 503.
pub fn run(parser: &mut Parser, parsed: &ParsedTimeHistory, pointer: &str) -> Option<Analysis> {
    let budget = parser.analysis_budget();
    let bank = FilterBank::for_rate(parsed.record.rate_hz());
    let estimate_s = cost::estimated_seconds(&bank, parsed.record.samples().len(), parsed.options);
    if let Some(refusal) = budget.analysis_refusal(estimate_s) {
        parser.error(format!("{pointer}/samples"), refusal);
        return None;
    }
    let deadline = budget.deadline();
    let analysis = match analyse_until(&bank, &parsed.record, parsed.options, deadline) {
        Ok(analysis) => analysis,
        Err(AnalysisError::DeadlinePassed) => {
            parser.time_out(budget.time_limit.map_or(0.0, |t| t.as_secs_f64()));
            return None;
        }
        Err(error) => {
            let field = match &error {
                AnalysisError::WindowOutsideRecord { .. } => "/window",
                AnalysisError::Threshold(_) => "/passage_threshold_db",
                AnalysisError::NoPassage => "/samples",
                AnalysisError::WindowShorterThanAveraging { .. } => "/time_weighting",
                AnalysisError::NoBandFits { .. } => "/sampling_rate_hz",
                AnalysisError::DeadlinePassed => unreachable!("handled above"),
            };
            parser.error(format!("{pointer}{field}"), error.to_string());
            return None;
        }
    };
    if analysis.bands.is_empty() {
        let why: Vec<String> = analysis
            .dropped
            .iter()
            .map(|d| {
                let d = dropped(d);
                format!("{} Hz {}", d.frequency_hz, d.reason)
            })
            .collect();
        parser.error(
            format!("{pointer}/samples"),
            format!(
                "no band of 1–315 Hz could be computed from this record: {}",
                why.join(", ")
            ),
        );
        return None;
    }
    Some(analysis)
}

/// The velocity levels `POST /tvi` takes from a time history: the L_eq over the window, or with
/// a time weighting its maximum running level (the Max-Hold spectrum of E DIN 45672-3).
pub fn velocity_spectrum(
    analysis: &Analysis,
    parsed: &ParsedTimeHistory,
) -> BandSpectrum<Velocity> {
    BandSpectrum::from_canonical(analysis.bands.iter().map(|b| {
        let level = match parsed.options.time_weighting {
            TimeWeighting::Leq => b.leq_db,
            _ => b.max_db.unwrap_or(b.leq_db),
        };
        (b.band, level)
    }))
}

fn spectrum_of(levels: impl Iterator<Item = (Band, f64)>) -> Spectrum {
    let (frequencies_hz, levels_db) = levels.map(|(b, l)| (b.nominal_hz(), l)).unzip();
    Spectrum {
        frequencies_hz,
        levels_db,
        reference: Some(Velocity::canonical_reference().label.to_string()),
    }
}

/// What a dropped band's entry says.
fn dropped(band: &DomainDropped) -> DroppedBand {
    let (band, reason, detail) = match band {
        DomainDropped::BeyondSamplingRate { band, limit_hz } => (
            band,
            "beyond_sampling_rate",
            format!(
                "its upper edge {:.4} Hz is beyond 45 % of the sampling rate ({limit_hz} Hz)",
                band.upper_edge_hz()
            ),
        ),
        DomainDropped::NotSettled {
            band,
            settling_time_s,
            window_end_s,
        } => (
            band,
            "not_settled",
            format!(
                "the window ends {window_end_s:.3} s after the first sample, before the band's filter has settled ({settling_time_s:.2} s): record more before and during the passage"
            ),
        ),
        DomainDropped::WindowTooShort { band, period_s } => (
            band,
            "window_too_short",
            format!(
                "the window is shorter than one period of the band's lower edge ({period_s:.3} s)"
            ),
        ),
        DomainDropped::NoSignal { band } => (
            band,
            "no_signal",
            "no signal in the band over the window: its level would be −∞ dB".to_string(),
        ),
    };
    DroppedBand {
        frequency_hz: band.nominal_hz(),
        reason: reason.to_string(),
        detail,
    }
}

/// What a warning's entry says.
pub fn warning(warning: &BandWarning) -> BandNote {
    match warning {
        BandWarning::StartTransient {
            band,
            settling_time_s,
            bias_db,
        } => BandNote {
            frequency_hz: band.nominal_hz(),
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
            frequency_hz: band.nominal_hz(),
            kind: "short_window".into(),
            detail: format!(
                "bandwidth × window is {bandwidth_time_product:.1}: a noise-like signal's level scatters by about {standard_deviation_db:.1} dB"
            ),
        },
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
                "from the first to the last moment the Fast-weighted (τ = 0.125 s) velocity level summed over the bands is within {threshold_db} dB of its maximum"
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
    query: &crate::api::input::time_history::dto::TimeHistoryQuery,
    csv: bool,
    budget: &ModelBudget,
) -> Result<Vec<u8>, ApiError> {
    use crate::api::spectra::samples_body::{csv_pointer, from_csv, from_wav, wav_pointer};
    let answer = match format {
        BodyFormat::Json => {
            let request: TimeHistoryRequest = crate::api::http::body::parse_json(body)?;
            compute(request, budget)?
        }
        BodyFormat::Csv => {
            let (request, lines) = from_csv(body, query)?;
            compute(request, budget).map_err(|e| e.map_pointers(|p| csv_pointer(p, &lines)))?
        }
        BodyFormat::Wav => {
            let request = from_wav(body, query)?;
            compute(request, budget).map_err(|e| e.map_pointers(wav_pointer))?
        }
    };
    if csv {
        Ok(
            crate::api::tvi::csv_answer::spectra_csv(&[], &[(Vec::new(), &answer.spectrum)])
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
    use crate::api::input::time_history::dto::{SignalQuantity, WindowInput, WindowName};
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
        parser.time_out(30.0);
        assert!(matches!(
            parser.finish(Some(())),
            Err(ApiError::Timeout { limit_seconds }) if limit_seconds == 30.0
        ));
    }
}
