//! CSV and WAV bodies of `POST /spectra/time-history`, read into the same
//! [`TimeHistoryRequest`] a JSON body is, with the options from the query; errors point at the
//! CSV line (`/csv/line/{n}/{column}`, line 1 the first line of the body), the WAV file (`/wav`)
//! or the query parameter (`/query/{name}`).

use crate::domain::readable::Readable;

use crate::api::http::problem::{ApiError, FieldError, FieldErrors, MAX_EXCERPT_CHARS, excerpt};
use crate::api::input::csv_text::{Dialect, LineCounter, not_a_number, refuse_one_line, utf8_text};
use crate::api::input::time_history::dto::{
    IntervalInput, TimeHistoryRequest, WindowInput, WindowName,
};
use crate::api::spectra::dto::TimeHistoryQuery;

/// How far a `time_s` step may be from the mean step (relative) before the table is refused
/// as not evenly sampled.
const STEP_TOLERANCE: f64 = 1e-3;

/// The request of a body of samples with the query's options.
fn request(samples: Vec<f64>, rate_hz: f64, query: &TimeHistoryQuery) -> TimeHistoryRequest {
    let window = match (query.window, query.window_start_s, query.window_end_s) {
        (_, Some(start_s), Some(end_s)) => WindowInput::Interval(IntervalInput { start_s, end_s }),
        (Some(name), _, _) => WindowInput::Named(name),
        (None, _, _) => WindowInput::Named(WindowName::Whole),
    };
    TimeHistoryRequest {
        sampling_rate_hz: rate_hz,
        samples,
        quantity: query.quantity.unwrap_or_default(),
        unit: query.unit,
        window,
        time_weighting: query.time_weighting.unwrap_or_default(),
        passage_threshold_db: query.passage_threshold_db,
    }
}

/// Query parameters that do not fit the body's format, and an interval given by halves.
fn query_errors(query: &TimeHistoryQuery, wav: bool, errors: &mut FieldErrors) {
    if query.window.is_some() && (query.window_start_s.is_some() || query.window_end_s.is_some()) {
        errors.push_with(|| {
            FieldError::new(
                "/query/window",
                "give window, or window_start_s with window_end_s, not both",
            )
        });
    }
    if query.window_start_s.is_some() != query.window_end_s.is_some() {
        errors.push_with(|| {
            FieldError::new(
                "/query/window_end_s",
                "an interval needs both window_start_s and window_end_s",
            )
        });
    }
    // Each parameter of one body format is refused with the other, where it was given.
    let refuse = |given: &[(bool, &str)], detail: &str, errors: &mut FieldErrors| {
        for &(_, name) in given.iter().filter(|(given, _)| *given) {
            errors.push_with(|| FieldError::new(format!("/query/{name}"), detail));
        }
    };
    if !wav {
        let wav_only = [
            (query.calibration.is_some(), "calibration"),
            (query.channel.is_some(), "channel"),
        ];
        refuse(&wav_only, "only a WAV body takes it", errors);
    } else {
        let csv_only = [
            (query.sampling_rate_hz.is_some(), "sampling_rate_hz"),
            (query.delimiter.is_some(), "delimiter"),
            (query.decimal.is_some(), "decimal"),
        ];
        refuse(
            &csv_only,
            "only a CSV body takes it: a WAV file carries its own rate and format",
            errors,
        );
    }
}

/// Maps the pointers of a request built from the query to the query's names.
fn query_pointer(pointer: &str) -> Option<String> {
    let name = match pointer {
        "/sampling_rate_hz" => "sampling_rate_hz",
        "/unit" => "unit",
        "/quantity" => "quantity",
        "/window/start_s" => "window_start_s",
        "/window/end_s" => "window_end_s",
        "/window" => "window",
        "/time_weighting" => "time_weighting",
        "/passage_threshold_db" => "passage_threshold_db",
        _ => return None,
    };
    Some(format!("/query/{name}"))
}

