//! A `POST /tvi` body as CSV (`Content-Type: text/csv`), in the long format analysers export:
//!
//! ```text
//! vehicle_id,source,measurement,frequency_hz,level_db[,reference][,label]
//! T1,velocity_level,p1,10,62.1
//! T1,transfer_mobility,p1,10,-141.3
//! T2,force_density,,10,71.0
//! ```
//!
//! `source` is `velocity_level`, `transfer_mobility` or `force_density`; `measurement` groups a
//! velocity level with its transfer mobility (any name; empty for a force density). Columns may
//! come in any order. The rows become the JSON request they stand for, which is then computed as
//! any other; its errors are pointed back at the CSV: `/csv/line/{line}/{column}` (line 1 is the
//! header), or `/query/{parameter}` for an option of the query string.

use crate::domain::readable::Readable;

use std::collections::HashMap;

use crate::api::http::problem::{
    ApiError, FieldError, FieldErrors, MAX_EXCERPT_CHARS, escape_pointer_token, excerpt,
};
use crate::api::input::csv_text::{
    Dialect, LineCounter, delimiter_hint, not_a_number, refuse_one_line, utf8_text,
};
use crate::api::input::measurements::Measurement;
use crate::api::input::parser::khz_detail;
use crate::api::input::spectrum::Spectrum;
use crate::api::input::vehicles::Vehicle;
use crate::api::tvi::dto::request::{OutsideBands, ProjectInput, TviQuery, TviRequest};
use crate::domain::bands::{Band, BandError};

/// The columns a CSV body must have.
pub(crate) const REQUIRED_COLUMNS: [&str; 5] = [
    "vehicle_id",
    "source",
    "measurement",
    "frequency_hz",
    "level_db",
];
/// The columns it may have besides.
pub(crate) const OPTIONAL_COLUMNS: [&str; 2] = ["reference", "label"];

/// The request a CSV body stands for, with where each part of it came from.
pub(crate) struct CsvRequest {
    pub request: TviRequest,
    origins: Origins,
    /// What was left out, for the answer's `notes`.
    pub notes: Vec<String>,
}

/// Lines (1 = header) of each part of the request built from the rows.
#[derive(Default)]
struct Origins {
    vehicles: Vec<VehicleOrigin>,
}

#[derive(Default)]
struct VehicleOrigin {
    first_line: usize,
    force_density: Vec<usize>,
    measurements: Vec<MeasurementOrigin>,
}

#[derive(Default)]
struct MeasurementOrigin {
    first_line: usize,
    velocity_level: Vec<usize>,
    transfer_mobility: Vec<usize>,
}

/// The spectrum a row adds to.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Source {
    VelocityLevel,
    TransferMobility,
    ForceDensity,
}

impl Source {
    fn parse(text: &str) -> Option<Self> {
        match text {
            "velocity_level" => Some(Source::VelocityLevel),
            "transfer_mobility" => Some(Source::TransferMobility),
            "force_density" => Some(Source::ForceDensity),
            _ => None,
        }
    }
}

fn at(line: usize, column: &str) -> String {
    format!("/csv/line/{line}/{}", escape_pointer_token(column))
}

/// One spectrum being filled row by row, and the lines it came from.
fn push_row(spectrum: &mut Spectrum, lines: &mut Vec<usize>, line: usize, row: &Row) {
    spectrum.frequencies_hz.push(row.frequency_hz);
    spectrum.levels_db.push(row.level_db);
    lines.push(line);
}

struct Row {
    vehicle_id: String,
    source: Source,
    measurement: String,
    frequency_hz: f64,
    level_db: f64,
    reference: Option<String>,
    label: Option<String>,
}

