//! The persistent model cache: a restarted service answers a site it computed before from the
//! store (cached, the same numbers to the bit), and what a crash mid-write leaves — a torn entry
//! under its final name, a writer's temporary file — is ignored, removed and recomputed.

use std::fs;
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

use serde_json::{Value, json};
use tvi_service::startup::configuration::ServeSettings;

use crate::helpers::{TestApp, free_port, spawn_app, spawn_app_with};

/// A fresh directory under the system's temporary directory (never the user's cache), removed
/// when dropped.
fn temp_dir() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("tvi-store-api-")
        .tempdir()
        .unwrap()
}

/// A service whose persistent cache is `dir`: each call is a restart (an empty memory cache).
async fn service_on(dir: &Path) -> TestApp {
    spawn_app_with(ServeSettings {
        cache_dir: Some(dir.to_path_buf()),
        no_persistent_cache: false,
        ..ServeSettings::default()
    })
    .await
}

/// The value of one sample of `/metrics` (0 when absent).
async fn metric(app: &TestApp, sample: &str) -> f64 {
    let text = app.get("/metrics").await.text().await.unwrap();
    text.lines()
        .find_map(|line| line.strip_prefix(sample)?.trim().parse().ok())
        .unwrap_or(0.0)
}

/// The entry files of `kind` in the store under `dir`.
fn entries(dir: &Path, kind: &str) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for namespace in fs::read_dir(dir).unwrap().flatten() {
        for file in fs::read_dir(namespace.path()).unwrap().flatten() {
            let name = file.file_name().to_string_lossy().into_owned();
            if name.starts_with(&format!("{kind}-")) && name.ends_with(".entry") {
                found.push(file.path());
            }
        }
    }
    found
}

async fn predict(app: &TestApp) -> Value {
    // One band, one distance: a cheap new site.
    let body = json!({"track": {"type": "ballasted"}, "distances_m": [16], "bands_hz": [40],
        "band_averaging": "centre"});
    let response = app.post("/transfer-mobility/predict", &body).await;
    assert_eq!(response.status(), 200);
    response.json().await.unwrap()
}

/// The numbers of an answer: equal `Value`s hold equal doubles.
fn numbers(answer: &Value) -> (&Value, &Value, &Value) {
    (
        &answer["transfer_mobilities"],
        &answer["track_receptance"],
        &answer["computation_time_ms"],
    )
}

#[tokio::test]
async fn a_restarted_service_answers_from_the_store_and_a_torn_entry_is_recomputed() {
    // The default settings (every other test's) keep no store.
    assert!(spawn_app().await.state.model_cache.store().is_none());
    let dir = temp_dir();
    let first_service = service_on(dir.path()).await;
    let first = predict(&first_service).await;
    assert_eq!(first["cached"], false);
    let writes = "tvi_model_store_writes_total{kind=\"prediction\"}";
    assert_eq!(metric(&first_service, writes).await, 1.0);
    assert!(metric(&first_service, "tvi_model_store_bytes").await > 0.0);

    let restarted = service_on(dir.path()).await;
    let again = predict(&restarted).await;
    assert_eq!(again["cached"], true);
    assert_eq!(numbers(&again), numbers(&first));
    let hits = "tvi_model_store_hits_total{kind=\"prediction\"}";
    assert_eq!(metric(&restarted, hits).await, 1.0);

    // A crash mid-write: the entry torn under its final name, a writer's temporary file left.
    let [entry] = entries(dir.path(), "prediction").try_into().unwrap();
    let whole = fs::read(&entry).unwrap();
    fs::write(&entry, &whole[..whole.len() / 2]).unwrap();
    let stray = entry.with_file_name(".tmp-4242-crashed");
    fs::write(&stray, &whole[..100]).unwrap();
    let minutes_ago = SystemTime::now() - Duration::from_secs(120);
    fs::File::options()
        .write(true)
        .open(&stray)
        .unwrap()
        .set_modified(minutes_ago)
        .unwrap();

    let after_crash = service_on(dir.path()).await;
    assert!(
        !stray.exists(),
        "a stale temporary file is removed at start"
    );
    let recomputed = predict(&after_crash).await;
    assert_eq!(recomputed["cached"], false);
    assert_eq!(
        recomputed["transfer_mobilities"],
        first["transfer_mobilities"]
    );
    assert_eq!(recomputed["track_receptance"], first["track_receptance"]);
    let errors = "tvi_model_store_errors_total{kind=\"prediction\"}";
    assert_eq!(metric(&after_crash, errors).await, 1.0);
    // The torn entry was replaced by a whole one: the next restart reads it.
    let next = service_on(dir.path()).await;
    let read = predict(&next).await;
    assert_eq!(read["cached"], true);
    assert_eq!(numbers(&read), numbers(&recomputed));
}

