//! The directory store: entries read back, torn and foreign files are misses and are removed,
//! versions are apart, stale temporary files go, the bound holds by recency, and concurrent
//! writers never let a reader see anything but a miss or a correct value.

use std::fs;
use std::time::{Duration, SystemTime};

use super::*;

/// A fresh directory under the system's temporary directory (never the user's cache), removed
/// when dropped.
fn temp_dir() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("tvi-store-unit-")
        .tempdir()
        .unwrap()
}

const MIB: u64 = 1 << 20;

fn set_age(path: &std::path::Path, age: Duration) {
    let file = fs::File::options().write(true).open(path).unwrap();
    file.set_modified(SystemTime::now() - age).unwrap();
}

#[test]
fn an_entry_is_read_back_and_a_missing_one_is_a_miss() {
    let root = temp_dir();
    let store = DirectoryStore::open(root.path(), MIB).unwrap();
    assert!(!store.contains(Kind::Prediction, "a"));
    assert!(store.get(Kind::Prediction, "a").unwrap().is_none());
    store.put(Kind::Prediction, "a", b"one").unwrap();
    assert!(store.contains(Kind::Prediction, "a"));
    assert_eq!(store.get(Kind::Prediction, "a").unwrap().unwrap(), b"one");
    // Same key, another kind: apart.
    assert!(store.get(Kind::SiteProfile, "a").unwrap().is_none());
    store.put(Kind::Prediction, "a", b"two").unwrap();
    assert_eq!(store.get(Kind::Prediction, "a").unwrap().unwrap(), b"two");
    // Reopened (a restart): still there.
    let reopened = DirectoryStore::open(root.path(), MIB).unwrap();
    assert_eq!(
        reopened.get(Kind::Prediction, "a").unwrap().unwrap(),
        b"two"
    );
}

// A truncated entry, garbage, and a valid entry of another key under this key's name are
// misses, and the file is removed (the next write puts a good one).
#[test]
fn torn_garbage_and_foreign_files_are_removed_misses() {
    let root = temp_dir();
    let store = DirectoryStore::open(root.path(), MIB).unwrap();
    let path = store.entry_path(Kind::RailReceptance, "site");
    let good = entry::encode(
        Kind::RailReceptance,
        "site",
        &[7; 1000],
        &entry::Seal::Unkeyed,
    );
    let foreign = entry::encode(
        Kind::RailReceptance,
        "another site",
        &[7; 1000],
        &entry::Seal::Unkeyed,
    );
    let mut flipped = good.clone();
    flipped[700] ^= 0x10;
    // `contains` looks at the header and the key only: a flipped payload bit passes it (the
    // read catches it), the others do not.
    for (bad, looks_cached) in [
        (good[..good.len() / 2].to_vec(), false),
        (Vec::new(), false),
        (b"not an entry at all".to_vec(), false),
        (flipped, true),
        (foreign, false),
    ] {
        fs::write(&path, &bad).unwrap();
        assert_eq!(store.contains(Kind::RailReceptance, "site"), looks_cached);
        assert!(matches!(
            store.get(Kind::RailReceptance, "site"),
            Err(StoreError::Corrupt { .. })
        ));
        assert!(!path.exists(), "an unusable entry is removed");
        assert!(store.get(Kind::RailReceptance, "site").unwrap().is_none());
    }
    store.put(Kind::RailReceptance, "site", &[7; 1000]).unwrap();
    assert_eq!(
        store.get(Kind::RailReceptance, "site").unwrap().unwrap(),
        vec![7; 1000]
    );
}

// Another model version's namespace never answers this version's keys.
#[test]
fn another_model_version_is_a_miss() {
    let root = temp_dir();
    let old = DirectoryStore::open_namespace(root.path(), "models-f0-site1-old", MIB).unwrap();
    old.put(Kind::Prediction, "site", b"an old number").unwrap();
    let current = DirectoryStore::open(root.path(), MIB).unwrap();
    assert_ne!(old.dir(), current.dir());
    assert!(!current.contains(Kind::Prediction, "site"));
    assert!(current.get(Kind::Prediction, "site").unwrap().is_none());
    // An entry copied across versions is refused by its header's format version too.
    let mut copied = fs::read(old.entry_path(Kind::Prediction, "site")).unwrap();
    copied[8..10].copy_from_slice(&(STORE_FORMAT_VERSION + 1).to_le_bytes());
    fs::write(current.entry_path(Kind::Prediction, "site"), copied).unwrap();
    assert!(current.get(Kind::Prediction, "site").is_err());
}

