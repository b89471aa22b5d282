//! A bounded cache of track–ground model results: identical requests (the same parameters, with
//! defaults filled in) are computed once. Least recently used entries go first. A request that
//! arrives while an identical one is being computed waits for that result instead of computing
//! it again.
//!
//! Behind the memory, an optional persistent store ([`crate::machinery::model_store`]): a memory miss looks
//! there before computing (inside the shared computation, so identical requests read it once),
//! and a computed result is written there too. A store hit counts as cached.

use std::collections::HashMap;
use std::fmt;
use std::num::NonZeroUsize;
use std::sync::{Arc, Mutex, MutexGuard, OnceLock};

use lru::LruCache;

use crate::domain::ground_identification::Identification;
use crate::domain::profile::{SiteModel, WeightingProfile};
use crate::domain::track_ground::{Prediction, RailReceptanceTable};
use crate::machinery::model_store::codec::Persist;
use crate::machinery::model_store::{Kind, ModelStore, StoreTier, profile_codec};

pub use crate::machinery::model_store::codec::SiteLineTransferMobilities;

/// Default number of entries of each kind.
pub(crate) const DEFAULT_MODEL_CACHE_ENTRIES: usize = 128;

/// Most rail receptance tables kept, whatever the setting: one is 1.2 MB at five frequencies per
/// band (3.8 MB at sixteen), and few sites are in use at once.
const RAIL_RECEPTANCE_ENTRIES: NonZeroUsize = NonZeroUsize::new(16).expect("non-zero");

/// The result of a computation in flight; `None` when it failed (waiters then compute their own).
type InFlight<V> = Arc<OnceLock<Option<Arc<V>>>>;

/// One kind of result: the LRU of finished ones and the computations in flight.
struct Shelf<V> {
    done: Mutex<LruCache<String, Arc<V>>>,
    in_flight: Mutex<HashMap<String, InFlight<V>>>,
}

/// Locks, ignoring poisoning: a panic in another request cannot leave these maps in a state
/// that matters (at worst an entry is missing and is computed again).
fn lock<T>(mutex: &Mutex<T>) -> MutexGuard<'_, T> {
    mutex
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

impl<V> Shelf<V> {
    /// The finished value for `key`, if there is one.
    fn get(&self, key: &str) -> Option<Arc<V>> {
        lock(&self.done).get(key).cloned()
    }

    /// Keeps `value` for `key` (a value read from the store).
    fn put(&self, key: String, value: Arc<V>) {
        lock(&self.done).put(key, value);
    }

    fn new(capacity: NonZeroUsize) -> Self {
        Self {
            done: Mutex::new(LruCache::new(capacity)),
            in_flight: Mutex::new(HashMap::new()),
        }
    }

    /// The cached or shared value for `key` (with whether it was computed by someone else), or
    /// the result of `compute`.
    fn get_or_compute<E>(
        &self,
        key: String,
        compute: impl FnOnce() -> Result<V, E>,
    ) -> Result<(Arc<V>, bool), E> {
        if let Some(hit) = lock(&self.done).get(&key).cloned() {
            return Ok((hit, true));
        }
        let slot = match lock(&self.in_flight).entry(key.clone()) {
            std::collections::hash_map::Entry::Occupied(computing) => {
                // Another request computes it: this one waits, and that work goes on if this
                // one gives up (what its timeout says).
                if let Some(progress) = crate::domain::progress::current() {
                    progress.waits_for_shared();
                }
                computing.get().clone()
            }
            std::collections::hash_map::Entry::Vacant(free) => {
                free.insert_entry(InFlight::default()).get().clone()
            }
        };
        let mut compute = Some(compute);
        let mut own_error = None;
        let shared = slot.get_or_init(|| {
            let compute = compute.take().expect("get_or_init runs one closure once");
            match compute() {
                Ok(value) => Some(Arc::new(value)),
                Err(error) => {
                    own_error = Some(error);
                    None
                }
            }
        });
        let computed_here = compute.is_none();
        if computed_here {
            // Publish, then retire the in-flight slot (in this order, so that no arrival in
            // between misses both).
            if let Some(value) = shared {
                lock(&self.done).put(key.clone(), value.clone());
            }
            lock(&self.in_flight).remove(&key);
        }
        match (shared, compute) {
            (Some(value), _) => Ok((value.clone(), !computed_here)),
            // The computation this request waited for failed (its deadline passed): try alone.
            (None, Some(compute)) => compute().map(|value| (Arc::new(value), false)),
            (None, None) => Err(own_error.expect("a failed computation of ours left its error")),
        }
    }
}

