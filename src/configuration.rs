//! Command line and environment: one flag and one variable for each setting.

use std::net::SocketAddr;
use std::path::PathBuf;

use axum::http::{HeaderName, HeaderValue, Method, header};
use clap::{Parser, Subcommand};
use tower_http::cors::CorsLayer;

use crate::auth::{ApiKeys, load_keys};

use crate::api::limits::{DEFAULT_MAX_MEASUREMENTS, DEFAULT_MAX_VEHICLES, RequestLimits};

/// Default maximum body size: room for 10,000 vehicles with one measurement each over 26 bands.
pub const DEFAULT_MAX_BODY_BYTES: usize = 32 * 1024 * 1024;

#[derive(Debug, Parser)]
#[command(
    name = "tvi-service",
    version,
    about = "Track-independent vehicle indicator (TVI) service for railway ground-borne vibration and noise"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    #[command(flatten)]
    pub serve: ServeSettings,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Serve the HTTP API (the default).
    Serve,
    /// Compute one POST /tvi request body from FILE (or standard input) and print the response.
    Compute {
        /// Request body file; standard input when absent or `-`.
        file: Option<PathBuf>,
    },
    /// Print the OpenAPI document (as committed in openapi/openapi.json).
    Openapi,
}

#[derive(Clone, Debug, clap::Args)]
pub struct ServeSettings {
    /// Address to listen on.
    #[arg(
        long,
        env = "TVI_LISTEN",
        default_value = "127.0.0.1:8080",
        global = true
    )]
    pub listen: SocketAddr,
    /// Worker threads for the CPU work of requests [default: the number of cores].
    #[arg(long, env = "TVI_WORKERS", global = true,
          value_parser = parse_worker_count)]
    pub workers: Option<usize>,
    /// Requests that may wait for a worker before further ones are refused with 503.
    #[arg(long, env = "TVI_QUEUE_CAPACITY", default_value_t = 64, global = true,
          value_parser = parse_queue_capacity)]
    pub queue_capacity: usize,
    /// Longest time a request may take before it is answered 503 (problem+json, Retry-After).
    #[arg(long, env = "TVI_REQUEST_TIMEOUT_SECONDS", default_value_t = 30.0, global = true,
          value_parser = parse_positive_seconds)]
    pub request_timeout_seconds: f64,
    /// Maximum number of vehicles in one POST /tvi; more are refused with 422.
    #[arg(long, env = "TVI_MAX_VEHICLES", default_value_t = DEFAULT_MAX_VEHICLES, global = true)]
    pub max_vehicles: usize,
    /// Maximum number of measurements over all vehicles of one POST /tvi; more are refused with 422.
    #[arg(long, env = "TVI_MAX_MEASUREMENTS", default_value_t = DEFAULT_MAX_MEASUREMENTS, global = true)]
    pub max_measurements: usize,
    /// After SIGTERM/SIGINT, longest wait for requests in flight before exiting anyway.
    #[arg(long, env = "TVI_SHUTDOWN_GRACE_SECONDS", default_value_t = 30.0, global = true,
          value_parser = parse_positive_seconds)]
    pub shutdown_grace_seconds: f64,
    /// Comma-separated API keys. With keys (here or in --api-keys-file), every endpoint but
    /// /healthz, /readyz, /docs, /openapi.json and /problems needs `Authorization: Bearer <key>`.
    #[arg(long, env = "TVI_API_KEYS", hide_env_values = true, global = true)]
    pub api_keys: Option<String>,
    /// File of API keys, one per line (`#` starts a comment).
    #[arg(long, env = "TVI_API_KEYS_FILE", global = true)]
    pub api_keys_file: Option<PathBuf>,
    /// Comma-separated origins allowed to call the API from browsers (CORS); off when absent.
    #[arg(long, env = "TVI_CORS_ALLOW_ORIGINS", global = true)]
    pub cors_allow_origins: Option<String>,
    /// Maximum request body size in bytes; larger bodies are refused with 413.
    #[arg(long, env = "TVI_MAX_BODY_BYTES", default_value_t = DEFAULT_MAX_BODY_BYTES, global = true)]
    pub max_body_bytes: usize,
}

impl ServeSettings {
    /// The API keys from the list and the file.
    pub fn api_keys(&self) -> std::io::Result<ApiKeys> {
        load_keys(self.api_keys.as_deref(), self.api_keys_file.as_deref())
    }

    /// CORS for the configured origins; `None` (no CORS headers) without any.
    pub fn cors_layer(&self) -> Option<CorsLayer> {
        let origins: Vec<HeaderValue> = self
            .cors_allow_origins
            .as_deref()?
            .split(',')
            .filter_map(|o| HeaderValue::from_str(o.trim()).ok())
            .collect();
        (!origins.is_empty()).then(|| {
            CorsLayer::new()
                .allow_origin(origins)
                .allow_methods([Method::GET, Method::POST])
                .allow_headers([
                    header::CONTENT_TYPE,
                    header::AUTHORIZATION,
                    HeaderName::from_static("x-request-id"),
                ])
                .expose_headers([HeaderName::from_static("x-request-id"), header::RETRY_AFTER])
        })
    }

    pub fn limits(&self) -> RequestLimits {
        RequestLimits {
            max_vehicles: self.max_vehicles,
            max_measurements: self.max_measurements,
        }
    }

    pub fn worker_count(&self) -> usize {
        self.workers
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
            .max(1)
    }
}

impl Default for ServeSettings {
    fn default() -> Self {
        Self {
            listen: "127.0.0.1:0".parse().expect("valid address"),
            workers: None,
            queue_capacity: 64,
            request_timeout_seconds: 30.0,
            max_vehicles: DEFAULT_MAX_VEHICLES,
            max_measurements: DEFAULT_MAX_MEASUREMENTS,
            shutdown_grace_seconds: 30.0,
            api_keys: None,
            api_keys_file: None,
            cors_allow_origins: None,
            max_body_bytes: DEFAULT_MAX_BODY_BYTES,
        }
    }
}

fn parse_positive_seconds(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(seconds) if seconds.is_finite() && seconds > 0.0 && seconds <= 86_400.0 => Ok(seconds),
        _ => Err(format!("{text} is not a number of seconds in (0, 86400]")),
    }
}

fn parse_count(text: &str, range: std::ops::RangeInclusive<usize>) -> Result<usize, String> {
    match text.parse::<usize>() {
        Ok(n) if range.contains(&n) => Ok(n),
        _ => Err(format!(
            "{text} is not a whole number from {} to {}",
            range.start(),
            range.end()
        )),
    }
}

fn parse_worker_count(text: &str) -> Result<usize, String> {
    parse_count(text, 1..=4096)
}

fn parse_queue_capacity(text: &str) -> Result<usize, String> {
    parse_count(text, 0..=1_000_000)
}