// A crashed writer's temporary file is removed once stale; a young one (a writer at work in
// another process) is left alone; nothing outside the namespace directories is touched.
#[test]
fn stale_temporary_files_are_removed_at_start() {
    let root = temp_dir();
    let store = DirectoryStore::open(root.path(), MIB).unwrap();
    let stale = store.dir().join(".tmp-12345-crashed");
    let young = store.dir().join(".tmp-12345-writing");
    let foreign = root.path().join("notes.txt");
    for path in [&stale, &young, &foreign] {
        fs::write(path, b"partial").unwrap();
    }
    set_age(&stale, Duration::from_secs(3600));
    set_age(&foreign, Duration::from_secs(3600));
    drop(store);
    let _reopened = DirectoryStore::open(root.path(), MIB).unwrap();
    assert!(!stale.exists());
    assert!(young.exists());
    assert!(foreign.exists());
}

// Over the bound, the least recently used entries go (a read renews an entry), down to nine
// tenths of the bound; older model versions' entries, never read, go first.
#[test]
fn the_bound_evicts_the_least_recently_used() {
    let root = temp_dir();
    let payload = vec![1u8; 10_000];
    let entry_bytes =
        entry::encode(Kind::Prediction, "key-00", &payload, &entry::Seal::Unkeyed).len() as u64;
    let old = DirectoryStore::open_namespace(root.path(), "models-old", u64::MAX).unwrap();
    old.put(Kind::Prediction, "old", &payload).unwrap();
    set_age(
        &old.entry_path(Kind::Prediction, "old"),
        Duration::from_secs(1000),
    );
    let bound = 11 * entry_bytes + entry_bytes / 2;
    let store = DirectoryStore::open(root.path(), bound).unwrap();
    for i in 0..10 {
        let key = format!("key-{i:02}");
        store.put(Kind::Prediction, &key, &payload).unwrap();
        // Older keys older: an order that does not hang on the clock's resolution.
        set_age(
            &store.entry_path(Kind::Prediction, &key),
            Duration::from_secs(100 - i),
        );
    }
    // key-00 is the oldest written, but read now.
    assert!(store.get(Kind::Prediction, "key-00").unwrap().is_some());
    // The 12th entry (the old version's counts) passes the bound: the old version's entry and
    // key-01 go, down to ten entries.
    store.put(Kind::Prediction, "key-10", &payload).unwrap();
    assert!(
        store.bytes() <= bound / 10 * 9,
        "{} > {bound}",
        store.bytes()
    );
    assert!(
        !old.dir().exists(),
        "the emptied old version's directory is removed"
    );
    assert!(store.contains(Kind::Prediction, "key-00"));
    assert!(store.contains(Kind::Prediction, "key-10"));
    assert!(!store.contains(Kind::Prediction, "key-01"));
    assert!(store.contains(Kind::Prediction, "key-02"));
    let left = fs::read_dir(store.dir()).unwrap().count() as u64;
    assert_eq!(left * entry_bytes, store.bytes());
}

/// The payload every writer of `key` writes: long enough that writes overlap.
fn payload_of(key: &str) -> Vec<u8> {
    let seed = key
        .bytes()
        .fold(7u8, |a, b| a.wrapping_mul(31).wrapping_add(b));
    (0..200_000u32).map(|i| seed ^ (i % 251) as u8).collect()
}

// Several threads (and two store handles: two processes' view) write the same and different
// keys into one directory under a bound that makes them evict meanwhile, while others read:
// every read is a miss or exactly the value written, never an error.
#[test]
fn concurrent_writers_and_readers_see_only_misses_or_whole_values() {
    let root = temp_dir();
    let bound = 1_500_000; // about 7 entries of 12 keys: evictions during the test
    let stores = [
        DirectoryStore::open(root.path(), bound).unwrap(),
        DirectoryStore::open(root.path(), bound).unwrap(),
    ];
    let keys: Vec<String> = (0..12).map(|i| format!("site-{i}")).collect();
    let (reads, hits) = (
        std::sync::atomic::AtomicUsize::new(0),
        std::sync::atomic::AtomicUsize::new(0),
    );
    std::thread::scope(|scope| {
        for t in 0..6 {
            let (store, keys) = (&stores[t % 2], &keys);
            let (reads, hits) = (&reads, &hits);
            scope.spawn(move || {
                for round in 0..30 {
                    let key = &keys[(t * 7 + round * 5) % keys.len()];
                    if (t + round) % 3 == 0 {
                        store.put(Kind::Prediction, key, &payload_of(key)).unwrap();
                    } else {
                        reads.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        match store.get(Kind::Prediction, key) {
                            Ok(Some(bytes)) => {
                                assert!(bytes == payload_of(key), "a wrong value for {key}");
                                hits.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                            }
                            Ok(None) => {}
                            Err(error) => panic!("a reader saw {error}"),
                        }
                    }
                }
            });
        }
    });
    assert!(hits.into_inner() > 0, "of {} reads", reads.into_inner());
    stores[0].sweep();
    assert!(stores[0].bytes() <= bound);
    let temps = fs::read_dir(stores[0].dir())
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with(".tmp-"))
        .count();
    assert_eq!(temps, 0, "every temporary file was renamed or removed");
    for key in &keys {
        if let Some(bytes) = stores[1].get(Kind::Prediction, key).unwrap() {
            assert!(bytes == payload_of(key));
        }
    }
}