/// A CSV body: a `time_s,value` table (header required; the rate from the times, which must be
/// evenly spaced) or one column of values (an optional header `value`) with
/// `?sampling_rate_hz=`. Returns the request and the CSV line of each sample.
pub fn from_csv(
    body: &[u8],
    query: &TimeHistoryQuery,
) -> Result<(TimeHistoryRequest, Vec<usize>), ApiError> {
    let text = utf8_text(body)?;
    let dialect = Dialect::of(&text, query.delimiter, query.decimal);
    refuse_one_line(&text, dialect, 2)?;
    let mut errors = FieldErrors::default();
    query_errors(query, false, &mut errors);
    let mut reader = csv::ReaderBuilder::new()
        .delimiter(dialect.delimiter)
        .has_headers(false)
        .trim(csv::Trim::All)
        .flexible(true)
        .comment(Some(b'#'))
        .from_reader(&*text);
    // Row by row into one reused record: a body of millions of short rows is never held as
    // rows, only as the samples and their lines.
    let mut record = csv::StringRecord::new();
    let mut lines = LineCounter::new(&text, Some(b'#'));
    let first_line = next_row(&mut reader, &mut record, &mut lines)?;
    let header: Vec<String> = match first_line {
        Some(_) => record.iter().map(str::to_ascii_lowercase).collect(),
        None => Vec::new(),
    };
    let two_columns = header == ["time_s", "value"];
    let one_column_header = header == ["value"];
    if !(two_columns || one_column_header)
        && header.first().is_some_and(|h| dialect.number(h).is_none())
    {
        errors.push_with(|| FieldError::new(
            "/csv/line/1",
            format!(
                "the header must be time_s,value or value (or no header for one column of numbers), not {:?}",
                excerpt(&header.join(","), MAX_EXCERPT_CHARS)
            ),
        ));
        return Err(ApiError::Invalid(errors));
    }
    let mut table = Table {
        dialect,
        columns: if two_columns { 2 } else { 1 },
        times: Vec::new(),
        samples: Vec::new(),
        lines: Vec::new(),
    };
    if let Some(line) = first_line
        && !(two_columns || one_column_header)
    {
        table.row(line, &record, &mut errors);
    }
    while let Some(line) = next_row(&mut reader, &mut record, &mut lines)? {
        table.row(line, &record, &mut errors);
    }
    let Table {
        times,
        samples,
        lines,
        ..
    } = table;
    let rate_hz = if two_columns {
        if query.sampling_rate_hz.is_some() {
            errors.push_with(|| {
                FieldError::new(
                    "/query/sampling_rate_hz",
                    "a time_s,value table gives its rate by its times",
                )
            });
        }
        rate_from_times(&times, &mut errors)
    } else {
        match query.sampling_rate_hz {
            Some(rate) => rate,
            None => {
                errors.push_with(|| {
                    FieldError::new(
                        "/query/sampling_rate_hz",
                        "one column of values needs the sampling rate as ?sampling_rate_hz=",
                    )
                });
                f64::NAN
            }
        }
    };
    if !errors.is_empty() {
        return Err(ApiError::Invalid(errors));
    }
    Ok((request(samples, rate_hz, query), lines))
}

/// Reads the next row that is not empty into `record`; its line, or none at the end.
fn next_row(
    reader: &mut csv::Reader<&[u8]>,
    record: &mut csv::StringRecord,
    lines: &mut LineCounter,
) -> Result<Option<usize>, ApiError> {
    loop {
        let more = reader
            .read_record(record)
            .map_err(|e| ApiError::MalformedBody {
                detail: format!("not a CSV table: {e}"),
                pointer: e.position().map_or_else(
                    || "/csv".into(),
                    |p| format!("/csv/line/{}", lines.line_at(p.byte())),
                ),
            })?;
        if !more {
            return Ok(None);
        }
        if !record.iter().all(str::is_empty) {
            return Ok(Some(
                record.position().map_or(0, |p| lines.line_at(p.byte())),
            ));
        }
    }
}

/// The data rows read so far: the times of a `time_s,value` table, the values and their lines.
struct Table {
    dialect: Dialect,
    columns: usize,
    times: Vec<(usize, f64)>,
    samples: Vec<f64>,
    lines: Vec<usize>,
}

