//! The store in a Valkey (or Redis) server shared by replicas (`--cache-url`).
//!
//! Keys are `tvi:<namespace>:<entry name>` ([`super::model_namespace`], [`entry::file_name`]):
//! a new model version never reads an old one's values, which expire by their time to live. The
//! values are the same self-checking entries as the directory's ([`super::entry`]), so a value
//! written by another version of the format, a truncated one or another key under the same name
//! reads as a miss. Size is bounded by the server (`maxmemory` with `allkeys-lru`, as
//! `deploy/` configures it), time by the TTL of every value.
//!
//! Claims are `SET <key>:claim <token> NX PX <lease>`: one replica computes, the others wait for
//! its value; the holder renews while it computes, and a holder that dies lets its claim expire.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use super::{Kind, ModelStore, StoreError, entry, model_namespace};
use crate::machinery::valkey_connection::{Valkey, millis};

/// How long the server's memory figure is reused before it is asked again.
const BYTES_REFRESH: Duration = Duration::from_secs(10);

/// Renews a claim if it is still this process's (a claim that expired and was taken by another
/// is left alone).
const RENEW: &str = r#"
if redis.call('GET', KEYS[1]) == ARGV[1] then
  return redis.call('PEXPIRE', KEYS[1], ARGV[2])
end
return 0
"#;

/// Ends a claim if it is still this process's.
const RELEASE: &str = r#"
if redis.call('GET', KEYS[1]) == ARGV[1] then
  return redis.call('DEL', KEYS[1])
end
return 0
"#;

#[derive(Debug)]
pub struct ValkeyStore {
    valkey: Arc<Valkey>,
    /// `tvi:<namespace>:`.
    prefix: String,
    time_to_live: Duration,
    /// This process's claims: a random token, so that one replica never renews or ends
    /// another's.
    token: String,
    renew: redis::Script,
    release: redis::Script,
    /// The server's `used_memory`, and when it was read.
    bytes: Mutex<Option<(Instant, u64)>>,
    /// How values are sealed (keyed: `--cache-key-file`; whoever can write the server can
    /// plant values under an unkeyed seal).
    seal: entry::Seal,
}

impl ValkeyStore {
    /// The store of the current model version on `valkey`, values kept `time_to_live`.
    pub fn new(valkey: Arc<Valkey>, time_to_live: Duration) -> Self {
        Self::with_namespace(valkey, &model_namespace(), time_to_live)
    }

    /// As [`ValkeyStore::new`] for another model version (tests of versioning).
    pub(crate) fn with_namespace(
        valkey: Arc<Valkey>,
        namespace: &str,
        time_to_live: Duration,
    ) -> Self {
        Self {
            valkey,
            prefix: format!("tvi:{namespace}:"),
            time_to_live,
            token: uuid::Uuid::new_v4().simple().to_string(),
            renew: redis::Script::new(RENEW),
            release: redis::Script::new(RELEASE),
            bytes: Mutex::new(None),
            seal: entry::Seal::Unkeyed,
        }
    }

    /// This store with its values sealed by `seal`.
    pub(crate) fn sealed_with(mut self, seal: entry::Seal) -> Self {
        self.seal = seal;
        self
    }

    fn value_key(&self, kind: Kind, key: &str) -> String {
        format!("{}{}", self.prefix, entry::file_name(kind, key))
    }

    fn claim_key(&self, kind: Kind, key: &str) -> String {
        format!("{}:claim", self.value_key(kind, key))
    }
}

impl ModelStore for ValkeyStore {
    fn get(&self, kind: Kind, key: &str) -> Result<Option<Vec<u8>>, StoreError> {
        let name = self.value_key(kind, key);
        let stored: Option<Vec<u8>> = self
            .valkey
            .run(|connection| redis::cmd("GET").arg(&name).query(connection))?;
        let Some(bytes) = stored else {
            return Ok(None);
        };
        match entry::payload_range(&bytes, kind, key, &self.seal) {
            Ok(range) => Ok(Some(bytes[range].to_vec())),
            // Sealed by a replica with another key (or none), as during a rolling change of
            // --cache-key-file: a miss, not to be deleted under that replica.
            Err(entry::EntryError::OtherSeal(_)) => Ok(None),
            Err(reason) => {
                self.remove(kind, key);
                Err(StoreError::Corrupt {
                    path: name.into(),
                    reason: reason.to_string(),
                })
            }
        }
    }

    fn contains(&self, kind: Kind, key: &str) -> bool {
        let name = self.value_key(kind, key);
        self.valkey
            .run(|connection| redis::cmd("EXISTS").arg(&name).query::<u64>(connection))
            .is_ok_and(|count| count > 0)
    }

    fn put(&self, kind: Kind, key: &str, bytes: &[u8]) -> Result<(), StoreError> {
        let name = self.value_key(kind, key);
        let value = entry::encode(kind, key, bytes, &self.seal);
        // A value the server cannot keep without evicting much else is not sent at all.
        self.valkey.check_value_size(value.len())?;
        self.valkey
            .run(|connection| {
                redis::cmd("SET")
                    .arg(&name)
                    .arg(&value)
                    .arg("PX")
                    .arg(millis(self.time_to_live))
                    .query::<()>(connection)
            })
            .inspect_err(|error| {
                self.valkey.note_refused_for_memory(error);
            })?;
        Ok(())
    }

    fn remove(&self, kind: Kind, key: &str) {
        let name = self.value_key(kind, key);
        let _ = self
            .valkey
            .run(|connection| redis::cmd("DEL").arg(&name).query::<u64>(connection));
    }

    fn bytes(&self) -> u64 {
        let mut bytes = self.bytes.lock().unwrap_or_else(|p| p.into_inner());
        if let Some((read, value)) = *bytes
            && read.elapsed() < BYTES_REFRESH
        {
            return value;
        }
        let info: Option<String> = self
            .valkey
            .run(|connection| redis::cmd("INFO").arg("memory").query(connection))
            .ok();
        let used = info
            .as_deref()
            .and_then(|info| {
                info.lines()
                    .find_map(|line| line.strip_prefix("used_memory:"))
                    .and_then(|value| value.trim().parse().ok())
            })
            .unwrap_or(0);
        *bytes = Some((Instant::now(), used));
        used
    }

    fn claim(&self, kind: Kind, key: &str, lease: Duration) -> Result<bool, StoreError> {
        let name = self.claim_key(kind, key);
        let set: Option<String> = self.valkey.run(|connection| {
            redis::cmd("SET")
                .arg(&name)
                .arg(&self.token)
                .arg("NX")
                .arg("PX")
                .arg(millis(lease))
                .query(connection)
        })?;
        Ok(set.is_some())
    }

    fn renew_claim(&self, kind: Kind, key: &str, lease: Duration) {
        let name = self.claim_key(kind, key);
        let _ = self.valkey.run(|connection| {
            self.renew
                .key(&name)
                .arg(&self.token)
                .arg(millis(lease))
                .invoke::<u64>(connection)
        });
    }

    fn release_claim(&self, kind: Kind, key: &str) {
        let name = self.claim_key(kind, key);
        let _ = self.valkey.run(|connection| {
            self.release
                .key(&name)
                .arg(&self.token)
                .invoke::<u64>(connection)
        });
    }

    fn makes_claims(&self) -> bool {
        true
    }
}
