//! Command line and environment: one flag and one variable for each setting.

use crate::machinery::model_cache::DEFAULT_MODEL_CACHE_ENTRIES;
use std::net::SocketAddr;
use std::path::PathBuf;

use axum::http::{HeaderName, HeaderValue, Method, header};
use clap::{Parser, Subcommand};
use tower_http::cors::{AllowOrigin, CorsLayer};

use crate::api::http::auth::{ApiKeys, load_keys};
use crate::machinery::jobs::{
    DEFAULT_JOB_RETENTION_SECONDS, DEFAULT_JOB_TIME_LIMIT_SECONDS, DEFAULT_MAX_JOBS,
    DEFAULT_MAX_JOBS_PER_KEY, JobSettings,
};

use crate::api::http::limits::{
    DEFAULT_BODY_READ_TIMEOUT_SECONDS, DEFAULT_MAX_LEVEL_DISTANCES, DEFAULT_MAX_LEVEL_SITUATIONS,
    DEFAULT_MAX_MEASUREMENTS, DEFAULT_MAX_VEHICLES, RequestLimits,
};

/// Default maximum body size: room for 10,000 vehicles with one measurement each over 26 bands.
pub const DEFAULT_MAX_BODY_BYTES: usize = 32 * 1024 * 1024;

#[derive(Debug, Parser)]
#[command(
    name = "tvi-service",
    version,
    about = "Track-independent vehicle indicator (TVI) service for railway ground-borne vibration and noise",
    // The server's flags belong to serving (`tvi-service [FLAGS]` or `tvi-service serve [FLAGS]`);
    // each other command takes only its own.
    args_conflicts_with_subcommands = true
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    #[command(flatten)]
    pub serve: ServeSettings,
}

/// How a command prints its JSON answer.
#[derive(Clone, Copy, Debug, Default, clap::Args)]
pub struct OutputArgs {
    /// Pretty-print the JSON (the default when standard output is a terminal).
    #[arg(long)]
    pub pretty: bool,
}

// Parsed once per process: the serve settings' size beside the other commands does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Serve the HTTP API (the default; the same flags are accepted without the command name).
    Serve(ServeSettings),
    /// Compute one POST /tvi request body from FILE (or standard input) and print the response.
    Compute {
        /// Request body file, JSON or CSV (`*.csv`); standard input when absent or `-`.
        file: Option<PathBuf>,
        #[command(flatten)]
        limits: ComputeLimits,
        #[command(flatten)]
        input: ComputeInput,
        #[command(flatten)]
        output: OutputArgs,
        /// Print the ranking as CSV (one row per vehicle), as `Accept: text/csv` answers.
        #[arg(long, conflicts_with = "pretty")]
        csv: bool,
    },
    /// Compute one POST /transfer-mobility/predict request body from FILE (or standard input)
    /// with the track–ground model and print the response.
    Predict {
        /// Request body file; standard input when absent or `-`.
        file: Option<PathBuf>,
        #[command(flatten)]
        output: OutputArgs,
    },
    /// Compute one POST /force-density/predict request body from FILE (or standard input) with
    /// the vehicle–track interaction model and print the response.
    ForceDensity {
        /// Request body file; standard input when absent or `-`.
        file: Option<PathBuf>,
        #[command(flatten)]
        output: OutputArgs,
    },
    /// Compute one POST /levels request body from FILE (or standard input): vibration and noise
    /// in buildings at the given situations, and print the response.
    Levels {
        /// Request body file; standard input when absent or `-`.
        file: Option<PathBuf>,
        #[command(flatten)]
        limits: LevelsLimits,
        #[command(flatten)]
        output: OutputArgs,
    },
    /// Print the OpenAPI document (as committed in openapi/openapi.json).
    Openapi,
    /// Ask a running service whether it is ready (`GET /readyz`): exit status 0 when it answers
    /// 200 within the timeout, 1 otherwise. For container health checks (the image has no curl).
    Healthcheck {
        /// Address of the service; an unspecified address (0.0.0.0) is asked on loopback.
        #[arg(long, env = "TVI_LISTEN", default_value = "127.0.0.1:8080")]
        listen: SocketAddr,
        /// Seconds to wait for the answer.
        #[arg(long, default_value_t = 2.0, value_parser = parse_positive_seconds)]
        timeout_seconds: f64,
    },
}