impl Table {
    /// A data row at `line`, or its errors.
    fn row(&mut self, line: usize, record: &csv::StringRecord, errors: &mut FieldErrors) {
        let (columns, dialect) = (self.columns, self.dialect);
        if record.len() != columns {
            errors.push_with(|| {
                FieldError::new(
                    format!("/csv/line/{line}"),
                    format!("has {} fields; the table has {columns}", record.len()),
                )
            });
            return;
        }
        let mut number = |index: usize, column: &str| -> Option<f64> {
            let number = dialect.number(&record[index]);
            if number.is_none() {
                errors.push_with(|| {
                    not_a_number(
                        format!("/csv/line/{line}/{column}"),
                        &record[index],
                        dialect,
                    )
                });
            }
            number
        };
        if columns == 2 {
            if let (Some(t), Some(v)) = (number(0, "time_s"), number(1, "value")) {
                self.times.push((line, t));
                self.samples.push(v);
                self.lines.push(line);
            }
        } else if let Some(v) = number(0, "value") {
            self.samples.push(v);
            self.lines.push(line);
        }
    }
}

/// The rate of evenly spaced times (increasing, each step within 0.1 % of the mean step).
fn rate_from_times(times: &[(usize, f64)], errors: &mut FieldErrors) -> f64 {
    use crate::domain::time_history::record::MAX_RATE_HZ;
    // The rate comes from the times, so what is wrong with it is said at the times, never at
    // a `?sampling_rate_hz=` the client did not send.
    if times.len() < 2 {
        errors.push_with(|| {
            FieldError::new(
                "/csv",
                format!(
                    "a time_s,value table gives its rate by its times: it needs at least two rows, \
                     this one has {}",
                    times.len()
                ),
            )
        });
        return f64::NAN;
    }
    let span = times[times.len() - 1].1 - times[0].1;
    let step = span / (times.len() - 1) as f64;
    if step.is_nan() || step <= 0.0 {
        errors.push_with(|| {
            FieldError::new(
                format!("/csv/line/{}/time_s", times[times.len() - 1].0),
                "times must increase",
            )
        });
        return f64::NAN;
    }
    for pair in times.windows(2) {
        let this_step = pair[1].1 - pair[0].1;
        if ((this_step - step) / step).abs() > STEP_TOLERANCE {
            errors.push_with(|| FieldError::new(
                format!("/csv/line/{}/time_s", pair[1].0),
                format!(
                    "the step from the line before is {} s, the mean step {} s: samples must be evenly spaced (within 0.1 %)",
                    Readable(this_step),
                    Readable(step)
                ),
            ));
            if errors.len() >= 100 {
                break;
            }
        }
    }
    let rate_hz = 1.0 / step;
    if !(rate_hz.is_finite() && rate_hz <= MAX_RATE_HZ) {
        errors.push_with(|| {
            FieldError::new(
                format!("/csv/line/{}/time_s", times[1].0),
                format!(
                    "the times give a sampling rate of {} Hz; at most \
                     {MAX_RATE_HZ} Hz",
                    Readable(rate_hz)
                ),
            )
        });
    }
    rate_hz
}

/// The pointer of a field of a request read from CSV.
pub(crate) fn csv_pointer(pointer: &str, lines: &[usize]) -> String {
    if let Some(index) = pointer.strip_prefix("/samples/")
        && let Some(line) = index.parse::<usize>().ok().and_then(|i| lines.get(i))
    {
        return format!("/csv/line/{line}/value");
    }
    if pointer == "/samples" {
        return "/csv".into();
    }
    query_pointer(pointer).unwrap_or_else(|| pointer.to_string())
}

