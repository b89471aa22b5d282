//! The store in a directory (the default tier): one file per entry under
//! `ROOT/models-…/` (a directory per model version, [`super::model_namespace`]).
//!
//! Safe against concurrent writers and crashes by construction: an entry is written whole to a
//! temporary file of its own (process id and a random suffix) in the same directory, flushed to
//! disk, then renamed over the entry's name — an atomic replacement on POSIX file systems, so a
//! reader (of this or another process) opens either the old complete file or the new complete
//! one. Two writers of one key each rename a complete entry; the last one stays. A crash leaves
//! at most a temporary file, removed once stale; a file torn anyway (power loss on a file system
//! that reorders, a copy by hand) fails its entry's checks on read ([`super::entry`]) and is
//! removed, so it costs one computation.

use std::fs::{self, File, OpenOptions};
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::time::SystemTime;

use super::eviction::Bound;
use super::{Kind, ModelStore, StoreError, TEMP_PREFIX, entry, model_namespace};

#[derive(Debug)]
pub struct DirectoryStore {
    root: PathBuf,
    /// `root/<namespace>`: where this model version's entries are.
    dir: PathBuf,
    bound: Bound,
}

impl DirectoryStore {
    /// The store of the current model version under `root` (created if need be), bounded to
    /// `max_bytes` over all versions under `root`; stale temporary files of crashed writers are
    /// removed and the directory brought within its bound.
    pub fn open(root: &Path, max_bytes: u64) -> io::Result<Self> {
        Self::open_namespace(root, &model_namespace(), max_bytes)
    }

    /// As [`DirectoryStore::open`] for another model version (tests of versioning).
    pub fn open_namespace(root: &Path, namespace: &str, max_bytes: u64) -> io::Result<Self> {
        let dir = root.join(namespace);
        fs::create_dir_all(&dir)?;
        let store = Self {
            root: root.to_path_buf(),
            bound: Bound::new(max_bytes),
            dir,
        };
        store.bound.sweep(&store.root, &store.dir);
        Ok(store)
    }

    /// Where this version's entries are.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The file of the entry for `key`.
    pub fn entry_path(&self, kind: Kind, key: &str) -> PathBuf {
        self.dir.join(entry::file_name(kind, key))
    }

    /// Counts the files again and evicts the least recently used above the bound.
    pub fn sweep(&self) {
        self.bound.sweep(&self.root, &self.dir);
    }

    fn temp_path(&self) -> PathBuf {
        self.dir.join(format!(
            "{TEMP_PREFIX}{}-{}",
            std::process::id(),
            uuid::Uuid::new_v4().simple()
        ))
    }

    /// Writes `bytes` to a new temporary file, flushed to disk, and renames it to `path`.
    fn write_atomically(&self, path: &Path, bytes: &[u8]) -> io::Result<()> {
        let temp = self.temp_path();
        let written = write_synced(&temp, bytes).and_then(|()| fs::rename(&temp, path));
        if written.is_err() {
            let _ = fs::remove_file(&temp);
        }
        written
    }
}

fn write_synced(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let mut file = OpenOptions::new().write(true).create_new(true).open(path)?;
    file.write_all(bytes)?;
    file.sync_all()
}

/// Whether `path` is still the file `file` was opened from (not replaced by a newer entry
/// since): only that one may be removed as corrupt.
fn still_the_same_file(file: &File, path: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (file.metadata(), fs::metadata(path)) {
            (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = (file, path);
        true
    }
}

impl ModelStore for DirectoryStore {
    fn get(&self, kind: Kind, key: &str) -> Result<Option<Vec<u8>>, StoreError> {
        let path = self.entry_path(kind, key);
        let io_error = |operation, source| StoreError::Io {
            operation,
            path: path.clone(),
            source,
        };
        let mut file = match File::open(&path) {
            Ok(file) => file,
            Err(error) if error.kind() == io::ErrorKind::NotFound => return Ok(None),
            Err(error) => return Err(io_error("open", error)),
        };
        let mut bytes = Vec::new();
        file.read_to_end(&mut bytes)
            .map_err(|error| io_error("read", error))?;
        match entry::payload_range(&bytes, kind, key) {
            Ok(range) => {
                // Recently used: eviction goes by modification time. A failure only makes the
                // entry look older.
                let _ = file.set_modified(SystemTime::now());
                bytes.truncate(range.end);
                bytes.drain(..range.start);
                Ok(Some(bytes))
            }
            Err(reason) => {
                if still_the_same_file(&file, &path) {
                    let _ = fs::remove_file(&path);
                }
                Err(StoreError::Corrupt {
                    path,
                    reason: reason.to_string(),
                })
            }
        }
    }

    fn contains(&self, kind: Kind, key: &str) -> bool {
        fs::metadata(self.entry_path(kind, key)).is_ok_and(|m| m.is_file())
    }

    fn put(&self, kind: Kind, key: &str, bytes: &[u8]) -> Result<(), StoreError> {
        let entry = entry::encode(kind, key, bytes);
        let path = self.entry_path(kind, key);
        let mut written = self.write_atomically(&path, &entry);
        if matches!(&written, Err(e) if e.kind() == io::ErrorKind::NotFound) {
            // The directory was removed under a running service (a cache cleared by hand).
            written =
                fs::create_dir_all(&self.dir).and_then(|()| self.write_atomically(&path, &entry));
        }
        written.map_err(|source| StoreError::Io {
            operation: "write",
            path,
            source,
        })?;
        self.bound.added(entry.len() as u64, || {
            self.bound.sweep(&self.root, &self.dir)
        });
        Ok(())
    }

    fn remove(&self, kind: Kind, key: &str) {
        let _ = fs::remove_file(self.entry_path(kind, key));
    }

    fn bytes(&self) -> u64 {
        self.bound.bytes()
    }
}