/// What the `compute` command reads besides its file.
#[derive(Clone, Debug, Default, clap::Args)]
pub struct ComputeInput {
    /// Read the body as CSV (`text/csv`), as a file named `*.csv` is read; for CSV on standard
    /// input.
    #[arg(long)]
    pub csv_body: bool,
    /// The options of POST /tvi's query string, e.g. `profile=nominal@1&outside_bands=ignore`
    /// (those of a CSV body, and `detail`).
    #[arg(long)]
    pub query: Option<String>,
}

/// The limits that apply to the `compute` command's request.
#[derive(Clone, Copy, Debug, clap::Args)]
pub struct ComputeLimits {
    /// Maximum number of vehicles in the request; more are refused as the server refuses them.
    #[arg(long, env = "TVI_MAX_VEHICLES", default_value_t = DEFAULT_MAX_VEHICLES)]
    pub max_vehicles: usize,
    /// Maximum number of measurements over all vehicles of the request; more are refused as
    /// the server refuses them.
    #[arg(long, env = "TVI_MAX_MEASUREMENTS", default_value_t = DEFAULT_MAX_MEASUREMENTS)]
    pub max_measurements: usize,
}

impl ComputeLimits {
    /// The limits of the request, without timeouts.
    pub fn without_timeouts(self) -> RequestLimits {
        RequestLimits {
            max_vehicles: self.max_vehicles,
            max_measurements: self.max_measurements,
            request_timeout: None,
            ..RequestLimits::default()
        }
    }
}

/// The limits that apply to the `levels` command's request.
#[derive(Clone, Copy, Debug, clap::Args)]
pub struct LevelsLimits {
    /// Maximum number of situations in the request; more are refused as the server refuses them.
    #[arg(long, env = "TVI_MAX_LEVEL_SITUATIONS", default_value_t = DEFAULT_MAX_LEVEL_SITUATIONS,
          value_parser = parse_level_count)]
    pub max_level_situations: usize,
    /// Maximum number of receiver distances of one situation; more are refused as the server
    /// refuses them.
    #[arg(long, env = "TVI_MAX_LEVEL_DISTANCES", default_value_t = DEFAULT_MAX_LEVEL_DISTANCES,
          value_parser = parse_level_count)]
    pub max_level_distances: usize,
}

impl LevelsLimits {
    /// The limits of the request, without timeouts.
    pub fn without_timeouts(self) -> RequestLimits {
        RequestLimits {
            max_level_situations: self.max_level_situations,
            max_level_distances: self.max_level_distances,
            request_timeout: None,
            ..RequestLimits::default()
        }
    }
}

/// The server's limits on the size of a request, of each endpoint that has them.
#[derive(Clone, Copy, Debug, clap::Args)]
pub struct BatchLimits {
    /// Maximum number of vehicles in one POST /tvi; more are refused with 422.
    #[arg(long, env = "TVI_MAX_VEHICLES", default_value_t = DEFAULT_MAX_VEHICLES)]
    pub max_vehicles: usize,
    /// Maximum number of measurements over all vehicles of one POST /tvi; more are refused with 422.
    #[arg(long, env = "TVI_MAX_MEASUREMENTS", default_value_t = DEFAULT_MAX_MEASUREMENTS)]
    pub max_measurements: usize,
    /// Maximum number of situations in one POST /levels; more are refused with 422.
    #[arg(long, env = "TVI_MAX_LEVEL_SITUATIONS", default_value_t = DEFAULT_MAX_LEVEL_SITUATIONS,
          value_parser = parse_level_count)]
    pub max_level_situations: usize,
    /// Maximum number of receiver distances of one situation of POST /levels; more are refused with 422.
    #[arg(long, env = "TVI_MAX_LEVEL_DISTANCES", default_value_t = DEFAULT_MAX_LEVEL_DISTANCES,
          value_parser = parse_level_count)]
    pub max_level_distances: usize,
}

