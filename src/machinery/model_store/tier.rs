//! The store as the model cache's second tier: typed loads and saves, counted for `/metrics`,
//! and failures turned into misses with a warning now and then (never a failed request).

use std::sync::{Arc, Mutex, mpsc};
use std::time::{Duration, Instant};

use prometheus_client::encoding::EncodeLabelSet;
use prometheus_client::metrics::counter::Counter;
use prometheus_client::metrics::family::Family;
use prometheus_client::metrics::gauge::Gauge;
use prometheus_client::registry::Registry;

use super::codec::Persist;
use super::{Kind, ModelStore};

/// A claim's lease: how long a replica that died while computing holds the others up. The
/// holder renews it every third of it while it computes.
const CLAIM_LEASE: Duration = Duration::from_secs(6);
/// First and longest pause between two looks at a value another replica computes.
const FIRST_POLL: Duration = Duration::from_millis(20);
const LONGEST_POLL: Duration = Duration::from_millis(250);
/// Longest wait for another replica's computation (a job's default time limit): beyond it, this
/// one computes too.
const LONGEST_SHARED_WAIT: Duration = Duration::from_secs(600);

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
    /// Computations this process claimed in a shared store (and ran).
    pub computations: Family<KindLabels, Counter>,
    /// Times this process waited for another's claimed computation instead of computing.
    pub shared_waits: Family<KindLabels, Counter>,
}

