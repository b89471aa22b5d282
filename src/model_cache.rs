//! A bounded cache of track–ground model results: identical requests (the same parameters, with
//! defaults filled in) are computed once. Least recently used entries go first.

use std::fmt;
use std::num::NonZeroUsize;
use std::sync::{Arc, Mutex};

use lru::LruCache;

use crate::api::dto::predict::PredictResponse;
use crate::domain::profile::WeightingProfile;

/// Default number of entries of each kind.
pub const DEFAULT_MODEL_CACHE_ENTRIES: usize = 128;

pub struct ModelCache {
    enabled: bool,
    predictions: Mutex<LruCache<String, Arc<PredictResponse>>>,
    site_profiles: Mutex<LruCache<String, Arc<WeightingProfile>>>,
}

impl fmt::Debug for ModelCache {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ModelCache").finish_non_exhaustive()
    }
}

fn lookup<V>(cache: &Mutex<LruCache<String, Arc<V>>>, key: &str) -> Option<Arc<V>> {
    // A panic while holding the lock cannot leave an LRU list half-updated in a way that matters
    // here; keep serving.
    let mut guard = cache
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    guard.get(key).cloned()
}

fn store<V>(cache: &Mutex<LruCache<String, Arc<V>>>, key: String, value: Arc<V>) {
    let mut guard = cache
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    guard.put(key, value);
}

impl ModelCache {
    /// `entries` of each kind; 0 turns caching off.
    pub fn new(entries: usize) -> Self {
        let capacity = NonZeroUsize::new(entries).unwrap_or(NonZeroUsize::MIN);
        ModelCache {
            enabled: entries > 0,
            predictions: Mutex::new(LruCache::new(capacity)),
            site_profiles: Mutex::new(LruCache::new(capacity)),
        }
    }

    /// The cached answer for `key`, else `compute`'s, which is stored. Concurrent misses of the
    /// same key may both compute (the cache does not hold its lock while computing).
    pub fn prediction<E>(
        &self,
        key: String,
        compute: impl FnOnce() -> Result<PredictResponse, E>,
    ) -> Result<(Arc<PredictResponse>, bool), E> {
        if !self.enabled {
            return Ok((Arc::new(compute()?), false));
        }
        if let Some(hit) = lookup(&self.predictions, &key) {
            return Ok((hit, true));
        }
        let value = Arc::new(compute()?);
        store(&self.predictions, key, value.clone());
        Ok((value, false))
    }

    pub fn site_profile<E>(
        &self,
        key: String,
        compute: impl FnOnce() -> Result<WeightingProfile, E>,
    ) -> Result<Arc<WeightingProfile>, E> {
        if !self.enabled {
            return compute().map(Arc::new);
        }
        if let Some(hit) = lookup(&self.site_profiles, &key) {
            return Ok(hit);
        }
        let value = Arc::new(compute()?);
        store(&self.site_profiles, key, value.clone());
        Ok(value)
    }
}

impl Default for ModelCache {
    fn default() -> Self {
        Self::new(DEFAULT_MODEL_CACHE_ENTRIES)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn answer(ms: f64) -> PredictResponse {
        serde_json::from_value(serde_json::json!({
            "transfer_mobilities": [], "converged": true, "computation_time_ms": ms,
            "cached": false, "model_version": 1,
            "parameters_used": {"track": {"type": "none"}, "ground": {}, "distances_m": [16],
                "bands_hz": [], "band_averaging": "centre", "coupling": "average"}
        }))
        .unwrap()
    }

    #[test]
    fn identical_keys_compute_once_and_the_oldest_entry_goes_first() {
        let cache = ModelCache::new(2);
        let mut computed = 0;
        for key in ["a", "b", "a", "c", "b"] {
            let _ = cache.prediction(key.into(), || {
                computed += 1;
                Ok::<_, ()>(answer(1.0))
            });
        }
        // a, b computed; a hit; c evicts b (a was used more recently); b again computed.
        assert_eq!(computed, 4);
    }

    #[test]
    fn zero_entries_turn_the_cache_off() {
        let cache = ModelCache::new(0);
        let (_, hit1) = cache
            .prediction("a".into(), || Ok::<_, ()>(answer(1.0)))
            .unwrap();
        let (_, hit2) = cache
            .prediction("a".into(), || Ok::<_, ()>(answer(1.0)))
            .unwrap();
        assert!(!hit1 && !hit2);
    }
}
