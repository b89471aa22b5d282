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
//!
//! The directory is not trusted to hold only entries: an entry is opened without following a
//! symbolic link and without blocking (a FIFO), read only when it is a regular file whose
//! length is the one its header announces (and within the store's bound), and anything else
//! under an entry's name is dropped and counted as an error. A version directory that is a
//! symbolic link is replaced by a real one, so the bound counts every byte written. The digest
//! of an entry detects accidents; only a keyed seal ([`entry::Seal`], `--cache-key-file`)
//! detects entries planted by whoever can write the directory.

use std::fs::{self, File, OpenOptions};
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::time::SystemTime;

use super::entry::{HEADER_BYTES, Seal};
use super::eviction::Bound;
use super::{Kind, ModelStore, StoreError, TEMP_PREFIX, entry, model_namespace};

#[derive(Debug)]
pub struct DirectoryStore {
    root: PathBuf,
    /// `root/<namespace>`: where this model version's entries are.
    dir: PathBuf,
    bound: Bound,
    max_bytes: u64,
    seal: Seal,
}

/// Opens an entry for reading: never through a symbolic link (the open fails), never blocking
/// (a FIFO opens at once, and is then refused for not being a regular file).
fn open_entry(path: &Path) -> io::Result<File> {
    let mut options = OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK | libc::O_CLOEXEC);
    }
    options.open(path)
}

/// Whether an open error says the entry's name is a symbolic link (`O_NOFOLLOW`).
fn is_a_link(error: &io::Error) -> bool {
    #[cfg(unix)]
    {
        error.raw_os_error() == Some(libc::ELOOP)
    }
    #[cfg(not(unix))]
    {
        let _ = error;
        false
    }
}

/// `dir` as a real directory: a symbolic link there is removed first (its target is left
/// alone), so that nothing written escapes the root the bound counts.
fn real_directory(dir: &Path) -> io::Result<()> {
    if fs::symlink_metadata(dir).is_ok_and(|m| m.file_type().is_symlink()) {
        tracing::warn!(directory = %dir.display(),
            "the model store's version directory is a symbolic link: replaced by a directory");
        fs::remove_file(dir)?;
    }
    fs::create_dir_all(dir)
}

impl DirectoryStore {
    /// The store of the current model version under `root` (created if need be), bounded to
    /// `max_bytes` over all versions under `root`; stale temporary files of crashed writers are
    /// removed and the directory brought within its bound.
    pub fn open(root: &Path, max_bytes: u64) -> io::Result<Self> {
        Self::open_namespace(root, &model_namespace(), max_bytes)
    }

    /// As [`DirectoryStore::open`] for another model version (tests of versioning).
    pub(crate) fn open_namespace(root: &Path, namespace: &str, max_bytes: u64) -> io::Result<Self> {
        let dir = root.join(namespace);
        fs::create_dir_all(root)?;
        real_directory(&dir)?;
        let store = Self {
            root: root.to_path_buf(),
            bound: Bound::new(max_bytes),
            max_bytes,
            dir,
            seal: Seal::Unkeyed,
        };
        store.bound.sweep(&store.root, &store.dir);
        Ok(store)
    }

    /// This store with its entries sealed by `seal` (a keyed one: `--cache-key-file`).
    pub(crate) fn sealed_with(mut self, seal: Seal) -> Self {
        self.seal = seal;
        self
    }

