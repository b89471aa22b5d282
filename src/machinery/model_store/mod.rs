//! The persistent tier of the model cache: computed results kept across restarts (and shared by
//! the processes that use one store), behind the in-memory LRU of [`crate::machinery::model_cache`].
//!
//! Lookups go memory → store → compute; a computed result is written to both. The store holds
//! opaque bytes by kind and canonical key ([`ModelStore`]): a directory on this machine
//! ([`DirectoryStore`], the default) or a Valkey/Redis server shared by replicas
//! ([`ValkeyStore`], `--cache-url`), without the endpoints knowing. A shared store also claims
//! computations, so that replicas asked for one new site at once compute it once. A store that
//! fails never fails a request: it counts an error, warns now and then, and the result is computed
//! ([`StoreTier`]).

pub mod codec;
mod directory;
pub mod entry;
mod eviction;
mod identification_codec;
pub mod profile_codec;
pub mod tier;
mod valkey_store;

use std::fmt;
use std::path::PathBuf;
use std::time::Duration;

pub use directory::DirectoryStore;
pub use tier::{StoreCounters, StoreTier};
pub use valkey_store::ValkeyStore;

/// Default bound of a store directory, MiB: about 400 rail receptance tables (1.2 MB each) or
/// tens of thousands of predictions.
pub(crate) const DEFAULT_STORE_MAX_MIB: u64 = 512;

/// What a stored value is: part of its file name and of its entry header, so that a key of one
/// kind can never be read as another.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Kind {
    Prediction,
    SiteProfile,
    RailReceptance,
    LineTransferMobilities,
    GroundIdentification,
}

impl Kind {
    pub const ALL: [Kind; 5] = [
        Kind::Prediction,
        Kind::SiteProfile,
        Kind::RailReceptance,
        Kind::LineTransferMobilities,
        Kind::GroundIdentification,
    ];

    /// The label of the kind in file names and in `/metrics`.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Prediction => "prediction",
            Kind::SiteProfile => "site_profile",
            Kind::RailReceptance => "rail_receptance",
            Kind::LineTransferMobilities => "line_transfer_mobilities",
            Kind::GroundIdentification => "ground_identification",
        }
    }

    /// The kind's byte in an entry header.
    pub fn code(self) -> u8 {
        match self {
            Kind::Prediction => 1,
            Kind::SiteProfile => 2,
            Kind::RailReceptance => 3,
            Kind::LineTransferMobilities => 4,
            Kind::GroundIdentification => 5,
        }
    }
}

/// Why a store could not answer or keep a value. Never a request's error: the tier counts it
/// and computes.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("{operation} {path}: {source}")]
    Io {
        operation: &'static str,
        path: PathBuf,
        source: std::io::Error,
    },
    /// A torn, truncated or foreign file under an entry's name (it was removed).
    #[error("unusable entry {path} ({reason}), removed")]
    Corrupt { path: PathBuf, reason: String },
    /// The shared store did not answer (or refused a command).
    #[error(transparent)]
    Shared(#[from] crate::machinery::valkey_connection::ValkeyError),
}

/// A persistent store of computed results: bytes by kind and canonical key, within one model
/// version (the store is opened for [`model_namespace`]). Implementations are shared by the
/// worker threads and must be safe against other processes using the same store.
pub trait ModelStore: Send + Sync + fmt::Debug {
    /// The stored bytes for `key`, `Ok(None)` when there are none.
    fn get(&self, kind: Kind, key: &str) -> Result<Option<Vec<u8>>, StoreError>;
    /// Whether `key` is probably stored: cheap (no read), for admission estimates; a later `get`
    /// may still miss.
    fn contains(&self, kind: Kind, key: &str) -> bool;
    /// Keeps `bytes` for `key`, replacing what was there.
    fn put(&self, kind: Kind, key: &str, bytes: &[u8]) -> Result<(), StoreError>;
    /// Forgets `key` (its bytes did not decode).
    fn remove(&self, kind: Kind, key: &str);
    /// Bytes the store holds, as last counted.
    fn bytes(&self) -> u64;
    /// Claims the computation of `key` for `lease` (renewable): `Ok(true)` when this process
    /// is to compute it, `Ok(false)` when another process holds the claim and will store the
    /// result. A claim outlives its holder by at most its lease. Stores that no other machine
    /// shares make no claims: each process computes what it misses.
    fn claim(&self, _kind: Kind, _key: &str, _lease: Duration) -> Result<bool, StoreError> {
        Ok(true)
    }
    /// Extends this process's claim of `key` by `lease` (it is still computing).
    fn renew_claim(&self, _kind: Kind, _key: &str, _lease: Duration) {}
    /// Ends this process's claim of `key` (its result is stored, or it failed).
    fn release_claim(&self, _kind: Kind, _key: &str) {}
    /// Whether other processes on other machines share the store's claims.
    fn makes_claims(&self) -> bool {
        false
    }
}

/// Version of the stored encodings ([`entry`] header and [`codec`] payloads): raise it when
/// either changes.
pub(crate) const STORE_FORMAT_VERSION: u16 = 2;

/// The model version every stored value belongs to: the site model's, the interaction model's,
/// the store format's and the crate's, so that a change of any of them (a change of numbers)
/// starts from an empty namespace and never serves an old number.
pub(crate) fn model_namespace() -> String {
    format!(
        "models-f{}-site{}-interaction{}-tvi{}",
        STORE_FORMAT_VERSION,
        crate::domain::profile::SITE_MODEL_VERSION,
        crate::domain::interaction::INTERACTION_MODEL_VERSION,
        env!("CARGO_PKG_VERSION"),
    )
}

/// The prefix of every namespace directory: eviction and clean-up touch nothing else under a
/// store's root (which may be a directory a user chose, with other files in it).
pub(crate) const NAMESPACE_PREFIX: &str = "models-";

/// Prefix of temporary files: never read as entries, removed once stale.
pub(crate) const TEMP_PREFIX: &str = ".tmp-";

/// The default store directory: `$XDG_CACHE_HOME/tvi-service`, else `$HOME/.cache/tvi-service`
/// (the XDG base-directory rule: a relative or empty `XDG_CACHE_HOME` is ignored); `None`
/// when neither variable is usable. Three lines of environment, no crate for it.
pub(crate) fn default_store_dir() -> Option<PathBuf> {
    let absolute = |name: &str| {
        std::env::var_os(name)
            .map(PathBuf::from)
            .filter(|path| path.is_absolute())
    };
    absolute("XDG_CACHE_HOME")
        .or_else(|| absolute("HOME").map(|home| home.join(".cache")))
        .map(|cache| cache.join("tvi-service"))
}

#[cfg(test)]
mod tests;