/// Parses a CSV body with the options of its query string.
pub(crate) fn parse_csv_request(body: &[u8], query: &TviQuery) -> Result<CsvRequest, ApiError> {
    let text = utf8_text(body)?;
    let dialect = Dialect::of(&text, query.delimiter, query.decimal);
    refuse_one_line(
        &text,
        dialect,
        REQUIRED_COLUMNS.len() + OPTIONAL_COLUMNS.len(),
    )?;
    let mut reader = csv::ReaderBuilder::new()
        .delimiter(dialect.delimiter)
        .trim(csv::Trim::All)
        .flexible(false)
        .from_reader(&*text);
    let mut lines = LineCounter::new(&text, None);
    let header = reader
        .headers()
        .map_err(|e| malformed(&e, &mut lines))?
        .clone();
    let column = columns(&header)?;
    // Capped as it is collected: a body of empty rows must not hold an error per row.
    let mut errors = FieldErrors::default();
    let mut rows = Vec::new();
    let mut left_out: Vec<(usize, f64)> = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| malformed(&e, &mut lines))?;
        let cells = Cells {
            record: &record,
            column: &column,
            dialect,
            line: record.position().map_or(0, |p| lines.line_at(p.byte())),
        };
        match parse_row(&cells, &mut errors) {
            ParsedRow::Row(row) => rows.push((cells.line, row)),
            ParsedRow::OutsideBands { frequency_hz } => left_out.push((cells.line, frequency_hz)),
            ParsedRow::Invalid => {}
        }
    }
    refuse_outside_bands(&rows, &left_out, query, &mut errors);
    if rows.is_empty() && errors.is_empty() {
        errors.push_with(|| FieldError::new("/csv/line/2", "no rows: give at least one vehicle"));
    }
    let (request, origins) = assemble(rows, query, &mut errors);
    if !errors.is_empty() {
        return Err(ApiError::Invalid(errors));
    }
    Ok(CsvRequest {
        request,
        origins,
        notes: left_out_notes(&left_out),
    })
}

/// The cells of one row, by column name.
struct Cells<'r> {
    record: &'r csv::StringRecord,
    column: &'r HashMap<String, usize>,
    dialect: Dialect,
    /// The row's line (1 = header).
    line: usize,
}

impl<'r> Cells<'r> {
    /// The cell of column `name`, empty if the header has no such column.
    fn text(&self, name: &str) -> &'r str {
        self.column
            .get(name)
            .and_then(|&i| self.record.get(i))
            .unwrap_or("")
    }

    /// The cell of column `name` unless it is empty.
    fn optional(&self, name: &str) -> Option<String> {
        Some(self.text(name).to_string()).filter(|t| !t.is_empty())
    }

    /// The finite number in column `name`, else an error at its cell.
    fn number(&self, name: &str, errors: &mut FieldErrors) -> Option<f64> {
        let number = self.dialect.number(self.text(name));
        if number.is_none() {
            errors.push_with(|| not_a_number(at(self.line, name), self.text(name), self.dialect));
        }
        number
    }
}

/// What one data row is.
enum ParsedRow {
    Row(Row),
    /// A row of a band outside 1–315 Hz: left out if the query asks, else refused.
    OutsideBands {
        frequency_hz: f64,
    },
    /// A row with errors (reported).
    Invalid,
}

/// One data row, every bad cell of it reported.
fn parse_row(cells: &Cells<'_>, errors: &mut FieldErrors) -> ParsedRow {
    let line = cells.line;
    let source = row_source(cells, errors);
    let vehicle_id = cells.text("vehicle_id").to_string();
    if vehicle_id.is_empty() {
        errors.push_with(|| FieldError::new(at(line, "vehicle_id"), "must not be empty"));
    }
    let measurement = cells.text("measurement").to_string();
    check_measurement(line, source, &measurement, errors);
    let (frequency_hz, level_db) = (
        cells.number("frequency_hz", errors),
        cells.number("level_db", errors),
    );
    let (Some(source), Some(frequency_hz), Some(level_db)) = (source, frequency_hz, level_db)
    else {
        return ParsedRow::Invalid;
    };
    if let Err(BandError::OutOfRange { .. }) = Band::from_frequency(frequency_hz) {
        return ParsedRow::OutsideBands { frequency_hz };
    }
    ParsedRow::Row(Row {
        vehicle_id,
        source,
        measurement,
        frequency_hz,
        level_db,
        reference: cells.optional("reference"),
        label: cells.optional("label"),
    })
}

/// The row's source, else an error at its cell.
fn row_source(cells: &Cells<'_>, errors: &mut FieldErrors) -> Option<Source> {
    let source = Source::parse(cells.text("source"));
    if source.is_none() {
        errors.push_with(|| {
            FieldError::new(
                at(cells.line, "source"),
                format!(
                    "{:?} is not a source: give velocity_level, transfer_mobility or force_density",
                    excerpt(cells.text("source"), MAX_EXCERPT_CHARS)
                ),
            )
        });
    }
    source
}