/// A WAV body (PCM 8, 16, 24 or 32 bit, or 32-bit float): the samples of `?channel=` (default
/// 0), integers scaled to ±1 at full scale, times `?calibration=` (the value in `unit` of full
/// scale, default 1).
pub(crate) fn from_wav(
    body: &[u8],
    query: &TimeHistoryQuery,
) -> Result<TimeHistoryRequest, ApiError> {
    let mut errors = FieldErrors::default();
    query_errors(query, true, &mut errors);
    let malformed = |e: hound::Error| ApiError::MalformedBody {
        detail: format!("not a WAV file this service reads (PCM 8–32 bit or 32-bit float): {e}"),
        pointer: "/wav".into(),
    };
    let mut reader = hound::WavReader::new(std::io::Cursor::new(body)).map_err(malformed)?;
    let spec = reader.spec();
    let channels = usize::from(spec.channels);
    let channel = usize::from(query.channel.unwrap_or(0));
    if channel >= channels {
        errors.push_with(|| {
            FieldError::new(
                "/query/channel",
                format!("the file has {channels} channel(s), numbered from 0"),
            )
        });
    }
    let calibration = query.calibration.unwrap_or(1.0);
    if !(calibration.is_finite() && calibration > 0.0) {
        errors.push_with(|| {
            FieldError::new(
                "/query/calibration",
                "must be a finite number above 0 (the value of full scale in unit)",
            )
        });
    }
    if !errors.is_empty() {
        return Err(ApiError::Invalid(errors));
    }
    // Only the channel's samples are kept, each read and scaled once: the record is the one
    // copy of the samples besides the body.
    let stride = channels.max(1);
    let mut samples = Vec::with_capacity(reader.len() as usize / stride);
    let mut keep = |i: usize, value: f64| {
        if i % stride == channel {
            samples.push(value * calibration);
        }
    };
    match (spec.sample_format, spec.bits_per_sample) {
        (hound::SampleFormat::Float, 32) => {
            for (i, s) in reader.samples::<f32>().enumerate() {
                keep(i, f64::from(s.map_err(malformed)?));
            }
        }
        (hound::SampleFormat::Int, bits @ 8..=32) => {
            let full_scale = f64::from(1u32 << (bits - 1));
            for (i, s) in reader.samples::<i32>().enumerate() {
                keep(i, f64::from(s.map_err(malformed)?) / full_scale);
            }
        }
        (format, bits) => {
            return Err(ApiError::MalformedBody {
                detail: format!(
                    "{bits}-bit {format:?} WAV samples are not read: give PCM 8–32 bit or 32-bit float"
                ),
                pointer: "/wav".into(),
            });
        }
    }
    Ok(request(samples, f64::from(spec.sample_rate), query))
}

/// The pointer of a field of a request read from WAV.
pub(crate) fn wav_pointer(pointer: &str) -> String {
    if let Some(index) = pointer.strip_prefix("/samples/") {
        return format!("/wav/sample/{index}");
    }
    if pointer == "/samples" || pointer == "/sampling_rate_hz" {
        return "/wav".into();
    }
    query_pointer(pointer).unwrap_or_else(|| pointer.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_time_table_gives_its_rate_and_each_sample_its_line() {
        // Evenly spaced times 1 ms apart: 1000 Hz; a comment line does not count as a row.
        let body = b"time_s,value\n0,1\n# a note\n0.001,2\n0.002,-3\n";
        let (request, lines) = from_csv(body, &TimeHistoryQuery::default()).unwrap();
        assert!((request.sampling_rate_hz - 1000.0).abs() < 1e-9);
        assert_eq!(request.samples, [1.0, 2.0, -3.0]);
        assert_eq!(lines, [2, 4, 5]);
        // A sample's pointer is its CSV line's value cell.
        assert_eq!(csv_pointer("/samples/2", &lines), "/csv/line/5/value");
        assert_eq!(csv_pointer("/samples", &lines), "/csv");
    }

    #[test]
    fn one_column_takes_its_rate_from_the_query() {
        let query = TimeHistoryQuery {
            sampling_rate_hz: Some(4096.0),
            ..TimeHistoryQuery::default()
        };
        let (request, lines) = from_csv(b"value\n0.5\n-0.5\n0.25\n", &query).unwrap();
        assert_eq!(request.sampling_rate_hz, 4096.0);
        assert_eq!(request.samples, [0.5, -0.5, 0.25]);
        assert_eq!(lines, [2, 3, 4]);
    }

    #[test]
    fn uneven_or_falling_times_are_refused_at_their_line() {
        // The third step is twice the others (beyond the 0.1 % tolerance): said at its line.
        let uneven = b"time_s,value\n0,1\n0.001,2\n0.002,3\n0.004,4\n";
        let error = from_csv(uneven, &TimeHistoryQuery::default()).unwrap_err();
        assert!(
            error
                .field_pointers()
                .contains(&"/csv/line/5/time_s".to_string())
        );
        let falling = b"time_s,value\n0.002,1\n0.001,2\n0,3\n";
        let error = from_csv(falling, &TimeHistoryQuery::default()).unwrap_err();
        assert_eq!(error.field_pointers(), ["/csv/line/4/time_s"]);
    }
}
