//! The bound of a store directory: the bytes of its entries are counted (at start, then every
//! few writes, since other processes write too) and, above the bound, the least recently used
//! entries are removed — by modification time, which a read renews — down to nine tenths of it,
//! so that a full store does not sweep at every write. Older model versions' entries are never
//! read, so they go first; their directories are removed once empty.

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU32, AtomicU64, Ordering};
use std::time::{Duration, SystemTime};

use super::{NAMESPACE_PREFIX, TEMP_PREFIX};

/// A temporary file older than this belongs to a writer that crashed (a write takes
/// milliseconds): it is removed.
pub(crate) const STALE_TEMP: Duration = Duration::from_secs(60);

/// Writes between two counts of the directory: other processes' writes are seen this late.
const RECOUNT_EVERY: u32 = 64;

#[derive(Debug)]
pub(crate) struct Bound {
    max_bytes: u64,
    /// The bytes of entries, as last counted plus this process's writes since.
    bytes: AtomicU64,
    writes_since_count: AtomicU32,
    /// One sweep at a time in this process (others may sweep too: removals are idempotent).
    sweeping: Mutex<()>,
}

/// An entry file found by a sweep.
struct Found {
    path: PathBuf,
    bytes: u64,
    used: SystemTime,
}

impl Bound {
    pub fn new(max_bytes: u64) -> Self {
        Self {
            max_bytes,
            bytes: AtomicU64::new(0),
            writes_since_count: AtomicU32::new(0),
            sweeping: Mutex::new(()),
        }
    }

    pub fn bytes(&self) -> u64 {
        self.bytes.load(Ordering::Relaxed)
    }

    /// Counts a write of `bytes`, and calls `sweep` when over the bound or due for a recount.
    pub(crate) fn added(&self, bytes: u64, sweep: impl FnOnce()) {
        let total = self.bytes.fetch_add(bytes, Ordering::Relaxed) + bytes;
        let writes = self.writes_since_count.fetch_add(1, Ordering::Relaxed) + 1;
        if total > self.max_bytes || writes >= RECOUNT_EVERY {
            sweep();
        }
    }

    /// Counts the entries of every model version under `root`, removes stale temporary files,
    /// and evicts the least recently used entries while above the bound. `current` (this
    /// version's directory) is kept even when empty.
    pub fn sweep(&self, root: &Path, current: &Path) {
        // Another thread sweeping now does the same: skip rather than wait.
        let Ok(_sweeping) = self.sweeping.try_lock() else {
            return;
        };
        self.writes_since_count.store(0, Ordering::Relaxed);
        let mut found = Vec::new();
        let namespaces = namespace_dirs(root);
        for dir in &namespaces {
            collect_entries(dir, &mut found);
        }
        let mut total: u64 = found.iter().map(|f| f.bytes).sum();
        if total > self.max_bytes {
            let target = self.max_bytes / 10 * 9;
            found.sort_by_key(|f| f.used);
            for oldest in &found {
                if total <= target {
                    break;
                }
                if fs::remove_file(&oldest.path).is_ok() {
                    total -= oldest.bytes;
                }
            }
            for dir in namespaces.iter().filter(|dir| dir.as_path() != current) {
                let _ = fs::remove_dir(dir); // only when empty
            }
        }
        self.bytes.store(total, Ordering::Relaxed);
    }
}

/// The model-version directories under `root`: nothing else there is touched.
fn namespace_dirs(root: &Path) -> Vec<PathBuf> {
    let Ok(listing) = fs::read_dir(root) else {
        return Vec::new();
    };
    listing
        .flatten()
        .filter(|e| {
            e.file_name()
                .to_string_lossy()
                .starts_with(NAMESPACE_PREFIX)
        })
        .filter(|e| e.file_type().is_ok_and(|t| t.is_dir()))
        .map(|e| e.path())
        .collect()
}

/// The entry files of `dir` into `found`; stale temporary files are removed on the way.
fn collect_entries(dir: &Path, found: &mut Vec<Found>) {
    let Ok(listing) = fs::read_dir(dir) else {
        return;
    };
    let now = SystemTime::now();
    for item in listing.flatten() {
        let name = item.file_name();
        let name = name.to_string_lossy();
        let Ok(metadata) = item.metadata() else {
            continue; // removed meanwhile
        };
        if !metadata.is_file() {
            // Not a regular file (a link, a FIFO, a socket) under an entry's or a temporary
            // file's name: never an entry of ours, and a link would let bytes escape the bound.
            if (name.ends_with(".entry") || name.starts_with(TEMP_PREFIX))
                && !metadata.is_dir()
                && fs::remove_file(item.path()).is_ok()
            {
                tracing::warn!(path = %item.path().display(),
                    "dropped what is not an entry from the model store");
            }
            continue;
        }
        let used = metadata.modified().unwrap_or(SystemTime::UNIX_EPOCH);
        if name.starts_with(TEMP_PREFIX) {
            if now.duration_since(used).is_ok_and(|age| age > STALE_TEMP) {
                let _ = fs::remove_file(item.path());
            }
        } else if name.ends_with(".entry") {
            found.push(Found {
                path: item.path(),
                bytes: metadata.len(),
                used,
            });
        }
    }
}