/// A force density's row names no measurement; a velocity level's or transfer mobility's does.
fn check_measurement(
    line: usize,
    source: Option<Source>,
    measurement: &str,
    errors: &mut FieldErrors,
) {
    match source {
        Some(Source::ForceDensity) if !measurement.is_empty() => {
            errors.push_with(|| {
                FieldError::new(
                    at(line, "measurement"),
                    "a force density belongs to no measurement: leave it empty",
                )
            });
        }
        Some(Source::VelocityLevel | Source::TransferMobility) if measurement.is_empty() => {
            errors.push_with(|| FieldError::new(
                at(line, "measurement"),
                "name the measurement this row belongs to (it pairs a velocity level with its transfer mobility)",
            ));
        }
        _ => {}
    }
}

/// Rows of bands outside 1–315 Hz: refused at their lines unless the query leaves them out, and
/// said once when they are the service's bands in kHz.
fn refuse_outside_bands(
    rows: &[(usize, Row)],
    outside: &[(usize, f64)],
    query: &TviQuery,
    errors: &mut FieldErrors,
) {
    let frequencies_hz: Vec<f64> = outside.iter().map(|&(_, f)| f).collect();
    if rows.is_empty() && Band::are_khz_of_served_bands(&frequencies_hz) {
        errors.push_with(|| {
            FieldError::new(
                at(outside[0].0, "frequency_hz"),
                khz_detail(&frequencies_hz),
            )
        });
        return;
    }
    if query.outside_bands == Some(OutsideBands::Ignore) {
        return;
    }
    for &(line, frequency_hz) in outside {
        errors.push_with(|| {
            FieldError::new(
                at(line, "frequency_hz"),
                format!(
                    "{} Hz is outside the service's 1–315 Hz; leave such rows out, or \
                     ask for that with ?outside_bands=ignore",
                    Readable(frequency_hz)
                ),
            )
        });
    }
}

/// The answer's note on the rows left out (line, frequency in Hz), none if none was.
fn left_out_notes(left_out: &[(usize, f64)]) -> Vec<String> {
    if left_out.is_empty() {
        return Vec::new();
    }
    let mut frequencies: Vec<f64> = left_out.iter().map(|&(_, f)| f).collect();
    frequencies.sort_by(f64::total_cmp);
    frequencies.dedup();
    vec![format!(
        "{} CSV rows of bands outside 1–315 Hz were left out (outside_bands=ignore): {} Hz",
        left_out.len(),
        frequencies
            .iter()
            .map(|&f| Readable(f).to_string())
            .collect::<Vec<_>>()
            .join(", ")
    )]
}

fn malformed(error: &csv::Error, lines: &mut LineCounter) -> ApiError {
    let pointer = error.position().map_or_else(
        || "/csv".to_string(),
        |p| format!("/csv/line/{}", lines.line_at(p.byte())),
    );
    ApiError::MalformedBody {
        detail: format!("not a CSV table: {error}"),
        pointer,
    }
}

/// Column positions by name; every required column present, no unknown one.
fn columns(header: &csv::StringRecord) -> Result<HashMap<String, usize>, ApiError> {
    let mut errors = FieldErrors::default();
    let mut positions = HashMap::new();
    for (index, name) in header.iter().enumerate() {
        if !(REQUIRED_COLUMNS.contains(&name) || OPTIONAL_COLUMNS.contains(&name)) {
            errors.push_with(|| {
                let separated = delimiter_hint(name).map_or(String::new(), |by| {
                    format!(" (its cells look separated by {by}s: give ?delimiter={by})")
                });
                FieldError::new(
                    at(1, name),
                    format!(
                        "unknown column{separated}; the columns are {} and optionally {}",
                        REQUIRED_COLUMNS.join(","),
                        OPTIONAL_COLUMNS.join(",")
                    ),
                )
            });
        } else if positions.insert(name.to_string(), index).is_some() {
            errors.push_with(|| FieldError::new(at(1, name), "this column is given twice"));
        }
    }
    for required in REQUIRED_COLUMNS {
        if !positions.contains_key(required) {
            errors.push_with(|| {
                FieldError::new(
                    "/csv/line/1",
                    format!("the header lacks the column {required}"),
                )
            });
        }
    }
    if errors.is_empty() {
        Ok(positions)
    } else {
        Err(ApiError::Invalid(errors))
    }
}