pub struct ModelCache {
    enabled: bool,
    /// The persistent tier, when there is one.
    store: Option<StoreTier>,
    predictions: Shelf<Prediction>,
    site_profiles: Shelf<WeightingProfile>,
    rail_receptances: Shelf<RailReceptanceTable>,
    line_transfer_mobilities: Shelf<SiteLineTransferMobilities>,
    ground_identifications: Shelf<Identification>,
}

impl fmt::Debug for ModelCache {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ModelCache")
            .field("enabled", &self.enabled)
            .field("store", &self.store)
            .finish_non_exhaustive()
    }
}

impl ModelCache {
    /// `entries` of each kind in memory only; 0 turns caching (and the sharing of
    /// computations) off.
    pub fn new(entries: usize) -> Self {
        Self::with_store(entries, None)
    }

    /// `entries` of each kind in memory, in front of `store` (unused when `entries` is 0:
    /// caching is off).
    pub(crate) fn with_store(entries: usize, store: Option<Arc<dyn ModelStore>>) -> Self {
        let capacity = NonZeroUsize::new(entries).unwrap_or(NonZeroUsize::MIN);
        ModelCache {
            enabled: entries > 0,
            store: store.filter(|_| entries > 0).map(StoreTier::new),
            predictions: Shelf::new(capacity),
            site_profiles: Shelf::new(capacity),
            rail_receptances: Shelf::new(capacity.min(RAIL_RECEPTANCE_ENTRIES)),
            line_transfer_mobilities: Shelf::new(capacity),
            ground_identifications: Shelf::new(capacity),
        }
    }

    /// The persistent tier, if there is one.
    pub fn store(&self) -> Option<&StoreTier> {
        self.store.as_ref()
    }

    /// Whether `key` is in memory or (by a look at the store, not a read) stored.
    fn has<V: Persist>(&self, shelf: &Shelf<V>, key: &str) -> bool {
        self.enabled
            && (shelf.get(key).is_some()
                || self
                    .store
                    .as_ref()
                    .is_some_and(|s| s.contains(V::KIND, key)))
    }

    /// `shelf`'s value for `key`, else the store's, else computed (and then stored), with
    /// whether it was cached (in memory or the store) or shared with an identical request.
    fn tiered<V: Persist, E>(
        &self,
        shelf: &Shelf<V>,
        key: String,
        compute: impl FnOnce() -> Result<V, E>,
    ) -> Result<(Arc<V>, bool), E> {
        self.tiered_with(shelf, V::KIND, key, V::decode, V::encode, compute)
    }

    /// As [`ModelCache::tiered`] with the value's encoding given.
    fn tiered_with<V, E>(
        &self,
        shelf: &Shelf<V>,
        kind: Kind,
        key: String,
        decode: impl Fn(&[u8]) -> Option<V>,
        encode: impl FnOnce(&V) -> Vec<u8>,
        compute: impl FnOnce() -> Result<V, E>,
    ) -> Result<(Arc<V>, bool), E> {
        let Some(store) = &self.store else {
            return shelf.get_or_compute(key, compute);
        };
        let mut from_store = false;
        let stored_key = key.clone();
        // Inside the shared computation: identical requests wait for one read or computation.
        let found = shelf.get_or_compute(key, || {
            let (value, stored) =
                store.load_or_compute(kind, &stored_key, decode, encode, compute)?;
            from_store = stored;
            Ok(value)
        });
        found.map(|(value, shared)| (value, shared || from_store))
    }

    /// Whether the answer for `key` is cached.
    pub(crate) fn has_prediction(&self, key: &str) -> bool {
        self.has(&self.predictions, key)
    }

    /// The answer for `key` and whether it came from the cache or from an identical request.
    pub fn prediction<E>(
        &self,
        key: String,
        compute: impl FnOnce() -> Result<Prediction, E>,
    ) -> Result<(Arc<Prediction>, bool), E> {
        if !self.enabled {
            return Ok((Arc::new(compute()?), false));
        }
        self.tiered(&self.predictions, key, compute)
    }

    /// Whether a site profile is cached: in memory or (by a look, not a read) in the store.
    pub(crate) fn has_site_profile(&self, key: &str) -> bool {
        self.enabled
            && (self.site_profiles.get(key).is_some()
                || self
                    .store
                    .as_ref()
                    .is_some_and(|s| s.contains(Kind::SiteProfile, key)))
    }

