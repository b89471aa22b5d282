//! The server's settings (`tvi-service serve`): one flag and one variable for each.

use std::net::SocketAddr;
use std::path::PathBuf;

use tower_http::cors::CorsLayer;

use super::limits::BatchLimits;
use super::parsers::{
    parse_connection_count, parse_job_count, parse_positive_seconds, parse_queue_capacity,
    parse_store_mib, parse_ttl_hours, parse_upload_mib, parse_worker_count,
};
use super::{cors, invalid};
use crate::api::http::auth::{ApiKeys, load_keys};
use crate::api::http::limits::{DEFAULT_BODY_READ_TIMEOUT_SECONDS, RequestLimits};
use crate::machinery::jobs::{
    DEFAULT_JOB_RETENTION_SECONDS, DEFAULT_JOB_TIME_LIMIT_SECONDS, DEFAULT_MAX_JOBS,
    DEFAULT_MAX_JOBS_PER_KEY, JobSettings,
};
use crate::machinery::model_cache::DEFAULT_MODEL_CACHE_ENTRIES;

/// Default maximum body size: room for 10,000 vehicles with one measurement each over 26 bands.
pub const DEFAULT_MAX_BODY_BYTES: usize = 32 * 1024 * 1024;

/// Default for [`ServeSettings::cache_ttl_hours`]: a week.
pub const DEFAULT_CACHE_TTL_HOURS: f64 = 168.0;

/// Default request-body buffer, MiB: 32 bodies at the default 32 MiB limit.
pub const DEFAULT_UPLOAD_BUFFER_MIB: usize = 1024;

/// The server's settings: its address and workers, its timeouts, limits and keys, its caches and
/// jobs.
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

impl ServeSettings {
    /// How the model store's entries are sealed: keyed by the contents of --cache-key-file,
    /// else unkeyed; an unreadable or too short key file is an error.
    pub(crate) fn cache_seal(&self) -> std::io::Result<crate::machinery::model_store::entry::Seal> {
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
    pub(crate) fn cors_layer(&self) -> std::io::Result<Option<CorsLayer>> {
        cors::cors_layer(self.cors_allow_origins.as_deref())
    }

    pub(crate) fn job_settings(&self) -> JobSettings {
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
    pub(crate) fn connection_limits(&self) -> crate::machinery::server::ConnectionLimits {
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
    pub(crate) fn persistent_cache_dir(&self) -> Option<PathBuf> {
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