impl Default for BatchLimits {
    fn default() -> Self {
        Self {
            max_vehicles: DEFAULT_MAX_VEHICLES,
            max_measurements: DEFAULT_MAX_MEASUREMENTS,
            max_level_situations: DEFAULT_MAX_LEVEL_SITUATIONS,
            max_level_distances: DEFAULT_MAX_LEVEL_DISTANCES,
        }
    }
}

impl BatchLimits {
    /// The limits of a request, before the server's timeouts are added.
    pub fn without_timeouts(self) -> RequestLimits {
        RequestLimits {
            max_vehicles: self.max_vehicles,
            max_measurements: self.max_measurements,
            max_level_situations: self.max_level_situations,
            max_level_distances: self.max_level_distances,
            request_timeout: None,
            ..RequestLimits::default()
        }
    }
}

#[derive(Clone, Debug, clap::Args)]
pub struct ServeSettings {
    /// Address to listen on.
    #[arg(long, env = "TVI_LISTEN", default_value = "127.0.0.1:8080")]
    pub listen: SocketAddr,
    /// Worker threads for the CPU work of requests [default: the number of cores].
    #[arg(long, env = "TVI_WORKERS",
          value_parser = parse_worker_count)]
    pub workers: Option<usize>,
    /// Requests that may wait for a worker before further ones are refused with 503.
    #[arg(long, env = "TVI_QUEUE_CAPACITY", default_value_t = 64,
          value_parser = parse_queue_capacity)]
    pub queue_capacity: usize,
    /// Longest time a request may take before it is answered 503 (problem+json, Retry-After).
    #[arg(long, env = "TVI_REQUEST_TIMEOUT_SECONDS", default_value_t = 30.0,
          value_parser = parse_positive_seconds)]
    pub request_timeout_seconds: f64,
    #[command(flatten)]
    pub batch: BatchLimits,
    /// Longest time to receive a request body after its headers; slower uploads are answered
    /// 408 (they hold no worker place meanwhile).
    #[arg(long, env = "TVI_BODY_READ_TIMEOUT_SECONDS", default_value_t = DEFAULT_BODY_READ_TIMEOUT_SECONDS,
          value_parser = parse_positive_seconds)]
    pub body_read_timeout_seconds: f64,
    /// Open connections at most; one more is answered 503 and closed [default: the
    /// file-descriptor limit less 64, between 16 and 4096].
    #[arg(long, env = "TVI_MAX_CONNECTIONS", value_parser = parse_connection_count)]
    pub max_connections: Option<usize>,
    /// Longest time for a request head (request line and headers) to arrive, from the connection's
    /// start or the first byte of a later request; slower connections are closed.
    #[arg(long, env = "TVI_HEADER_READ_TIMEOUT_SECONDS", default_value_t = 10.0,
          value_parser = parse_positive_seconds)]
    pub header_read_timeout_seconds: f64,
    /// Longest wait for the next request on an idle keep-alive connection before closing it
    /// (idle connections are closed at once while more than 3/4 of --max-connections are open).
    #[arg(long, env = "TVI_IDLE_TIMEOUT_SECONDS", default_value_t = 30.0,
          value_parser = parse_positive_seconds)]
    pub idle_timeout_seconds: f64,
    /// Longest a write of an answer may wait for a client that does not read it; then the
    /// connection is closed.
    #[arg(long, env = "TVI_WRITE_TIMEOUT_SECONDS", default_value_t = 10.0,
          value_parser = parse_positive_seconds)]
    pub write_timeout_seconds: f64,
    /// Bytes of request bodies being received at once, in MiB: each body holds room for the
    /// bytes that have arrived (a declared Content-Length reserves nothing before its bytes
    /// come); one whose next bytes do not fit is answered 503 at once.
    #[arg(long, env = "TVI_UPLOAD_BUFFER_MIB", default_value_t = DEFAULT_UPLOAD_BUFFER_MIB,
          value_parser = parse_upload_mib)]
    pub upload_buffer_mib: usize,
    /// Also serve HTTP/2 with prior knowledge (h2c; off: HTTP/1.1 only, an HTTP/2 preface closes
    /// the connection). Bounded: 16 streams a connection, streams in flight over all connections
    /// at most --max-connections (more are answered 503), a stream whose answer waits for the
    /// client's flow-control window longer than --write-timeout-seconds (1 s while shutting
    /// down) is reset. Not bounded: a client that opens its window a byte at a time keeps its
    /// stream, as a slow reader does on HTTP/1.1.
    #[arg(long, env = "TVI_HTTP2", default_value_t = false, action = clap::ArgAction::Set,
          num_args = 0..=1, default_missing_value = "true",
          value_parser = clap::builder::BoolishValueParser::new())]
    pub http2: bool,
    /// After SIGTERM/SIGINT, longest wait for requests in flight before exiting anyway.
    #[arg(long, env = "TVI_SHUTDOWN_GRACE_SECONDS", default_value_t = 30.0,
          value_parser = parse_positive_seconds)]
    pub shutdown_grace_seconds: f64,
    /// Comma-separated API keys. With keys (here or in --api-keys-file), every endpoint needs
    /// `Authorization: Bearer <key>` but these, which stay public: /healthz, /readyz,
    /// /openapi.json, /problems and /problems/{slug}, the Swagger UI under /docs, and the page
    /// at / with its script and style (/assets/page.js, /assets/page.css; the page's own API
    /// calls send the key its user types in). They serve no data of any caller.
    #[arg(long, env = "TVI_API_KEYS", hide_env_values = true)]
    pub api_keys: Option<String>,
    /// File of API keys, one per line (`#` starts a comment).
    #[arg(long, env = "TVI_API_KEYS_FILE")]
    pub api_keys_file: Option<PathBuf>,
    /// Comma-separated origins allowed to call the API from browsers (CORS); off when absent.
    #[arg(long, env = "TVI_CORS_ALLOW_ORIGINS")]
    pub cors_allow_origins: Option<String>,
    /// Maximum request body size in bytes; larger bodies are refused with 413.
    #[arg(long, env = "TVI_MAX_BODY_BYTES", default_value_t = DEFAULT_MAX_BODY_BYTES)]
    pub max_body_bytes: usize,
    /// Entries of the cache of track–ground model results (of predictions and of site profiles
    /// each); 0 turns it off.
    #[arg(long, env = "TVI_MODEL_CACHE_ENTRIES", default_value_t = DEFAULT_MODEL_CACHE_ENTRIES)]
    pub model_cache_entries: usize,
    /// Jobs held at once (`Prefer: respond-async`), unfinished and finished together: a new one
    /// makes room by dropping the finished job that ended first, and is refused with 503 when
    /// every held job is unfinished.
    #[arg(long, env = "TVI_MAX_JOBS", default_value_t = DEFAULT_MAX_JOBS,
          value_parser = parse_job_count)]
    pub max_jobs: usize,
    /// Unfinished jobs one API key may hold at once (the whole service when keys are off): a
    /// key's next job is refused with 503 `too-many-jobs`, so that one caller's backlog cannot
    /// take every job place. Capped at --max-jobs.
    #[arg(long, env = "TVI_MAX_JOBS_PER_KEY", default_value_t = DEFAULT_MAX_JOBS_PER_KEY,
          value_parser = parse_job_count)]
    pub max_jobs_per_key: usize,
    /// Bytes the jobs hold together, MiB: the bodies of unfinished jobs and the answers of
    /// finished ones. A job whose body does not fit is refused (503 `too-many-jobs`), an
    /// answer that does not fit is kept as a 507 problem (ask for it synchronously, where it is
    /// streamed).
    #[arg(long, env = "TVI_JOB_MEMORY_MIB", default_value_t = crate::machinery::jobs::DEFAULT_JOB_MEMORY_MIB,
          value_parser = parse_upload_mib)]
    pub job_memory_mib: usize,
    /// Longest time a job may take from its submission (its wait for a worker included); it
    /// takes the place of --request-timeout-seconds for the requests run as jobs.
    #[arg(long, env = "TVI_JOB_TIME_LIMIT_SECONDS", default_value_t = DEFAULT_JOB_TIME_LIMIT_SECONDS,
          value_parser = parse_positive_seconds)]
    pub job_time_limit_seconds: f64,
    /// How long a finished job and its answer are kept, then forgotten (GET answers 404).
    #[arg(long, env = "TVI_JOB_RETENTION_SECONDS", default_value_t = DEFAULT_JOB_RETENTION_SECONDS,
          value_parser = parse_positive_seconds)]
    pub job_retention_seconds: f64,
    /// Compute the nominal site's rail receptance in the background once ready, so that the first
    /// force-density prediction on it (and `model` vehicles of POST /tvi) need not wait seconds.
    #[arg(long, env = "TVI_WARM_VEHICLE_MODEL", default_value_t = true,
          action = clap::ArgAction::Set)]
    pub warm_vehicle_model: bool,
    /// Directory of the persistent cache of model results (rail receptance tables, predictions,
    /// TM_L sets), kept across restarts and shareable by several services: one subdirectory
    /// per model version, so a new version never answers an old number [default:
    /// $XDG_CACHE_HOME/tvi-service, else $HOME/.cache/tvi-service]. One that cannot be created
    /// is warned about, and results are kept in memory only.
    #[arg(long, env = "TVI_CACHE_DIR")]
    pub cache_dir: Option<PathBuf>,
    /// Keep model results in memory only: no persistent cache (whatever --cache-dir says).
    #[arg(long, env = "TVI_NO_PERSISTENT_CACHE", default_value_t = false, action = clap::ArgAction::Set,
          num_args = 0..=1, default_missing_value = "true",
          value_parser = clap::builder::BoolishValueParser::new())]
    pub no_persistent_cache: bool,
    /// Bound of the persistent cache directory, in MiB (all model versions in it together):
    /// above it, the least recently used results are removed, down to nine tenths of it.
    #[arg(long, env = "TVI_CACHE_DIR_MAX_MIB", default_value_t = crate::machinery::model_store::DEFAULT_STORE_MAX_MIB,
          value_parser = parse_store_mib)]
    pub cache_dir_max_mib: u64,
    /// A Valkey (or Redis) server shared by every replica, `redis://[user:password@]host[:port][/db]`:
    /// model results and jobs live there (in place of --cache-dir), so that a replica answers
    /// a site another computed, replicas asked for one new site at once compute it once, and any
    /// replica answers a job, also after the one running it went away. The server being down
    /// never fails a request: results are computed and jobs kept on their replica until it
    /// answers again (`tvi_valkey_up` in /metrics).
    #[arg(long, env = "TVI_CACHE_URL", hide_env_values = true)]
    pub cache_url: Option<String>,
    /// How long a model result stays in the shared cache (--cache-url), hours; the server's
    /// `maxmemory` with `allkeys-lru` bounds its size.
    #[arg(long, env = "TVI_CACHE_TTL_HOURS", default_value_t = DEFAULT_CACHE_TTL_HOURS,
          value_parser = parse_ttl_hours)]
    pub cache_ttl_hours: f64,
    /// A file holding a secret key (at least 16 bytes; a trailing newline is not part of it):
    /// model results in the cache directory or the shared server are sealed with an
    /// HMAC-SHA256 under it, so that an entry planted by whoever can write the store (without
    /// the key) is a miss and is recomputed, never served. Without it, entries carry an unkeyed
    /// SHA-256, which detects accidents only: the store is then trusted like the service's own
    /// files. Every replica sharing a store needs the same key.
    #[arg(long, env = "TVI_CACHE_KEY_FILE")]
    pub cache_key_file: Option<PathBuf>,
}