// A site's rail receptance table (the vehicle model's, seconds of work) is read back by a
// restarted service: `track_receptance_cached` and the same force density to the bit.
#[tokio::test]
async fn a_restarted_service_reads_a_rail_receptance_from_the_store() {
    let dir = temp_dir();
    let body = json!({"vehicle": {"preset": "freight"}, "speed_km_h": 80,
        "site": {"track": {"type": "slab"}, "band_averaging": "centre"}});
    let first: Value = service_on(dir.path())
        .await
        .post("/force-density/predict", &body)
        .await
        .json()
        .await
        .unwrap();
    assert_eq!(first["track_receptance_cached"], false);
    assert_eq!(entries(dir.path(), "rail_receptance").len(), 1);
    let restarted = service_on(dir.path()).await;
    let again: Value = restarted
        .post("/force-density/predict", &body)
        .await
        .json()
        .await
        .unwrap();
    assert_eq!(again["track_receptance_cached"], true);
    assert_eq!(again["force_density"], first["force_density"]);
    assert_eq!(again["track_receptance"], first["track_receptance"]);
    let hits = "tvi_model_store_hits_total{kind=\"rail_receptance\"}";
    assert_eq!(metric(&restarted, hits).await, 1.0);
}

// A site profile of `POST /tvi` (its TM_L, seconds of work) is read back by a restarted
// service: the same answer to the bit, and no second computation of it.
#[tokio::test]
async fn a_restarted_service_reads_a_site_profile_from_the_store() {
    let dir = temp_dir();
    let mut request = crate::helpers::example("tvi-site");
    request["site"]["band_averaging"] = json!("centre");
    let first_service = service_on(dir.path()).await;
    let first: Value = first_service.post_tvi(&request).await.json().await.unwrap();
    assert_eq!(entries(dir.path(), "site_profile").len(), 1);
    let restarted = service_on(dir.path()).await;
    let again: Value = restarted.post_tvi(&request).await.json().await.unwrap();
    assert_eq!(again, first);
    let hits = "tvi_model_store_hits_total{kind=\"site_profile\"}";
    assert_eq!(metric(&restarted, hits).await, 1.0);
}

#[test]
fn serve_help_names_the_persistent_cache_settings() {
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_tvi-service"))
        .args(["serve", "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8(output.stdout).unwrap();
    for flag in [
        "--cache-dir <CACHE_DIR>",
        "--no-persistent-cache",
        "--cache-dir-max-mib",
        "TVI_CACHE_DIR",
    ] {
        assert!(help.contains(flag), "{flag} missing from serve --help");
    }
}

/// The release binary serving on `port` with its store in `dir`, once `/readyz` answers.
async fn binary_on(dir: &Path, port: u16) -> std::process::Child {
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_tvi-service"))
        .args(["serve", "--listen", &format!("127.0.0.1:{port}")])
        .args(["--warm-vehicle-model", "false", "--cache-dir"])
        .arg(dir)
        .env("RUST_LOG", "warn")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let client = reqwest::Client::new();
    for _ in 0..500 {
        if let Ok(r) = client
            .get(format!("http://127.0.0.1:{port}/readyz"))
            .send()
            .await
            && r.status() == 200
        {
            return child;
        }
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    let _ = child.kill();
    let _ = child.wait();
    panic!("the service did not become ready");
}

/// The site of the `i`-th crash: one band, one distance, its own rail pad.
fn crash_site(i: usize) -> Value {
    json!({"track": {"type": "ballasted", "railpad_stiffness_n_m": 1e8 + 1e7 * i as f64},
        "distances_m": [16], "bands_hz": [40], "band_averaging": "centre"})
}

// A real crash: a service process is killed (SIGKILL: no shutdown, no flush) at staggered moments
// while it computes and stores the answers for new sites, the last one after its answer arrived.
// A service restarted on the directory finds no entry that fails its check and answers every site
// with the numbers of a service that keeps no store, from the store where the entry was whole.
#[tokio::test]
async fn a_service_killed_mid_write_leaves_only_whole_entries() {
    let dir = temp_dir();
    let kill_after_ms = [0u64, 2, 5, 10, 20, 40, 80, 160];
    let client = reqwest::Client::new();
    for (i, delay) in kill_after_ms.iter().chain([&u64::MAX]).enumerate() {
        let port = free_port();
        let mut child = binary_on(dir.path(), port).await;
        let request = client
            .post(format!("http://127.0.0.1:{port}/transfer-mobility/predict"))
            .json(&crash_site(i))
            .send();
        if *delay == u64::MAX {
            assert_eq!(request.await.unwrap().status(), 200);
        } else {
            let _ = tokio::time::timeout(Duration::from_millis(*delay), request).await;
        }
        child.kill().unwrap();
        child.wait().unwrap();
    }
    let restarted = service_on(dir.path()).await;
    let without_store = spawn_app().await;
    let mut from_store = 0;
    for i in 0..=kill_after_ms.len() {
        let response = restarted
            .post("/transfer-mobility/predict", &crash_site(i))
            .await;
        assert_eq!(response.status(), 200);
        let answer: Value = response.json().await.unwrap();
        let reference: Value = without_store
            .post("/transfer-mobility/predict", &crash_site(i))
            .await
            .json()
            .await
            .unwrap();
        assert_eq!(
            answer["transfer_mobilities"], reference["transfer_mobilities"],
            "site {i}"
        );
        assert_eq!(
            answer["track_receptance"], reference["track_receptance"],
            "site {i}"
        );
        from_store += usize::from(answer["cached"] == true);
    }
    // The site answered before its kill was stored whole.
    assert!(from_store >= 1, "{from_store} sites from the store");
    let errors = "tvi_model_store_errors_total{kind=\"prediction\"}";
    assert_eq!(
        metric(&restarted, errors).await,
        0.0,
        "an entry failed its check"
    );
}
