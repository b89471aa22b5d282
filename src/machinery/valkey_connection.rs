//! Connections to the Valkey (or Redis) server that several replicas share (`--cache-url`): the
//! model store ([`crate::machinery::model_store::ValkeyStore`]) and the shared jobs ([`crate::machinery::jobs::valkey_records`])
//! both run their commands through [`Valkey::run`].
//!
//! The server going away never fails a request: a command that cannot reach it fails at once
//! (after a connect timeout the first time), the server is then left alone for a back-off that
//! doubles up to a few seconds, so that requests do not each wait for a connect, and the first
//! command after the back-off reconnects. Each transition is logged once (down, and reachable
//! again) and shown in `/metrics` (`tvi_valkey_up`, `tvi_valkey_failures`,
//! `tvi_valkey_reconnects`).

use std::fmt;
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, Instant};

use prometheus_client::metrics::counter::Counter;
use prometheus_client::metrics::gauge::Gauge;
use prometheus_client::registry::Registry;

/// Longest wait for a connection to be made: loopback or a cluster network answers in
/// milliseconds, an absent server is refused at once; a silent one costs this once per back-off.
const CONNECT_TIMEOUT: Duration = Duration::from_millis(500);
/// Longest wait for a command's answer: the largest value (a rail receptance table at sixteen
/// frequencies per band, 3.8 MB) moves in milliseconds.
const COMMAND_TIMEOUT: Duration = Duration::from_secs(2);
/// First and longest pause after a failure before the server is tried again.
const FIRST_BACK_OFF: Duration = Duration::from_millis(250);
const LONGEST_BACK_OFF: Duration = Duration::from_secs(4);
/// Idle connections kept for reuse: one per worker thread is plenty.
const IDLE_CONNECTIONS: usize = 16;

/// Why a command did not run.
#[derive(Debug, thiserror::Error)]
pub enum ValkeyError {
    /// The server failed recently and is left alone until the back-off ends.
    #[error("the shared cache {address} is unreachable (since {down_for_s:.1} s)")]
    Unavailable { address: String, down_for_s: f64 },
    #[error("the shared cache {address}: {source}")]
    Command {
        address: String,
        source: redis::RedisError,
    },
    /// A value larger than the server can keep without evicting much else: not sent.
    #[error(
        "a value of {bytes} bytes is larger than the shared cache {address} keeps (a \
         {VALUE_SHARE_OF_MAXMEMORY}th of its maxmemory, {limit} bytes)"
    )]
    TooLarge {
        address: String,
        bytes: usize,
        limit: u64,
    },
}

/// The largest value sent is this fraction of the server's `maxmemory`: one value never evicts
/// more than that share of everything else (other jobs' records included), and a value that
/// cannot fit is refused once here, not re-sent at every heartbeat.
pub(crate) const VALUE_SHARE_OF_MAXMEMORY: u64 = 16;

/// How long the server's `maxmemory` is reused before it is asked again.
const MAXMEMORY_REFRESH: Duration = Duration::from_secs(30);

/// `tvi_valkey_*` in `/metrics`; clones share them.
#[derive(Clone, Debug, Default)]
pub(crate) struct ValkeyCounters {
    pub up: Gauge,
    pub failures: Counter,
    pub reconnects: Counter,
    pub refused_values: Counter,
}

impl ValkeyCounters {
    pub(crate) fn register(&self, registry: &mut Registry) {
        registry.register(
            "valkey_up",
            "Whether the shared cache (--cache-url) answered its last command: 1 or 0",
            self.up.clone(),
        );
        registry.register(
            "valkey_failures",
            "Commands to the shared cache that failed (each was answered by computing or by this replica alone)",
            self.failures.clone(),
        );
        registry.register(
            "valkey_reconnects",
            "Times the shared cache answered again after a failure",
            self.reconnects.clone(),
        );
        registry.register(
            "valkey_refused_values",
            "Values not sent to the shared cache: larger than a sixteenth of its maxmemory (or refused by it for memory); each is refused once",
            self.refused_values.clone(),
        );
    }
}