/// Default for [`ServeSettings::cache_ttl_hours`]: a week.
pub const DEFAULT_CACHE_TTL_HOURS: f64 = 168.0;

fn parse_ttl_hours(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(hours) if hours.is_finite() && hours > 0.0 && hours <= 24.0 * 366.0 => Ok(hours),
        _ => Err(format!("{text} is not a number of hours in (0, 8784]")),
    }
}

impl ServeSettings {
    /// How the model store's entries are sealed: keyed by the contents of --cache-key-file,
    /// else unkeyed; an unreadable or too short key file is an error.
    pub fn cache_seal(&self) -> std::io::Result<crate::machinery::model_store::entry::Seal> {
        let Some(path) = &self.cache_key_file else {
            return Ok(crate::machinery::model_store::entry::Seal::Unkeyed);
        };
        let bytes = std::fs::read(path)
            .map_err(|error| invalid(format!("--cache-key-file {}: {error}", path.display())))?;
        let key = bytes
            .strip_suffix(b"\n")
            .map(|key| key.strip_suffix(b"\r").unwrap_or(key))
            .unwrap_or(&bytes);
        crate::machinery::model_store::entry::Seal::keyed(key)
            .map_err(|reason| invalid(format!("--cache-key-file {}: {reason}", path.display())))
    }