/// Groups the rows into vehicles (in the order they first appear) and measurements.
fn assemble(
    rows: Vec<(usize, Row)>,
    query: &TviQuery,
    errors: &mut FieldErrors,
) -> (TviRequest, Origins) {
    let mut assembly = Assembly::default();
    for (line, row) in rows {
        let v = assembly.vehicle(line, &row);
        take_label(&mut assembly.vehicles[v], line, &row, errors);
        let (spectrum, lines) = assembly.spectrum(v, line, &row);
        take_reference(spectrum, lines, line, &row, errors);
        push_row(spectrum, lines, line, &row);
    }
    (tvi_request(assembly.vehicles, query), assembly.origins)
}

/// The vehicles being built from the rows, with the lines of their parts.
#[derive(Default)]
struct Assembly {
    vehicles: Vec<Vehicle>,
    origins: Origins,
    /// Vehicle id → index in `vehicles`.
    vehicle_index: HashMap<String, usize>,
    /// (vehicle index, measurement name) → index in that vehicle's measurements.
    measurement_index: HashMap<(usize, String), usize>,
}

impl Assembly {
    /// The index of the row's vehicle, added (first seen on `line`) if new.
    fn vehicle(&mut self, line: usize, row: &Row) -> usize {
        *self
            .vehicle_index
            .entry(row.vehicle_id.clone())
            .or_insert_with(|| {
                self.vehicles.push(Vehicle {
                    id: row.vehicle_id.clone(),
                    label: None,
                    measurements: None,
                    force_density: None,
                    model: None,
                    transposition_model: None,
                });
                self.origins.vehicles.push(VehicleOrigin {
                    first_line: line,
                    ..VehicleOrigin::default()
                });
                self.vehicles.len() - 1
            })
    }

    /// The spectrum of vehicle `v` the row adds to, and the lines of its rows so far; the
    /// row's measurement is added (first seen on `line`) if new.
    fn spectrum(&mut self, v: usize, line: usize, row: &Row) -> (&mut Spectrum, &mut Vec<usize>) {
        let (vehicle, origin) = (&mut self.vehicles[v], &mut self.origins.vehicles[v]);
        match row.source {
            Source::ForceDensity => (
                vehicle.force_density.get_or_insert_with(empty_spectrum),
                &mut origin.force_density,
            ),
            Source::VelocityLevel | Source::TransferMobility => {
                let measurements = vehicle.measurements.get_or_insert_with(Vec::new);
                let m = *self
                    .measurement_index
                    .entry((v, row.measurement.clone()))
                    .or_insert_with(|| {
                        measurements.push(new_measurement(&row.measurement));
                        origin.measurements.push(MeasurementOrigin {
                            first_line: line,
                            ..MeasurementOrigin::default()
                        });
                        measurements.len() - 1
                    });
                let (measurement, origin) = (&mut measurements[m], &mut origin.measurements[m]);
                if row.source == Source::VelocityLevel {
                    (
                        measurement
                            .velocity_level
                            .get_or_insert_with(empty_spectrum),
                        &mut origin.velocity_level,
                    )
                } else {
                    (
                        measurement
                            .transfer_mobility
                            .get_or_insert_with(empty_spectrum),
                        &mut origin.transfer_mobility,
                    )
                }
            }
        }
    }
}

fn empty_spectrum() -> Spectrum {
    Spectrum {
        frequencies_hz: Vec::new(),
        levels_db: Vec::new(),
        reference: None,
    }
}

/// A measurement named `passage`, its velocity level still empty.
fn new_measurement(passage: &str) -> Measurement {
    Measurement {
        velocity_level: Some(empty_spectrum()),
        velocity_time_history: None,
        transfer_mobility: None,
        point_transfer_mobilities: None,
        distance_m: None,
        transfer_mobility_distance_m: None,
        transfer_mobility_noise_floor: None,
        passage: Some(passage.to_string()),
        site: None,
    }
}

/// The row's label becomes its vehicle's if it has none yet; a different one is an error.
fn take_label(vehicle: &mut Vehicle, line: usize, row: &Row, errors: &mut FieldErrors) {
    match (&row.label, &vehicle.label) {
        (Some(label), None) => vehicle.label = Some(label.clone()),
        (Some(label), Some(first)) if label != first => errors.push_with(|| {
            FieldError::new(
                at(line, "label"),
                format!(
                    "vehicle {:?} is labelled {:?} on an earlier line",
                    excerpt(&row.vehicle_id, MAX_EXCERPT_CHARS),
                    excerpt(first, MAX_EXCERPT_CHARS)
                ),
            )
        }),
        _ => {}
    }
}