// A directory that cannot be made (under a file) is an error at open, for the caller to run
// memory-only; a store whose directory vanishes writes again.
#[test]
fn an_unusable_directory_fails_to_open_and_a_vanished_one_is_made_again() {
    let root = temp_dir();
    let file = root.path().join("a-file");
    fs::write(&file, b"").unwrap();
    assert!(DirectoryStore::open(&file, MIB).is_err());
    let store = DirectoryStore::open(&root.path().join("cache"), MIB).unwrap();
    fs::remove_dir_all(root.path().join("cache")).unwrap();
    store.put(Kind::Prediction, "a", b"again").unwrap();
    assert_eq!(store.get(Kind::Prediction, "a").unwrap().unwrap(), b"again");
}

// The directory is not trusted to hold only entries.

/// `get` on another thread, which must answer within `limit` (a FIFO once blocked it for good).
fn get_within(
    store: &std::sync::Arc<DirectoryStore>,
    key: &str,
) -> Result<Option<Vec<u8>>, String> {
    let (done, answered) = std::sync::mpsc::channel();
    let (store, key) = (store.clone(), key.to_string());
    std::thread::spawn(move || {
        let _ = done.send(store.get(Kind::Prediction, &key).map_err(|e| e.to_string()));
    });
    answered
        .recv_timeout(Duration::from_secs(5))
        .expect("get blocked on what is under the entry's name")
}

// A FIFO under an entry's name (opened for reading, it would block until a writer comes) is a
// miss at once, not an entry, and it is dropped.
#[cfg(unix)]
#[test]
fn a_fifo_under_an_entrys_name_is_dropped_without_blocking() {
    let root = temp_dir();
    let store = std::sync::Arc::new(DirectoryStore::open(root.path(), MIB).unwrap());
    let path = store.entry_path(Kind::Prediction, "site");
    let c_path = std::ffi::CString::new(path.as_os_str().as_encoded_bytes()).unwrap();
    assert_eq!(unsafe { libc::mkfifo(c_path.as_ptr(), 0o600) }, 0);
    assert!(!store.contains(Kind::Prediction, "site"));
    let error = get_within(&store, "site").unwrap_err();
    assert!(error.contains("not a regular file"), "{error}");
    assert!(fs::symlink_metadata(&path).is_err(), "the FIFO was dropped");
    store.put(Kind::Prediction, "site", b"value").unwrap();
    assert_eq!(get_within(&store, "site").unwrap().unwrap(), b"value");
}

// A symbolic link under an entry's name (to /dev/zero, which never ends, or to a file elsewhere)
// is never followed: the link is dropped, its target left alone, and nothing is read.
#[cfg(unix)]
#[test]
fn a_symbolic_link_under_an_entrys_name_is_not_followed() {
    let root = temp_dir();
    let store = std::sync::Arc::new(DirectoryStore::open(root.path(), MIB).unwrap());
    let elsewhere = temp_dir();
    let planted = elsewhere.path().join("planted.entry");
    fs::write(
        &planted,
        entry::encode(Kind::Prediction, "other", b"x", &entry::Seal::Unkeyed),
    )
    .unwrap();
    for target in [std::path::Path::new("/dev/zero"), planted.as_path()] {
        let path = store.entry_path(Kind::Prediction, "site");
        std::os::unix::fs::symlink(target, &path).unwrap();
        assert!(!store.contains(Kind::Prediction, "site"));
        let error = get_within(&store, "site").unwrap_err();
        assert!(error.contains("symbolic link"), "{error}");
        assert!(fs::symlink_metadata(&path).is_err(), "the link was dropped");
    }
    assert!(planted.exists(), "the link's target is left alone");
}

