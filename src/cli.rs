//! The `compute` and `openapi` commands: the server's code paths without a server.

use crate::api::parse::ProfileSources;
use crate::model_cache::ModelCache;
use std::io::{Read, Write};
use std::path::Path;

use crate::api::limits::{ModelBudget, RequestLimits};
use crate::api::{openapi, tvi};
use crate::domain::profile::ProfileCatalog;

/// Computes one request body; the response JSON on success, the problem JSON on failure.
pub fn compute(file: Option<&Path>, limits: RequestLimits) -> Result<String, String> {
    let body = match file {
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
    };
    let catalog = ProfileCatalog::built_in();
    let model_cache = ModelCache::new(1);
    let sources = ProfileSources {
        catalog: &catalog,
        model_cache: &model_cache,
        model_budget: ModelBudget::unlimited(),
    };
    match tvi::compute_json(&body, sources, limits) {
        Ok(json) => Ok(String::from_utf8(json).expect("serde_json writes UTF-8")),
        Err(error) => {
            Err(serde_json::to_string_pretty(&error.problem()).expect("problem serialises"))
        }
    }
}

/// Runs `compute` as a command: exit status 0 with the response on stdout, 1 with the problem on
/// stderr.
pub fn run_compute(file: Option<&Path>, limits: RequestLimits) -> std::process::ExitCode {
    match compute(file, limits) {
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

pub fn run_openapi() -> std::process::ExitCode {
    print!("{}", openapi::document_json());
    std::process::ExitCode::SUCCESS
}