/// The first row of a spectrum gives its reference; a later row with another one is an error.
fn take_reference(
    spectrum: &mut Spectrum,
    lines: &[usize],
    line: usize,
    row: &Row,
    errors: &mut FieldErrors,
) {
    match (&row.reference, &spectrum.reference) {
        (Some(reference), None) if lines.is_empty() => {
            spectrum.reference = Some(reference.clone());
        }
        (given, first) if given != first => errors.push_with(|| {
            FieldError::new(
                at(line, "reference"),
                format!(
                    "the rows of one spectrum share one reference; an earlier row of it has {}",
                    first.as_deref().unwrap_or("none (the default)")
                ),
            )
        }),
        _ => {}
    }
}

/// The request the vehicles stand for, with the options of the query string.
fn tvi_request(vehicles: Vec<Vehicle>, query: &TviQuery) -> TviRequest {
    TviRequest {
        vehicles,
        reference_vehicle: query.reference_vehicle.clone(),
        profile: query.profile.clone(),
        weighting: None,
        site: None,
        sites: None,
        transposition: None,
        band_policy: query.band_policy.unwrap_or_default(),
        mean: query.mean.unwrap_or_default(),
        thresholds_db: None,
        detail: None,
        plausibility: query.plausibility.unwrap_or_default(),
        project: (query.project_name.is_some() || query.project_reference.is_some()).then(|| {
            ProjectInput {
                name: query.project_name.clone(),
                reference: query.project_reference.clone(),
                ..ProjectInput::default()
            }
        }),
    }
}

impl CsvRequest {
    /// Points an error of the request built from the CSV at the CSV's lines and the query.
    pub(crate) fn locate(&self, error: ApiError) -> ApiError {
        error.map_pointers(|pointer| self.origins.locate(pointer))
    }
}

