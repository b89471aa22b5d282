//! The persistent model cache does not trust its directory, on real service processes and a real
//! directory: a FIFO under an entry's name once wedged both workers for good, a symbolic link was
//! followed wherever it pointed.

use std::path::{Path, PathBuf};

use serde_json::{Value, json};

use crate::held::{Hold, Service};

/// The entry files the service wrote under `root`.
fn entries(root: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for namespace in std::fs::read_dir(root).unwrap().flatten() {
        if !namespace
            .file_name()
            .to_string_lossy()
            .starts_with("models-")
        {
            continue;
        }
        for entry in std::fs::read_dir(namespace.path()).unwrap().flatten() {
            if entry.file_name().to_string_lossy().ends_with(".entry") {
                found.push(entry.path());
            }
        }
    }
    found
}

fn site() -> Value {
    json!({"distances_m": [12], "bands_hz": [10, 20]})
}

/// A service on the cache directory `dir`, its model work never held.
fn service(hold: &Hold, dir: &Path) -> Service {
    hold.release();
    Service::start(
        hold,
        &[
            "--cache-dir",
            dir.to_str().unwrap(),
            "--workers",
            "2",
            "--request-timeout-seconds",
            "10",
        ],
    )
}

async fn predict(service: &Service) -> (u16, Value) {
    let response = service
        .client
        .post(service.url("/transfer-mobility/predict"))
        .json(&site())
        .send()
        .await
        .unwrap();
    let status = response.status().as_u16();
    (status, response.json().await.unwrap())
}

// Each entry replaced by a FIFO, by a symbolic link to a valid entry elsewhere, and by a link to
// /dev/null: the restarted service answers at once (the entry is a miss, recomputed), drops
// what was there, and leaves every link's target alone.
#[tokio::test]
#[cfg(unix)]
async fn what_is_not_an_entry_is_dropped_not_read() {
    let hold = Hold::new();
    let dir = tempfile::Builder::new()
        .prefix("tvi-untrusted-store-")
        .tempdir()
        .unwrap();
    let elsewhere = tempfile::Builder::new()
        .prefix("tvi-elsewhere-")
        .tempdir()
        .unwrap();
    {
        let first = service(&hold, dir.path());
        let (status, answer) = predict(&first).await;
        assert_eq!(status, 200);
        assert_eq!(answer["cached"], false);
    }
    let written = entries(dir.path());
    assert!(!written.is_empty(), "the service wrote no entry");
    let planted = elsewhere.path().join("planted.entry");
    std::fs::copy(&written[0], &planted).unwrap();
    for plant in ["fifo", "link to an entry elsewhere", "link to /dev/null"] {
        for path in entries(dir.path()) {
            std::fs::remove_file(&path).unwrap();
            match plant {
                "fifo" => {
                    let status = std::process::Command::new("mkfifo")
                        .arg(&path)
                        .status()
                        .unwrap();
                    assert!(status.success());
                }
                "link to an entry elsewhere" => {
                    std::os::unix::fs::symlink(&planted, &path).unwrap()
                }
                _ => std::os::unix::fs::symlink("/dev/null", &path).unwrap(),
            }
        }
        let restarted = service(&hold, dir.path());
        // Answered (200), not timed out (503) on a worker wedged by what was planted.
        let (status, answer) = predict(&restarted).await;
        assert_eq!(status, 200, "{plant}: {answer}");
        assert_eq!(
            answer["cached"], false,
            "{plant}: read through what was planted"
        );
        // Answered again at once: the workers are not wedged.
        let (status, _) = predict(&restarted).await;
        assert_eq!(status, 200, "{plant}");
        for path in entries(dir.path()) {
            let kind = std::fs::symlink_metadata(&path).unwrap().file_type();
            assert!(
                kind.is_file(),
                "{plant}: {} is still not a file",
                path.display()
            );
        }
    }
    assert!(planted.is_file(), "a link's target is left alone");
}