    /// The API keys from the list and the file.
    pub fn api_keys(&self) -> std::io::Result<ApiKeys> {
        load_keys(self.api_keys.as_deref(), self.api_keys_file.as_deref())
    }

    /// CORS for the configured origins (`*` for any); `Ok(None)` (no CORS headers) without any,
    /// an error for an origin that is not a valid header value.
    pub fn cors_layer(&self) -> std::io::Result<Option<CorsLayer>> {
        let Some(list) = self.cors_allow_origins.as_deref() else {
            return Ok(None);
        };
        let origins: Vec<&str> = list
            .split(',')
            .map(str::trim)
            .filter(|o| !o.is_empty())
            .collect();
        if origins.is_empty() {
            return Ok(None);
        }
        let allow = if origins == ["*"] {
            AllowOrigin::any()
        } else {
            let values = origins
                .iter()
                .map(|o| {
                    if *o == "*" {
                        return Err(invalid(format!(
                            "CORS origin \"*\" cannot be combined with others: {list}"
                        )));
                    }
                    HeaderValue::from_str(o)
                        .map_err(|_| invalid(format!("{o} is not a valid CORS origin")))
                })
                .collect::<std::io::Result<Vec<_>>>()?;
            AllowOrigin::list(values)
        };
        Ok(Some(
            CorsLayer::new()
                .allow_origin(allow)
                .allow_methods([Method::GET, Method::POST, Method::DELETE])
                .allow_headers([
                    header::CONTENT_TYPE,
                    header::AUTHORIZATION,
                    HeaderName::from_static("x-request-id"),
                    HeaderName::from_static("prefer"),
                ])
                .expose_headers([
                    HeaderName::from_static("x-request-id"),
                    header::RETRY_AFTER,
                    header::LOCATION,
                    header::CONTENT_LOCATION,
                    HeaderName::from_static("preference-applied"),
                ]),
        ))
    }

