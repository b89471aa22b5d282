//! The `compute`, `predict`, `force-density`, `levels`, `openapi` and `healthcheck` commands: the
//! server's code paths without a server.

use std::io::{Read, Write};
use std::path::Path;
use std::time::Duration;

use crate::api::force_density::compute as force_density;
use crate::api::http::limits::RequestLimits;
use crate::api::http::negotiation::AnswerFormat;
use crate::api::http::problem::ApiError;
use crate::api::http::query_string::parse_query;
use crate::api::levels::compute as levels;
use crate::api::model_runs::ProfileSources;
use crate::api::openapi;
use crate::api::transfer_mobility::predict;
use crate::api::tvi::compute::TviInput;
use crate::api::tvi::dto::request::TviQuery;
use crate::domain::profile::ProfileCatalogue;
use crate::machinery::model_budget::ModelBudget;
use crate::machinery::model_cache::ModelCache;
use crate::startup::configuration::{ComputeInput, OutputArgs};
use crate::startup::progress_bar::with_progress_bar;

fn read_body(file: Option<&Path>) -> Result<Vec<u8>, String> {
    Ok(match file {
        Some(path) if path != Path::new("-") => {
            std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?
        }
        _ => {
            let mut body = Vec::new();
            std::io::stdin()
                .read_to_end(&mut body)
                .map_err(|e| format!("cannot read standard input: {e}"))?;
            body
        }
    })
}

fn answer(result: Result<Vec<u8>, ApiError>) -> Result<String, String> {
    match result {
        Ok(json) => Ok(String::from_utf8(json).expect("serde_json writes UTF-8")),
        Err(error) => {
            Err(serde_json::to_string_pretty(&error.problem()).expect("problem serialises"))
        }
    }
}

/// Writes to standard output; a reader that went away (`| head`) ends the command quietly, as
/// for any Unix filter, instead of a panic.
fn print_stdout(text: &str) -> std::process::ExitCode {
    let mut stdout = std::io::stdout().lock();
    match stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush())
    {
        Err(error) if error.kind() != std::io::ErrorKind::BrokenPipe => {
            eprintln!("cannot write the answer: {error}");
            std::process::ExitCode::FAILURE
        }
        _ => std::process::ExitCode::SUCCESS,
    }
}

/// Whether to pretty-print: asked for, or a person is reading the terminal.
fn pretty(output: OutputArgs) -> bool {
    use std::io::IsTerminal;
    output.pretty || std::io::stdout().is_terminal()
}

/// JSON re-indented with its keys in the order they came: an answer's order is part of how it
/// reads (a `serde_json::Value` would sort them).
fn indented(json: &str) -> String {
    let mut out = Vec::new();
    let mut deserializer = serde_json::Deserializer::from_str(json);
    serde_transcode::transcode(
        &mut deserializer,
        &mut serde_json::Serializer::pretty(&mut out),
    )
    .expect("the answer is JSON");
    String::from_utf8(out).expect("serde_json writes UTF-8")
}