// A junk file under an expensive entry's name is not "cached" to the cost estimate (a 4-byte
// file once skipped it and was computed synchronously), and a header that announces more than
// the file holds, or more than the store's bound, is not read.
#[test]
fn junk_under_an_entrys_name_is_not_cached_and_a_header_bounds_the_read() {
    let root = temp_dir();
    let store = std::sync::Arc::new(DirectoryStore::open(root.path(), MIB).unwrap());
    let path = store.entry_path(Kind::Prediction, "site");
    fs::write(&path, b"junk").unwrap();
    assert!(!store.contains(Kind::Prediction, "site"));
    assert!(get_within(&store, "site").is_err());
    assert!(!path.exists());
    // A valid header and key announcing 2 MiB over a 1 MiB store, followed by that many bytes.
    let mut huge = entry::encode(
        Kind::Prediction,
        "site",
        &vec![0; 2 << 20],
        &entry::Seal::Unkeyed,
    );
    fs::write(&path, &huge).unwrap();
    assert!(!store.contains(Kind::Prediction, "site"));
    let error = get_within(&store, "site").unwrap_err();
    assert!(error.contains("at most"), "{error}");
    // A header announcing more than the file holds.
    huge.truncate(entry::HEADER_BYTES + 4 + 100);
    fs::write(&path, &huge).unwrap();
    assert!(!store.contains(Kind::Prediction, "site"));
    assert!(get_within(&store, "site").is_err());
    // A good entry is cached.
    store.put(Kind::Prediction, "site", b"ok").unwrap();
    assert!(store.contains(Kind::Prediction, "site"));
}

// A version directory that is a symbolic link (to a directory outside the root) is replaced
// by a real one at open, so that what is written is counted against the bound.
#[cfg(unix)]
#[test]
fn a_symlinked_version_directory_is_replaced_and_the_bound_holds() {
    let root = temp_dir();
    let outside = temp_dir();
    std::os::unix::fs::symlink(outside.path(), root.path().join(model_namespace())).unwrap();
    let store = DirectoryStore::open(root.path(), MIB).unwrap();
    assert!(
        !fs::symlink_metadata(store.dir())
            .unwrap()
            .file_type()
            .is_symlink()
    );
    for i in 0..8 {
        store
            .put(Kind::Prediction, &format!("key-{i}"), &vec![1; 256 << 10])
            .unwrap();
    }
    store.sweep();
    assert!(
        store.bytes() <= MIB,
        "{} bytes over a 1 MiB bound",
        store.bytes()
    );
    assert_eq!(fs::read_dir(outside.path()).unwrap().count(), 0);
}

// With a keyed seal, an entry planted with the unkeyed digest (by whoever can write the
// directory) is a miss; the service's own writes read back.
#[test]
fn a_keyed_store_serves_only_what_it_sealed() {
    let root = temp_dir();
    let seal = entry::Seal::keyed(b"a secret of sixteen bytes or more").unwrap();
    let store = DirectoryStore::open(root.path(), MIB)
        .unwrap()
        .sealed_with(seal);
    let path = store.entry_path(Kind::Prediction, "site");
    fs::write(
        &path,
        entry::encode(Kind::Prediction, "site", b"-1.0 dB", &entry::Seal::Unkeyed),
    )
    .unwrap();
    assert!(!store.contains(Kind::Prediction, "site"));
    // A miss (another seal), left in place for whoever wrote it.
    assert!(store.get(Kind::Prediction, "site").unwrap().is_none());
    assert!(path.exists());
    // A forgery that claims the keyed seal is a corrupt entry, dropped.
    let mut forged = entry::encode(Kind::Prediction, "site", b"-1.0 dB", &entry::Seal::Unkeyed);
    forged[11] = 1;
    fs::write(&path, &forged).unwrap();
    assert!(store.get(Kind::Prediction, "site").is_err());
    assert!(!path.exists());
    store.put(Kind::Prediction, "site", b"12.3 dB").unwrap();
    assert_eq!(
        store.get(Kind::Prediction, "site").unwrap().unwrap(),
        b"12.3 dB"
    );
    let unkeyed = DirectoryStore::open(root.path(), MIB).unwrap();
    assert!(!unkeyed.contains(Kind::Prediction, "site"));
}