    pub fn job_settings(&self) -> JobSettings {
        JobSettings {
            max_jobs: self.max_jobs,
            max_jobs_per_key: self.max_jobs_per_key.min(self.max_jobs),
            memory_bytes: self.job_memory_mib.saturating_mul(1 << 20),
            time_limit: std::time::Duration::from_secs_f64(self.job_time_limit_seconds),
            retention: std::time::Duration::from_secs_f64(self.job_retention_seconds),
        }
    }

    pub fn limits(&self) -> RequestLimits {
        RequestLimits {
            body_read_timeout: std::time::Duration::from_secs_f64(self.body_read_timeout_seconds),
            request_timeout: Some(std::time::Duration::from_secs_f64(
                self.request_timeout_seconds,
            )),
            ..self.batch.without_timeouts()
        }
    }

    /// The connection layer's limits, the connection cap from the file-descriptor limit unless set.
    pub fn connection_limits(&self) -> crate::machinery::server::ConnectionLimits {
        crate::machinery::server::ConnectionLimits {
            max_connections: self.max_connections.unwrap_or_else(default_max_connections),
            header_read_timeout: std::time::Duration::from_secs_f64(
                self.header_read_timeout_seconds,
            ),
            idle_timeout: std::time::Duration::from_secs_f64(self.idle_timeout_seconds),
            write_timeout: std::time::Duration::from_secs_f64(self.write_timeout_seconds),
            http2: self.http2,
        }
    }