    /// The profile of `site` (with the rest of its parameters in `key`), cached or computed.
    pub fn site_profile<E>(
        &self,
        key: String,
        site: &SiteModel,
        compute: impl FnOnce() -> Result<WeightingProfile, E>,
    ) -> Result<Arc<WeightingProfile>, E> {
        if !self.enabled {
            return compute().map(Arc::new);
        }
        let decode = |bytes: &[u8]| profile_codec::decode_profile(bytes, site);
        self.tiered_with(
            &self.site_profiles,
            Kind::SiteProfile,
            key,
            decode,
            profile_codec::encode_profile,
            compute,
        )
        .map(|(profile, _)| profile)
    }
}

impl ModelCache {
    /// A site's rail receptance table if one is cached (in memory, else read from the store),
    /// without computing it.
    pub(crate) fn cached_rail_receptance(&self, key: &str) -> Option<Arc<RailReceptanceTable>> {
        if !self.enabled {
            return None;
        }
        if let Some(table) = self.rail_receptances.get(key) {
            return Some(table);
        }
        // A look first: a table that is not stored is a miss of the computation that follows,
        // not counted twice.
        let store = self
            .store
            .as_ref()
            .filter(|store| store.contains(Kind::RailReceptance, key))?;
        let table = Arc::new(store.load::<RailReceptanceTable>(key)?);
        self.rail_receptances.put(key.to_string(), table.clone());
        Some(table)
    }

    /// Whether a site's rail receptance table is cached: in memory or (by a look, not a read)
    /// in the store.
    pub(crate) fn has_rail_receptance(&self, key: &str) -> bool {
        self.has(&self.rail_receptances, key)
    }

    /// A site's rail receptance table (per site, whatever vehicle runs on it), and whether it
    /// came from the cache or from an identical request.
    pub fn rail_receptance<E>(
        &self,
        key: String,
        compute: impl FnOnce() -> Result<RailReceptanceTable, E>,
    ) -> Result<(Arc<RailReceptanceTable>, bool), E> {
        if !self.enabled {
            return Ok((Arc::new(compute()?), false));
        }
        self.tiered(&self.rail_receptances, key, compute)
    }
}

impl ModelCache {
    /// Whether a site's TM_L at a set of distances is cached.
    pub(crate) fn has_line_transfer_mobilities(&self, key: &str) -> bool {
        self.has(&self.line_transfer_mobilities, key)
    }

    /// A site's TM_L at a set of distances (`POST /levels`), and whether it came from the cache
    /// or from an identical request.
    pub fn line_transfer_mobilities<E>(
        &self,
        key: String,
        compute: impl FnOnce() -> Result<SiteLineTransferMobilities, E>,
    ) -> Result<(Arc<SiteLineTransferMobilities>, bool), E> {
        if !self.enabled {
            return Ok((Arc::new(compute()?), false));
        }
        self.tiered(&self.line_transfer_mobilities, key, compute)
    }
}

impl ModelCache {
    /// Whether a site's ground identification is cached.
    pub(crate) fn has_ground_identification(&self, key: &str) -> bool {
        self.has(&self.ground_identifications, key)
    }

    /// A site's ground identified from its measured TM_L (`POST /ground/identify`, sites of
    /// `POST /tvi`), and whether it came from the cache or from an identical request.
    pub fn ground_identification<E>(
        &self,
        key: String,
        compute: impl FnOnce() -> Result<Identification, E>,
    ) -> Result<(Arc<Identification>, bool), E> {
        if !self.enabled {
            return Ok((Arc::new(compute()?), false));
        }
        self.tiered(&self.ground_identifications, key, compute)
    }
}

impl Default for ModelCache {
    fn default() -> Self {
        Self::new(DEFAULT_MODEL_CACHE_ENTRIES)
    }
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::time::Duration;

    use super::*;

    fn shelf() -> Shelf<u32> {
        Shelf::new(NonZeroUsize::new(2).unwrap())
    }

    #[test]
    fn identical_keys_compute_once_and_the_least_recent_entry_goes_first() {
        let shelf = shelf();
        let computed = AtomicUsize::new(0);
        for key in ["a", "b", "a", "c", "b"] {
            let _ = shelf.get_or_compute(key.into(), || {
                computed.fetch_add(1, Ordering::SeqCst);
                Ok::<_, ()>(1)
            });
        }
        // a, b computed; a a hit; c evicts b (a was used more recently); b computed again.
        assert_eq!(computed.load(Ordering::SeqCst), 4);
    }