    /// Where this version's entries are.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The file of the entry for `key`.
    pub(crate) fn entry_path(&self, kind: Kind, key: &str) -> PathBuf {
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

impl DirectoryStore {
    /// Drops what is under an entry's name and is not a readable entry (a link, a FIFO, a file
    /// of the wrong length or contents), when it is still what was looked at.
    fn drop_unusable(&self, path: &Path, file: Option<&File>, reason: String) -> StoreError {
        if file.is_none_or(|file| still_the_same_file(file, path)) {
            let _ = fs::remove_file(path);
        }
        StoreError::Corrupt {
            path: path.to_path_buf(),
            reason,
        }
    }

    /// Reads the entry at `path` whole, bounded by what its header announces.
    fn read_entry(
        &self,
        path: &Path,
        kind: Kind,
        key: &str,
    ) -> Result<Option<Vec<u8>>, StoreError> {
        let io_error = |operation, source| StoreError::Io {
            operation,
            path: path.to_path_buf(),
            source,
        };
        let file = match open_entry(path) {
            Ok(file) => file,
            Err(error) if error.kind() == io::ErrorKind::NotFound => return Ok(None),
            Err(error) if is_a_link(&error) => {
                return Err(self.drop_unusable(path, None, "a symbolic link, not an entry".into()));
            }
            Err(error) => return Err(io_error("open", error)),
        };
        let metadata = file.metadata().map_err(|error| io_error("stat", error))?;
        if !metadata.file_type().is_file() {
            return Err(self.drop_unusable(path, Some(&file), "not a regular file".into()));
        }
        let mut header = [0u8; HEADER_BYTES];
        let mut reader = &file;
        if let Err(error) = reader.read_exact(&mut header) {
            if error.kind() == io::ErrorKind::UnexpectedEof {
                let reason = format!("shorter than a header ({} bytes)", metadata.len());
                return Err(self.drop_unusable(path, Some(&file), reason));
            }
            return Err(io_error("read", error));
        }
        let announced = match entry::announced_length(&header, kind, Some(key.len()), &self.seal) {
            Ok(announced) => announced,
            // Another process's seal (a store shared while --cache-key-file changes): a miss,
            // left for that process.
            Err(entry::EntryError::OtherSeal(_)) => return Ok(None),
            Err(reason) => return Err(self.drop_unusable(path, Some(&file), reason.to_string())),
        };
        if announced != metadata.len() || announced > self.max_bytes {
            let reason = format!(
                "{} bytes where the header announces {announced} (the store holds at most {})",
                metadata.len(),
                self.max_bytes
            );
            return Err(self.drop_unusable(path, Some(&file), reason));
        }
        let mut bytes = Vec::with_capacity(announced as usize);
        bytes.extend_from_slice(&header);
        reader
            .take(announced - HEADER_BYTES as u64)
            .read_to_end(&mut bytes)
            .map_err(|error| io_error("read", error))?;
        match entry::payload_range(&bytes, kind, key, &self.seal) {
            Ok(range) => {
                // Recently used: eviction goes by modification time. A failure only makes the
                // entry look older.
                let _ = file.set_modified(SystemTime::now());
                bytes.truncate(range.end);
                bytes.drain(..range.start);
                Ok(Some(bytes))
            }
            Err(reason) => Err(self.drop_unusable(path, Some(&file), reason.to_string())),
        }
    }
}

impl ModelStore for DirectoryStore {
    fn get(&self, kind: Kind, key: &str) -> Result<Option<Vec<u8>>, StoreError> {
        self.read_entry(&self.entry_path(kind, key), kind, key)
    }

    /// A look at the header and key only (a regular file, not a link, whose header is this
    /// key's and announces the file's length): a junk file under the name is not "cached".
    fn contains(&self, kind: Kind, key: &str) -> bool {
        let Ok(file) = open_entry(&self.entry_path(kind, key)) else {
            return false;
        };
        let Ok(metadata) = file.metadata() else {
            return false;
        };
        if !metadata.file_type().is_file() {
            return false;
        }
        let mut head = vec![0u8; HEADER_BYTES + key.len()];
        if (&file).read_exact(&mut head).is_err() {
            return false;
        }
        entry::announced_length(&head, kind, Some(key.len()), &self.seal)
            .is_ok_and(|announced| announced == metadata.len() && announced <= self.max_bytes)
            && &head[HEADER_BYTES..] == key.as_bytes()
    }

    fn put(&self, kind: Kind, key: &str, bytes: &[u8]) -> Result<(), StoreError> {
        let entry = entry::encode(kind, key, bytes, &self.seal);
        let path = self.entry_path(kind, key);
        let mut written = self.write_atomically(&path, &entry);
        if matches!(&written, Err(e) if e.kind() == io::ErrorKind::NotFound) {
            // The directory was removed under a running service (a cache cleared by hand).
            written = real_directory(&self.dir).and_then(|()| self.write_atomically(&path, &entry));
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