/// Whether the server is taken to be down, since when and until when it is left alone.
#[derive(Debug, Default)]
struct Health {
    down_since: Option<Instant>,
    retry_at: Option<Instant>,
    back_off: Duration,
}

pub struct Valkey {
    client: redis::Client,
    /// host:port/db, for logs (never the password).
    address: String,
    idle: Mutex<Vec<redis::Connection>>,
    health: Mutex<Health>,
    counters: ValkeyCounters,
    /// The server's `maxmemory` (0: none), and when it was read.
    maxmemory: Mutex<Option<(Instant, u64)>>,
}

impl fmt::Debug for Valkey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Valkey")
            .field("address", &self.address)
            .finish_non_exhaustive()
    }
}

fn lock<T>(mutex: &Mutex<T>) -> MutexGuard<'_, T> {
    mutex
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

impl Valkey {
    /// The server at `url` (`redis://[user:password@]host[:port][/db]`, `rediss://` with TLS
    /// is not built in). Nothing is connected yet: a server that is down at start is a miss at
    /// first use, not a failed start.
    pub fn open(url: &str) -> Result<Self, String> {
        let client = redis::Client::open(url).map_err(|error| {
            format!("--cache-url is not a redis:// URL ({error}); e.g. redis://valkey:6379/0")
        })?;
        let info = client.get_connection_info();
        let address = format!("{}/{}", info.addr(), info.redis_settings().db());
        Ok(Self {
            client,
            address,
            idle: Mutex::new(Vec::new()),
            health: Mutex::new(Health::default()),
            counters: ValkeyCounters::default(),
            maxmemory: Mutex::new(None),
        })
    }

    pub fn address(&self) -> &str {
        &self.address
    }

    pub(crate) fn counters(&self) -> &ValkeyCounters {
        &self.counters
    }

    /// Runs `command` on a pooled connection (made if none is idle). A failed command drops its
    /// connection; a failure that concerns the connection (refused, dropped, timed out) also
    /// starts a back-off. A pooled connection that was found closed is tried once more on a
    /// fresh one (the server may have restarted since it was last used) — never after a
    /// timeout, when the command may have run: scripts and `SET NX` must not run twice.
    pub fn run<T>(
        &self,
        command: impl Fn(&mut redis::Connection) -> redis::RedisResult<T>,
    ) -> Result<T, ValkeyError> {
        if let Some(down_for) = self.backing_off() {
            return Err(ValkeyError::Unavailable {
                address: self.address.clone(),
                down_for_s: down_for.as_secs_f64(),
            });
        }
        let pooled = lock(&self.idle).pop();
        let mut result = match pooled {
            Some(mut connection) => command(&mut connection).map(|value| (value, connection)),
            None => Err(redis::RedisError::from(std::io::Error::from(
                std::io::ErrorKind::NotConnected,
            ))),
        };
        if result
            .as_ref()
            .is_err_and(|error| is_connection_failure(error) && !error.is_timeout())
        {
            result = self.connect().and_then(|mut connection| {
                command(&mut connection).map(|value| (value, connection))
            });
        }
        match result {
            Ok((value, connection)) => {
                let mut idle = lock(&self.idle);
                if idle.len() < IDLE_CONNECTIONS {
                    idle.push(connection);
                }
                drop(idle);
                self.succeeded();
                Ok(value)
            }
            Err(source) => {
                self.counters.failures.inc();
                if is_connection_failure(&source) {
                    self.failed(&source);
                }
                Err(ValkeyError::Command {
                    address: self.address.clone(),
                    source,
                })
            }
        }
    }