    #[test]
    fn a_concurrent_identical_request_waits_for_the_first_instead_of_computing() {
        let shelf = shelf();
        let computed = AtomicUsize::new(0);
        let results: Vec<(Arc<u32>, bool)> = std::thread::scope(|scope| {
            let handles: Vec<_> = (0..4)
                .map(|_| {
                    scope.spawn(|| {
                        shelf
                            .get_or_compute("k".into(), || {
                                computed.fetch_add(1, Ordering::SeqCst);
                                std::thread::sleep(Duration::from_millis(200));
                                Ok::<_, ()>(7)
                            })
                            .unwrap()
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        assert_eq!(computed.load(Ordering::SeqCst), 1);
        assert!(results.iter().all(|(v, _)| **v == 7));
        assert_eq!(results.iter().filter(|(_, shared)| !shared).count(), 1);
    }

    #[test]
    fn a_failed_computation_is_not_cached() {
        let shelf = shelf();
        assert_eq!(
            shelf.get_or_compute("k".into(), || Err::<u32, _>("late")),
            Err("late")
        );
        assert_eq!(
            shelf.get_or_compute("k".into(), || Ok::<_, &str>(3)),
            Ok((Arc::new(3), false))
        );
    }

    fn answer() -> Prediction {
        Prediction {
            band_levels: vec![(
                crate::domain::bands::Band::from_frequency(10.0).unwrap(),
                vec![-140.0],
            )],
            responses: Vec::new(),
            computation_time: Duration::from_millis(1),
        }
    }

    /// A store whose every operation fails, as a full disk or a read-only directory would.
    #[derive(Debug)]
    struct BrokenStore;

    impl ModelStore for BrokenStore {
        fn get(
            &self,
            _: Kind,
            _: &str,
        ) -> Result<Option<Vec<u8>>, crate::machinery::model_store::StoreError> {
            Err(crate::machinery::model_store::StoreError::Corrupt {
                path: "/broken".into(),
                reason: "broken".into(),
            })
        }
        fn contains(&self, _: Kind, _: &str) -> bool {
            true
        }
        fn put(
            &self,
            _: Kind,
            _: &str,
            _: &[u8],
        ) -> Result<(), crate::machinery::model_store::StoreError> {
            Err(crate::machinery::model_store::StoreError::Io {
                operation: "write",
                path: "/broken".into(),
                source: std::io::Error::other("disk full"),
            })
        }
        fn remove(&self, _: Kind, _: &str) {}
        fn bytes(&self) -> u64 {
            0
        }
    }

    // A failing store never fails a request: the answer is computed, the failures counted.
    #[test]
    fn a_failing_store_falls_back_to_computing() {
        let cache = ModelCache::with_store(4, Some(Arc::new(BrokenStore)));
        let (computed, hit) = cache
            .prediction("a".into(), || Ok::<_, ()>(answer()))
            .unwrap();
        assert!(!hit);
        assert_eq!(*computed, answer());
        let counters = cache.store().unwrap().counters();
        let kind = crate::machinery::model_store::tier::KindLabels { kind: "prediction" };
        assert_eq!(
            counters.errors.get_or_create(&kind).get(),
            2,
            "a read and a write"
        );
        assert_eq!(counters.misses.get_or_create(&kind).get(), 1);
    }

    // A second cache on the same directory (a restarted service) answers from the store, as
    // cached, without computing.
    #[test]
    fn a_store_hit_counts_as_cached() {
        let dir =
            std::env::temp_dir().join(format!("tvi-cache-unit-{}", uuid::Uuid::new_v4().simple()));
        let open = || {
            let store = crate::machinery::model_store::DirectoryStore::open(&dir, 1 << 20).unwrap();
            ModelCache::with_store(4, Some(Arc::new(store)))
        };
        let first = open();
        assert!(!first.has_prediction("a"));
        let (_, hit) = first
            .prediction("a".into(), || Ok::<_, ()>(answer()))
            .unwrap();
        assert!(!hit);
        let restarted = open();
        assert!(restarted.has_prediction("a"));
        let (read, hit) = restarted
            .prediction("a".into(), || Err::<Prediction, _>("computed again"))
            .unwrap();
        assert!(hit);
        assert_eq!(*read, answer());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn zero_entries_turn_the_cache_off() {
        for (entries, expected_computations) in [(0, 2), (1, 1)] {
            let cache = ModelCache::new(entries);
            let mut computed = 0;
            for _ in 0..2 {
                let _ = cache.prediction("a".into(), || {
                    computed += 1;
                    Ok::<_, ()>(answer())
                });
            }
            assert_eq!(computed, expected_computations, "{entries} entries");
        }
    }
}