impl StoreCounters {
    /// Registers the counters as `tvi_model_store_*`.
    pub(crate) fn register(&self, registry: &mut Registry) {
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
        registry.register(
            "model_store_computations",
            "Model results computed by this process after a miss in the store, by kind",
            self.computations.clone(),
        );
        registry.register(
            "model_store_shared_waits",
            "Model results this process waited for while another replica computed them, by kind",
            self.shared_waits.clone(),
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

    pub(crate) fn counters(&self) -> &StoreCounters {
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
    pub(crate) fn load_with<V>(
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
    pub(crate) fn save_bytes(&self, kind: Kind, key: &str, bytes: &[u8]) {
        match self.store.put(kind, key, bytes) {
            Ok(()) => {
                self.counters.writes.get_or_create(&labels(kind)).inc();
            }
            Err(error) => self.failed(kind, &error),
        }
        self.counters.bytes.set(self.store.bytes() as i64);
    }

    /// The stored value for `key`, else computed: by this process, or — when the store is
    /// shared and another replica has claimed the computation — by that replica, whose stored
    /// value this one waits for (computing after all if the claim lapses, the store fails or
    /// the wait is cancelled). With whether the value came from the store.
    pub(crate) fn load_or_compute<V, E>(
        &self,
        kind: Kind,
        key: &str,
        decode: impl Fn(&[u8]) -> Option<V>,
        encode: impl FnOnce(&V) -> Vec<u8>,
        compute: impl FnOnce() -> Result<V, E>,
    ) -> Result<(V, bool), E> {
        if let Some(value) = self.load_with(kind, key, &decode) {
            return Ok((value, true));
        }
        let started = Instant::now();
        let mut poll = FIRST_POLL;
        let mut waited = false;
        loop {
            let claimed = match self.store.claim(kind, key, CLAIM_LEASE) {
                Ok(claimed) => claimed,
                Err(error) => {
                    self.failed(kind, &error);
                    true
                }
            };
            let cancelled = crate::domain::progress::current().is_some_and(|p| p.is_cancelled());
            if claimed || cancelled || started.elapsed() > LONGEST_SHARED_WAIT {
                // The holder may have stored it and let go between our look and our claim.
                if claimed
                    && waited
                    && let Some(value) = self.read_quietly(kind, key, &decode)
                {
                    self.store.release_claim(kind, key);
                    self.counters.hits.get_or_create(&labels(kind)).inc();
                    return Ok((value, true));
                }
                let computed = self.compute_claimed(kind, key, claimed, compute);
                if let Ok(value) = &computed {
                    self.save_bytes(kind, key, &encode(value));
                }
                if claimed {
                    // After the value is stored: a waiter that then claims finds it.
                    self.store.release_claim(kind, key);
                }
                return computed.map(|value| (value, false));
            }
            if !waited {
                waited = true;
                self.counters
                    .shared_waits
                    .get_or_create(&labels(kind))
                    .inc();
                if let Some(progress) = crate::domain::progress::current() {
                    progress.waits_for_shared();
                }
            }
            std::thread::sleep(poll);
            poll = (poll * 2).min(LONGEST_POLL);
            if let Some(value) = self.read_quietly(kind, key, &decode) {
                self.counters.hits.get_or_create(&labels(kind)).inc();
                return Ok((value, true));
            }
        }
    }

    /// `compute`, renewing this process's claim while it runs.
    fn compute_claimed<V, E>(
        &self,
        kind: Kind,
        key: &str,
        claimed: bool,
        compute: impl FnOnce() -> Result<V, E>,
    ) -> Result<V, E> {
        self.counters
            .computations
            .get_or_create(&labels(kind))
            .inc();
        if !(claimed && self.store.makes_claims()) {
            return compute();
        }
        let (done, finished) = mpsc::channel::<()>();
        std::thread::scope(|scope| {
            scope.spawn(move || {
                while let Err(mpsc::RecvTimeoutError::Timeout) =
                    finished.recv_timeout(CLAIM_LEASE / 3)
                {
                    self.store.renew_claim(kind, key, CLAIM_LEASE);
                }
            });
            let result = compute();
            drop(done);
            result
        })
    }

    /// The stored value for `key` without counting a miss (a look while waiting).
    fn read_quietly<V>(
        &self,
        kind: Kind,
        key: &str,
        decode: impl Fn(&[u8]) -> Option<V>,
    ) -> Option<V> {
        match self.store.get(kind, key) {
            Ok(Some(bytes)) => decode(&bytes),
            Ok(None) => None,
            Err(error) => {
                self.failed(kind, &error);
                None
            }
        }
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

#[cfg(test)]
mod tests {
    use std::collections::HashMap;
    use std::sync::atomic::{AtomicUsize, Ordering};

    use super::*;
    use crate::machinery::model_store::StoreError;

    /// A store shared by "replicas" in one process: values and claims in memory, a claim held
    /// by whoever set it until released or expired.
    #[derive(Debug, Default)]
    struct ClaimingStore {
        values: Mutex<HashMap<String, Vec<u8>>>,
        claims: Mutex<HashMap<String, Instant>>,
    }

    impl ModelStore for ClaimingStore {
        fn get(&self, _: Kind, key: &str) -> Result<Option<Vec<u8>>, StoreError> {
            Ok(self.values.lock().unwrap().get(key).cloned())
        }
        fn contains(&self, _: Kind, key: &str) -> bool {
            self.values.lock().unwrap().contains_key(key)
        }
        fn put(&self, _: Kind, key: &str, bytes: &[u8]) -> Result<(), StoreError> {
            self.values
                .lock()
                .unwrap()
                .insert(key.to_string(), bytes.to_vec());
            Ok(())
        }
        fn remove(&self, _: Kind, key: &str) {
            self.values.lock().unwrap().remove(key);
        }
        fn bytes(&self) -> u64 {
            0
        }
        fn claim(&self, _: Kind, key: &str, lease: Duration) -> Result<bool, StoreError> {
            let mut claims = self.claims.lock().unwrap();
            let free = claims.get(key).is_none_or(|ends| *ends <= Instant::now());
            if free {
                claims.insert(key.to_string(), Instant::now() + lease);
            }
            Ok(free)
        }
        fn renew_claim(&self, _: Kind, key: &str, lease: Duration) {
            self.claims
                .lock()
                .unwrap()
                .insert(key.to_string(), Instant::now() + lease);
        }
        fn release_claim(&self, _: Kind, key: &str) {
            self.claims.lock().unwrap().remove(key);
        }
        fn makes_claims(&self) -> bool {
            true
        }
    }

    fn decode(bytes: &[u8]) -> Option<u32> {
        Some(u32::from_le_bytes(bytes.try_into().ok()?))
    }

    fn encode(value: &u32) -> Vec<u8> {
        value.to_le_bytes().to_vec()
    }

    // Two tiers on one shared store (two replicas) asked for one key at once: one computes, the
    // other waits for its claim and reads its value.
    #[test]
    fn replicas_asked_for_one_key_at_once_compute_it_once() {
        let store: Arc<dyn ModelStore> = Arc::new(ClaimingStore::default());
        let replicas = [StoreTier::new(store.clone()), StoreTier::new(store)];
        let computed = AtomicUsize::new(0);
        let answers: Vec<(u32, bool)> = std::thread::scope(|scope| {
            let handles: Vec<_> = replicas
                .iter()
                .map(|tier| {
                    scope.spawn(|| {
                        tier.load_or_compute(Kind::Prediction, "site", decode, encode, || {
                            computed.fetch_add(1, Ordering::SeqCst);
                            std::thread::sleep(Duration::from_millis(150));
                            Ok::<_, ()>(42)
                        })
                        .unwrap()
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        assert_eq!(computed.load(Ordering::SeqCst), 1);
        assert!(answers.iter().all(|(value, _)| *value == 42));
        assert_eq!(answers.iter().filter(|(_, stored)| *stored).count(), 1);
        let waits: u64 = replicas
            .iter()
            .map(|tier| {
                tier.counters()
                    .shared_waits
                    .get_or_create(&labels(Kind::Prediction))
                    .get()
            })
            .sum();
        assert_eq!(waits, 1);
    }

    // A claim whose holder died (never renewed, never released) holds the others up only until
    // its lease ends; one whose holder failed (released without a value) not at all.
    #[test]
    fn a_lapsed_or_released_claim_lets_the_next_replica_compute() {
        let store = Arc::new(ClaimingStore::default());
        let tier = StoreTier::new(store.clone());
        store
            .claim(Kind::Prediction, "dead", Duration::from_millis(200))
            .unwrap();
        let started = Instant::now();
        let (value, stored) = tier
            .load_or_compute(Kind::Prediction, "dead", decode, encode, || Ok::<_, ()>(7))
            .unwrap();
        assert_eq!((value, stored), (7, false));
        assert!(started.elapsed() >= Duration::from_millis(200));
        assert!(store.claims.lock().unwrap().is_empty(), "released");
        assert_eq!(
            store.get(Kind::Prediction, "dead").unwrap(),
            Some(encode(&7))
        );

        // A failed computation stores nothing and lets go of its claim.
        assert_eq!(
            tier.load_or_compute(Kind::Prediction, "late", decode, encode, || Err::<u32, _>(
                "late"
            )),
            Err("late")
        );
        assert!(store.claims.lock().unwrap().is_empty());
        assert!(!store.contains(Kind::Prediction, "late"));
    }
}
