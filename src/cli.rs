//! The `compute`, `predict`, `force-density`, `levels` and `openapi` commands: the server's code paths without a server.

use std::io::{Read, Write};
use std::path::Path;

use crate::api::limits::{ModelBudget, RequestLimits};
use crate::api::parse::ProfileSources;
use crate::api::problem::ApiError;
use crate::api::{force_density, levels, openapi, predict, tvi};
use crate::domain::profile::ProfileCatalog;
use crate::model_cache::ModelCache;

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

/// Prints the response on stdout (exit status 0) or the problem on stderr (exit status 1).
fn report(result: Result<String, String>) -> std::process::ExitCode {
    match result {
        Ok(json) => {
            let mut stdout = std::io::stdout().lock();
            let _ = writeln!(stdout, "{json}");
            std::process::ExitCode::SUCCESS
        }
        Err(problem) => {
            eprintln!("{problem}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// Computes one `POST /tvi` body; the response JSON on success, the problem JSON on failure.
pub fn compute(file: Option<&Path>, limits: RequestLimits) -> Result<String, String> {
    let body = read_body(file)?;
    let catalog = ProfileCatalog::built_in();
    let model_cache = ModelCache::new(1);
    let sources = ProfileSources {
        catalog: &catalog,
        model_cache: &model_cache,
        model_budget: ModelBudget::unlimited(),
    };
    answer(tvi::compute_json(&body, sources, limits))
}

/// Runs `compute` as a command.
pub fn run_compute(file: Option<&Path>, limits: RequestLimits) -> std::process::ExitCode {
    report(compute(file, limits))
}

/// Computes one `POST /transfer-mobility/predict` body on all cores, without a time limit.
pub fn predict(file: Option<&Path>) -> Result<String, String> {
    let body = read_body(file)?;
    answer(predict::compute_json(
        &body,
        &ModelCache::new(0),
        ModelBudget::unlimited(),
    ))
}

/// Runs `predict` as a command.
pub fn run_predict(file: Option<&Path>) -> std::process::ExitCode {
    report(predict(file))
}

/// Computes one `POST /force-density/predict` body on all cores, without a time limit.
pub fn force_density(file: Option<&Path>) -> Result<String, String> {
    let body = read_body(file)?;
    answer(force_density::compute_json(
        &body,
        &ModelCache::new(1),
        ModelBudget::unlimited(),
    ))
}

/// Runs `force-density` as a command.
pub fn run_force_density(file: Option<&Path>) -> std::process::ExitCode {
    report(force_density(file))
}

/// Computes one `POST /levels` body on all cores, without a time limit.
pub fn levels(file: Option<&Path>, limits: RequestLimits) -> Result<String, String> {
    let body = read_body(file)?;
    let catalog = ProfileCatalog::built_in();
    answer(levels::compute_json(
        &body,
        &catalog,
        &ModelCache::default(),
        ModelBudget::unlimited(),
        limits,
    ))
}

/// Runs `levels` as a command.
pub fn run_levels(file: Option<&Path>, limits: RequestLimits) -> std::process::ExitCode {
    report(levels(file, limits))
}

pub fn run_openapi() -> std::process::ExitCode {
    print!("{}", openapi::document_json());
    std::process::ExitCode::SUCCESS
}