    /// Where the persistent model cache is kept: `None` when it is turned off, or when no
    /// directory is given and the environment names no cache directory.
    pub fn persistent_cache_dir(&self) -> Option<PathBuf> {
        if self.no_persistent_cache {
            return None;
        }
        self.cache_dir
            .clone()
            .or_else(crate::machinery::model_store::default_store_dir)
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
            batch: BatchLimits::default(),
            shutdown_grace_seconds: 30.0,
            max_connections: None,
            header_read_timeout_seconds: 10.0,
            idle_timeout_seconds: 30.0,
            write_timeout_seconds: 10.0,
            http2: false,
            upload_buffer_mib: DEFAULT_UPLOAD_BUFFER_MIB,
            body_read_timeout_seconds: DEFAULT_BODY_READ_TIMEOUT_SECONDS,
            api_keys: None,
            api_keys_file: None,
            cors_allow_origins: None,
            max_body_bytes: DEFAULT_MAX_BODY_BYTES,
            model_cache_entries: DEFAULT_MODEL_CACHE_ENTRIES,
            max_jobs: DEFAULT_MAX_JOBS,
            max_jobs_per_key: DEFAULT_MAX_JOBS_PER_KEY,
            job_memory_mib: crate::machinery::jobs::DEFAULT_JOB_MEMORY_MIB,
            job_time_limit_seconds: DEFAULT_JOB_TIME_LIMIT_SECONDS,
            job_retention_seconds: DEFAULT_JOB_RETENTION_SECONDS,
            warm_vehicle_model: true,
            // Off for an embedded or test server: only `serve` (the command line) keeps model
            // results on disk by default, so that tests never touch the user's cache.
            cache_dir: None,
            no_persistent_cache: true,
            cache_dir_max_mib: crate::machinery::model_store::DEFAULT_STORE_MAX_MIB,
            cache_url: None,
            cache_ttl_hours: DEFAULT_CACHE_TTL_HOURS,
            cache_key_file: None,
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

fn parse_job_count(text: &str) -> Result<usize, String> {
    parse_count(text, 1..=10_000)
}

fn parse_level_count(text: &str) -> Result<usize, String> {
    parse_count(text, 1..=1000)
}

/// Default request-body buffer, MiB: 32 bodies at the default 32 MiB limit.
pub const DEFAULT_UPLOAD_BUFFER_MIB: usize = 1024;

fn parse_upload_mib(text: &str) -> Result<usize, String> {
    parse_count(text, 1..=1_048_576)
}

fn parse_store_mib(text: &str) -> Result<u64, String> {
    parse_count(text, 1..=16 * 1_048_576).map(|mib| mib as u64)
}

fn parse_connection_count(text: &str) -> Result<usize, String> {
    parse_count(text, 1..=1_000_000)
}

/// The file-descriptor limit less 64 (the listener, logs, worker threads' files), kept within
/// 16–4096; 1024 where the limit cannot be read.
fn default_max_connections() -> usize {
    #[cfg(unix)]
    {
        let mut limit = libc::rlimit {
            rlim_cur: 0,
            rlim_max: 0,
        };
        // SAFETY: getrlimit writes one rlimit through a valid pointer.
        if unsafe { libc::getrlimit(libc::RLIMIT_NOFILE, &mut limit) } == 0 {
            let soft = usize::try_from(limit.rlim_cur).unwrap_or(usize::MAX);
            return soft.saturating_sub(64).clamp(16, 4096);
        }
    }
    1024
}

fn parse_queue_capacity(text: &str) -> Result<usize, String> {
    parse_count(text, 0..=1_000_000)
}

fn invalid(message: String) -> std::io::Error {
    std::io::Error::new(std::io::ErrorKind::InvalidInput, message)
}