impl Origins {
    /// `/vehicles/0/measurements/1/velocity_level/frequencies_hz/3` →
    /// `/csv/line/17/frequency_hz`; top-level options → `/query/{name}`.
    fn locate(&self, pointer: &str) -> String {
        let parts: Vec<&str> = pointer.split('/').skip(1).collect();
        let index = |i: usize| parts.get(i).and_then(|p| p.parse::<usize>().ok());
        let Some(&first) = parts.first() else {
            return "/csv".into();
        };
        if first == "project" {
            return format!("/query/project_{}", parts.get(1).unwrap_or(&"name"));
        }
        if first != "vehicles" {
            return format!("/query/{first}");
        }
        let Some(vehicle) = index(1).and_then(|v| self.vehicles.get(v)) else {
            return "/csv".into();
        };
        let spectrum_row = |lines: &[usize], rest: &[&str], fallback: usize| -> String {
            let row = rest
                .get(1)
                .and_then(|i| i.parse::<usize>().ok())
                .and_then(|i| lines.get(i).copied());
            match (rest.first().copied(), row) {
                (Some("frequencies_hz"), Some(line)) => at(line, "frequency_hz"),
                (Some("levels_db"), Some(line)) => at(line, "level_db"),
                (Some("reference"), _) => {
                    at(lines.first().copied().unwrap_or(fallback), "reference")
                }
                _ => format!("/csv/line/{}", lines.first().copied().unwrap_or(fallback)),
            }
        };
        match parts.get(2).copied() {
            Some("force_density") => {
                spectrum_row(&vehicle.force_density, &parts[3..], vehicle.first_line)
            }
            Some("measurements") => {
                let Some(measurement) = index(3).and_then(|m| vehicle.measurements.get(m)) else {
                    return format!("/csv/line/{}", vehicle.first_line);
                };
                let rest = parts.get(5..).unwrap_or(&[]);
                match parts.get(4).copied() {
                    Some("velocity_level") => {
                        spectrum_row(&measurement.velocity_level, rest, measurement.first_line)
                    }
                    Some("transfer_mobility") => {
                        spectrum_row(&measurement.transfer_mobility, rest, measurement.first_line)
                    }
                    _ => format!("/csv/line/{}/measurement", measurement.first_line),
                }
            }
            Some("id") => at(vehicle.first_line, "vehicle_id"),
            Some("label") => at(vehicle.first_line, "label"),
            _ => format!("/csv/line/{}/vehicle_id", vehicle.first_line),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(body: &str, query: TviQuery) -> Result<CsvRequest, ApiError> {
        parse_csv_request(body.as_bytes(), &query)
    }

    fn pointers(error: ApiError) -> Vec<String> {
        error
            .problem()
            .errors
            .iter()
            .map(|e| e.pointer.clone())
            .collect()
    }

    const HEADER: &str = "vehicle_id,source,measurement,frequency_hz,level_db\n";

    #[test]
    fn rows_become_vehicles_measurements_and_spectra_in_order() {
        let body = format!(
            "{HEADER}T1,velocity_level,p1,10,62\nT1,transfer_mobility,p1,10,-140\n\
             T2,force_density,,10,70\nT1,velocity_level,p2,10,63\nT1,transfer_mobility,p2,10,-141\n"
        );
        let parsed = parse(&body, TviQuery::default()).unwrap();
        let vehicles = &parsed.request.vehicles;
        assert_eq!(vehicles.len(), 2);
        assert_eq!(vehicles[0].id, "T1");
        let measurements = vehicles[0].measurements.as_ref().unwrap();
        assert_eq!(measurements.len(), 2);
        assert_eq!(
            measurements[1].velocity_level.as_ref().unwrap().levels_db,
            vec![63.0]
        );
        assert_eq!(
            measurements[1]
                .transfer_mobility
                .as_ref()
                .unwrap()
                .levels_db,
            vec![-141.0]
        );
        assert_eq!(
            vehicles[1].force_density.as_ref().unwrap().levels_db,
            vec![70.0]
        );
        // Line 5 (the header is line 1) is the second measurement's velocity level.
        let located = parsed
            .origins
            .locate("/vehicles/0/measurements/1/velocity_level/levels_db/0");
        assert_eq!(located, "/csv/line/5/level_db");
    }

    #[test]
    fn bad_cells_are_pointed_at_by_line_and_column() {
        let body = format!("{HEADER}T1,velocity_level,p1,ten,62\nT1,speed,p1,10,x\n");
        let error = parse(&body, TviQuery::default()).err().unwrap();
        assert_eq!(
            pointers(error),
            [
                "/csv/line/2/frequency_hz",
                "/csv/line/3/source",
                "/csv/line/3/level_db"
            ]
        );
    }

    #[test]
    fn bands_outside_the_range_are_refused_or_left_out_when_asked() {
        let body = format!(
            "{HEADER}T1,force_density,,0.8,50\nT1,force_density,,10,60\nT1,force_density,,20000,40\n"
        );
        let error = parse(&body, TviQuery::default()).err().unwrap();
        assert_eq!(
            pointers(error),
            ["/csv/line/2/frequency_hz", "/csv/line/4/frequency_hz"]
        );
        let query = TviQuery {
            outside_bands: Some(OutsideBands::Ignore),
            ..TviQuery::default()
        };
        let parsed = parse(&body, query).unwrap();
        let spectrum = parsed.request.vehicles[0].force_density.as_ref().unwrap();
        assert_eq!(spectrum.frequencies_hz, vec![10.0]);
        assert!(parsed.notes[0].contains("2 CSV rows"), "{:?}", parsed.notes);
    }

    #[test]
    fn the_header_must_name_the_columns() {
        let error = parse("vehicle_id,source,freq,level_db\n", TviQuery::default())
            .err()
            .unwrap();
        let pointers = pointers(error);
        assert!(
            pointers.contains(&"/csv/line/1/freq".to_string()),
            "{pointers:?}"
        );
        assert!(
            pointers.contains(&"/csv/line/1".to_string()),
            "{pointers:?}"
        );
    }

    #[test]
    fn a_spreadsheets_byte_order_mark_is_not_part_of_the_header() {
        let body = format!("\u{feff}{HEADER}T1,force_density,,10,60\n");
        let parsed = parse(&body, TviQuery::default()).unwrap();
        assert_eq!(parsed.request.vehicles[0].id, "T1");
    }

    #[test]
    fn one_spectrum_has_one_reference() {
        let body = "vehicle_id,source,measurement,frequency_hz,level_db,reference\n\
                    T1,velocity_level,p1,10,62,5e-8 m/s\nT1,velocity_level,p1,12.5,62,1e-9 m/s\n";
        let error = parse(body, TviQuery::default()).err().unwrap();
        assert_eq!(pointers(error), ["/csv/line/3/reference"]);
    }
}