/// Prints the response on stdout (exit status 0), pretty when `pretty`, or the problem on stderr
/// (exit status 1).
fn report(result: Result<String, String>, output: OutputArgs) -> std::process::ExitCode {
    match result {
        Ok(json) if pretty(output) => print_stdout(&format!("{}\n", indented(&json))),
        Ok(json) => print_stdout(&format!("{json}\n")),
        Err(problem) => {
            eprintln!("{problem}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// Computes one `POST /tvi` JSON body; the response JSON on success, the problem JSON on failure.
pub fn compute(file: Option<&Path>, limits: RequestLimits) -> Result<String, String> {
    compute_as(file, limits, &ComputeInput::default(), AnswerFormat::Json)
}

/// Whether the `compute` command reads its body as CSV: asked for, or a file named `*.csv`.
fn reads_csv(file: Option<&Path>, input: &ComputeInput) -> bool {
    input.csv_body
        || file.is_some_and(|path| {
            path.extension()
                .is_some_and(|extension| extension.eq_ignore_ascii_case("csv"))
        })
}

/// [`compute`] of a JSON or CSV body with the options of `input`, written as `format` (JSON, or
/// the CSV ranking table).
fn compute_as(
    file: Option<&Path>,
    limits: RequestLimits,
    input: &ComputeInput,
    format: AnswerFormat,
) -> Result<String, String> {
    let body = read_body(file)?;
    let csv_body = reads_csv(file, input);
    let catalogue = ProfileCatalogue::built_in();
    let model_cache = ModelCache::new(1);
    let sources = ProfileSources {
        catalogue: &catalogue,
        model_cache: &model_cache,
        model_budget: &ModelBudget::unlimited(),
    };
    let query = parse_query::<TviQuery>(input.query.as_deref().unwrap_or(""))
        .and_then(|query| query.check(csv_body, format).map(|()| query));
    answer(query.and_then(|query| {
        let tvi_input = TviInput::parse(&body, csv_body, &query)?;
        let mut bytes = Vec::new();
        tvi_input.respond(format, sources, limits, &query, None, &mut bytes)?;
        Ok(bytes)
    }))
}

/// Runs `compute` as a command: the JSON answer, or with `csv` the ranking table.
pub fn run_compute(
    file: Option<&Path>,
    limits: RequestLimits,
    input: &ComputeInput,
    output: OutputArgs,
    csv: bool,
) -> std::process::ExitCode {
    if csv {
        match with_progress_bar(|| compute_as(file, limits, input, AnswerFormat::Csv)) {
            Ok(table) => print_stdout(&table),
            Err(problem) => {
                eprintln!("{problem}");
                std::process::ExitCode::FAILURE
            }
        }
    } else {
        report(
            with_progress_bar(|| compute_as(file, limits, input, AnswerFormat::Json)),
            output,
        )
    }
}

/// Computes one `POST /transfer-mobility/predict` body on all cores, without a time limit.
pub fn predict(file: Option<&Path>) -> Result<String, String> {
    let body = read_body(file)?;
    answer(predict::compute_json(
        &body,
        &ModelCache::new(0),
        &ModelBudget::unlimited(),
    ))
}

/// Runs `predict` as a command.
pub fn run_predict(file: Option<&Path>, output: OutputArgs) -> std::process::ExitCode {
    report(with_progress_bar(|| predict(file)), output)
}

/// Computes one `POST /force-density/predict` body on all cores, without a time limit.
pub fn force_density(file: Option<&Path>) -> Result<String, String> {
    let body = read_body(file)?;
    answer(force_density::compute_json(
        &body,
        &ModelCache::new(1),
        &ModelBudget::unlimited(),
    ))
}

/// Runs `force-density` as a command.
pub fn run_force_density(file: Option<&Path>, output: OutputArgs) -> std::process::ExitCode {
    report(with_progress_bar(|| force_density(file)), output)
}

/// Computes one `POST /levels` body on all cores, without a time limit.
pub fn levels(file: Option<&Path>, limits: RequestLimits) -> Result<String, String> {
    let body = read_body(file)?;
    let catalogue = ProfileCatalogue::built_in();
    answer(levels::compute_json(
        &body,
        &catalogue,
        &ModelCache::default(),
        &ModelBudget::unlimited(),
        limits,
    ))
}

/// Runs `levels` as a command.
pub fn run_levels(
    file: Option<&Path>,
    limits: RequestLimits,
    output: OutputArgs,
) -> std::process::ExitCode {
    report(with_progress_bar(|| levels(file, limits)), output)
}

pub fn run_openapi() -> std::process::ExitCode {
    print_stdout(&openapi::document_json())
}

/// `GET /readyz` of a service at `listen` over plain HTTP/1.1 (std only: the container image has
/// no curl). Exit status 0 for a 200 within `timeout`.
pub fn run_healthcheck(listen: std::net::SocketAddr, timeout: Duration) -> std::process::ExitCode {
    match readiness(listen, timeout) {
        Ok(200) => std::process::ExitCode::SUCCESS,
        Ok(status) => {
            eprintln!("not ready: GET /readyz answered {status}");
            std::process::ExitCode::FAILURE
        }
        Err(error) => {
            eprintln!("not ready: {error}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// The status code of `GET /readyz`.
fn readiness(listen: std::net::SocketAddr, timeout: Duration) -> std::io::Result<u16> {
    use std::io::BufRead;
    let mut address = listen;
    if address.ip().is_unspecified() {
        address.set_ip(match address {
            std::net::SocketAddr::V4(_) => std::net::Ipv4Addr::LOCALHOST.into(),
            std::net::SocketAddr::V6(_) => std::net::Ipv6Addr::LOCALHOST.into(),
        });
    }
    let stream = std::net::TcpStream::connect_timeout(&address, timeout)?;
    stream.set_read_timeout(Some(timeout))?;
    stream.set_write_timeout(Some(timeout))?;
    (&stream).write_all(
        format!("GET /readyz HTTP/1.1\r\nHost: {address}\r\nConnection: close\r\n\r\n").as_bytes(),
    )?;
    let mut status_line = String::new();
    std::io::BufReader::new(&stream).read_line(&mut status_line)?;
    // "HTTP/1.1 200 OK"
    status_line
        .split_whitespace()
        .nth(1)
        .and_then(|code| code.parse().ok())
        .ok_or_else(|| {
            std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("not an HTTP answer: {status_line:?}"),
            )
        })
}
