//! The store as the model cache's second tier: typed loads and saves, counted for `/metrics`,
//! and failures turned into misses with a warning now and then (never a failed request).

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use prometheus_client::encoding::EncodeLabelSet;
use prometheus_client::metrics::counter::Counter;
use prometheus_client::metrics::family::Family;
use prometheus_client::metrics::gauge::Gauge;
use prometheus_client::registry::Registry;

use super::codec::Persist;
use super::{Kind, ModelStore};

/// At most one warning about the store in this long (a full disk would otherwise log at
/// every request); the warning says how many failures it stands for.
const WARNING_INTERVAL: Duration = Duration::from_secs(60);

#[derive(Clone, Debug, Hash, PartialEq, Eq, EncodeLabelSet)]
pub struct KindLabels {
    /// `prediction`, `site_profile`, `rail_receptance` or `line_transfer_mobilities`.
    pub kind: &'static str,
}

/// The store's counters; clones share them (the registries of several apps may show one store).
#[derive(Clone, Debug, Default)]
pub struct StoreCounters {
    pub hits: Family<KindLabels, Counter>,
    pub misses: Family<KindLabels, Counter>,
    pub writes: Family<KindLabels, Counter>,
    pub errors: Family<KindLabels, Counter>,
    pub bytes: Gauge,
}

impl StoreCounters {
    /// Registers the counters as `tvi_model_store_*`.
    pub fn register(&self, registry: &mut Registry) {
        registry.register(
            "model_store_hits",
            "Model results read from the persistent store, by kind",
            self.hits.clone(),
        );
        registry.register(
            "model_store_misses",
            "Model results looked for in the persistent store and not found (or unusable), by kind",
            self.misses.clone(),
        );
        registry.register(
            "model_store_writes",
            "Model results written to the persistent store, by kind",
            self.writes.clone(),
        );
        registry.register(
            "model_store_errors",
            "Failures of the persistent store (input/output, unusable entries removed), by kind",
            self.errors.clone(),
        );
        registry.register(
            "model_store_bytes",
            "Bytes held by the persistent store, as last counted",
            self.bytes.clone(),
        );
    }
}

fn labels(kind: Kind) -> KindLabels {
    KindLabels { kind: kind.name() }
}

/// Failures since the last warning, and when that was.
#[derive(Debug, Default)]
struct Warnings {
    last: Option<Instant>,
    unreported: u64,
}

#[derive(Debug)]
pub struct StoreTier {
    store: Arc<dyn ModelStore>,
    counters: StoreCounters,
    warnings: Mutex<Warnings>,
}

impl StoreTier {
    pub fn new(store: Arc<dyn ModelStore>) -> Self {
        let counters = StoreCounters::default();
        counters.bytes.set(store.bytes() as i64);
        Self {
            store,
            counters,
            warnings: Mutex::default(),
        }
    }

    pub fn counters(&self) -> &StoreCounters {
        &self.counters
    }

    /// Whether `key` is probably stored (no read).
    pub fn contains(&self, kind: Kind, key: &str) -> bool {
        self.store.contains(kind, key)
    }

    /// The stored value for `key`, `None` (a miss) when absent or unusable.
    pub fn load<V: Persist>(&self, key: &str) -> Option<V> {
        self.load_with(V::KIND, key, V::decode)
    }

    /// Keeps `value` for `key`; a failure is counted and warned about, nothing more.
    pub fn save<V: Persist>(&self, key: &str, value: &V) {
        self.save_bytes(V::KIND, key, &value.encode());
    }

    /// As [`StoreTier::load`] with a decoding of its own (one that needs more than the bytes).
    pub fn load_with<V>(
        &self,
        kind: Kind,
        key: &str,
        decode: impl FnOnce(&[u8]) -> Option<V>,
    ) -> Option<V> {
        let value = match self.store.get(kind, key) {
            Ok(Some(bytes)) => {
                let value = decode(&bytes);
                if value.is_none() {
                    self.store.remove(kind, key);
                    self.failed(kind, &"a stored payload does not decode; removed");
                }
                value
            }
            Ok(None) => None,
            Err(error) => {
                self.failed(kind, &error);
                None
            }
        };
        let counter = if value.is_some() {
            &self.counters.hits
        } else {
            &self.counters.misses
        };
        counter.get_or_create(&labels(kind)).inc();
        value
    }

    /// Keeps `bytes` for `key`; a failure is counted and warned about, nothing more.
    pub fn save_bytes(&self, kind: Kind, key: &str, bytes: &[u8]) {
        match self.store.put(kind, key, bytes) {
            Ok(()) => {
                self.counters.writes.get_or_create(&labels(kind)).inc();
            }
            Err(error) => self.failed(kind, &error),
        }
        self.counters.bytes.set(self.store.bytes() as i64);
    }

    fn failed(&self, kind: Kind, error: &dyn std::fmt::Display) {
        self.counters.errors.get_or_create(&labels(kind)).inc();
        let mut warnings = self
            .warnings
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        warnings.unreported += 1;
        if warnings
            .last
            .is_none_or(|t| t.elapsed() >= WARNING_INTERVAL)
        {
            tracing::warn!(
                kind = kind.name(),
                %error,
                failures = warnings.unreported,
                "the persistent model store failed; computing instead (further failures \
                 are counted in tvi_model_store_errors, warned about once a minute)"
            );
            warnings.last = Some(Instant::now());
            warnings.unreported = 0;
        }
    }
}