    /// The largest value this server keeps ([`VALUE_SHARE_OF_MAXMEMORY`] of its `maxmemory`,
    /// from `INFO memory`, refreshed now and then); `None` without a `maxmemory` or when the
    /// server does not say.
    pub(crate) fn max_value_bytes(&self) -> Option<u64> {
        let mut held = lock(&self.maxmemory);
        let maxmemory = match *held {
            Some((read, value)) if read.elapsed() < MAXMEMORY_REFRESH => value,
            _ => {
                // A server that does not say (INFO refused, unreachable) is taken to have no
                // limit until the next refresh, so that every value does not ask it again.
                let info: Option<String> = self
                    .run(|connection| redis::cmd("INFO").arg("memory").query(connection))
                    .ok();
                let value = info
                    .as_deref()
                    .and_then(|info| {
                        info.lines()
                            .find_map(|line| line.strip_prefix("maxmemory:"))
                            .and_then(|value| value.trim().parse().ok())
                    })
                    .unwrap_or(0);
                *held = Some((Instant::now(), value));
                value
            }
        };
        (maxmemory > 0).then_some(maxmemory / VALUE_SHARE_OF_MAXMEMORY)
    }

    /// `Ok` when a value of `bytes` may be sent; a refusal is counted.
    pub(crate) fn check_value_size(&self, bytes: usize) -> Result<(), ValkeyError> {
        match self.max_value_bytes() {
            Some(limit) if bytes as u64 > limit => {
                self.counters.refused_values.inc();
                Err(ValkeyError::TooLarge {
                    address: self.address.clone(),
                    bytes,
                    limit,
                })
            }
            _ => Ok(()),
        }
    }

    /// Counts a value the server refused for memory (`OOM command not allowed…`).
    pub(crate) fn note_refused_for_memory(&self, error: &ValkeyError) -> bool {
        let oom = matches!(error, ValkeyError::Command { source, .. }
            if source.code() == Some("OOM"));
        if oom {
            self.counters.refused_values.inc();
        }
        oom
    }

    fn connect(&self) -> redis::RedisResult<redis::Connection> {
        let connection = self.client.get_connection_with_timeout(CONNECT_TIMEOUT)?;
        connection.set_read_timeout(Some(COMMAND_TIMEOUT))?;
        connection.set_write_timeout(Some(COMMAND_TIMEOUT))?;
        Ok(connection)
    }

    /// How long the server has been down, while it is left alone.
    fn backing_off(&self) -> Option<Duration> {
        let health = lock(&self.health);
        let retry_at = health.retry_at?;
        (Instant::now() < retry_at)
            .then(|| health.down_since.map_or(Duration::ZERO, |t| t.elapsed()))
    }

    fn succeeded(&self) {
        let mut health = lock(&self.health);
        if let Some(since) = health.down_since.take() {
            tracing::info!(address = %self.address, down_s = since.elapsed().as_secs_f64(),
                "the shared cache answers again");
            self.counters.reconnects.inc();
        }
        health.retry_at = None;
        health.back_off = Duration::ZERO;
        self.counters.up.set(1);
    }

    fn failed(&self, error: &redis::RedisError) {
        // The other pooled connections went with the server.
        lock(&self.idle).clear();
        let mut health = lock(&self.health);
        if health.down_since.is_none() {
            tracing::warn!(address = %self.address, %error,
                "the shared cache is unreachable: computing locally and keeping jobs on this \
                 replica until it answers again");
            health.down_since = Some(Instant::now());
        }
        health.back_off = (health.back_off * 2).clamp(FIRST_BACK_OFF, LONGEST_BACK_OFF);
        health.retry_at = Some(Instant::now() + health.back_off);
        self.counters.up.set(0);
    }
}

/// A duration as the whole milliseconds of `PX` and `PEXPIRE` (at least 1: 0 is refused).
pub(crate) fn millis(duration: Duration) -> u64 {
    u64::try_from(duration.as_millis())
        .unwrap_or(u64::MAX)
        .max(1)
}

impl ValkeyError {
    /// Whether the server could not be reached (rather than refusing one command or value).
    pub(crate) fn is_unreachable(&self) -> bool {
        match self {
            ValkeyError::Unavailable { .. } => true,
            ValkeyError::Command { source, .. } => is_connection_failure(source),
            ValkeyError::TooLarge { .. } => false,
        }
    }
}

/// Whether an error means the connection (or the server) is gone, rather than an answer.
fn is_connection_failure(error: &redis::RedisError) -> bool {
    error.is_io_error()
        || error.is_connection_dropped()
        || error.is_connection_refusal()
        || error.is_timeout()
        || error.is_unrecoverable_error()
}
