//! The `POST /spectra/time-history` use case, and the time histories of `POST /tvi`
//! measurements: a [`TimeHistoryRequest`] into a validated record and options, analysed by
//! [`crate::domain::time_history`], and the analysis into its answer.

use crate::domain::readable::Readable;

use crate::domain::time_history::{
    Options, Quantity, Record, RecordError, TimeWeighting, Window,
    running::DEFAULT_PASSAGE_THRESHOLD_DB,
};
use crate::domain::units::{METRES_PER_INCH, STANDARD_GRAVITY_M_S2};

use crate::api::input::parser::Parser;
use crate::api::input::time_history::dto::{
    SignalQuantity, SignalUnit, TimeHistoryRequest, TimeWeightingInput, WindowInput, WindowName,
};

impl SignalUnit {
    /// The SI value of 1 of this unit, and the quantity it measures.
    pub(crate) fn to_si(self) -> (f64, SignalQuantity) {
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
    pub(crate) fn si(quantity: SignalQuantity) -> SignalUnit {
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
pub(crate) fn parse_with_samples(
    parser: &mut Parser,
    input: &TimeHistoryRequest,
    samples: Vec<f64>,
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
    let record = record(parser, input, samples, to_si, pointer);
    let window = window(parser, input, record.as_ref(), pointer);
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

/// The record of `samples` scaled to SI by `to_si` (1 of the input's unit in SI); an error at
/// each bad sample, else at what the record refuses.
fn record(
    parser: &mut Parser,
    input: &TimeHistoryRequest,
    mut samples: Vec<f64>,
    to_si: f64,
    pointer: &str,
) -> Option<Record> {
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
    if bad > 0 {
        return None;
    }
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
}

/// The part of the record analysed: the whole of it, its passage, or an interval of it
/// (checked against the record's duration when there is a record).
fn window(
    parser: &mut Parser,
    input: &TimeHistoryRequest,
    record: Option<&Record>,
    pointer: &str,
) -> Option<Window> {
    let threshold_db = input
        .passage_threshold_db
        .unwrap_or(DEFAULT_PASSAGE_THRESHOLD_DB);
    match input.window {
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
            let duration_s = record.map_or(f64::INFINITY, Record::duration_s);
            let (start, end) = (interval.start_s, interval.end_s);
            if !(start.is_finite() && start >= 0.0 && start < duration_s) {
                parser.error(
                    format!("{pointer}/window/start_s"),
                    format!(
                        "must be at least 0 s and before the record's end ({} s)",
                        Readable(duration_s)
                    ),
                );
            }
            if !(end.is_finite() && end > start && end <= duration_s * (1.0 + 1e-12)) {
                parser.error(
                    format!("{pointer}/window/end_s"),
                    format!(
                        "must be after start_s and at most the record's end ({} s)",
                        Readable(duration_s)
                    ),
                );
            }
            Some(Window::Interval {
                start_s: start,
                end_s: end,
            })
        }
    }
}
