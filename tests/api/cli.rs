//! The `compute` command: the server's code path without a server.

use std::io::Write;
use std::process::{Command, Stdio};

use serde_json::Value;

use crate::helpers::{example_request, spawn_app};

fn binary() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tvi-service"))
}

/// Runs `tvi-service <command>` with `input` on standard input.
fn run_with_input(command: &str, input: &[u8]) -> std::process::Output {
    let mut child = binary()
        .arg(command)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(input).unwrap();
    child.wait_with_output().unwrap()
}

#[tokio::test]
async fn compute_prints_what_the_server_answers() {
    let output = binary()
        .args(["compute", "examples/tvi-request.json"])
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let printed: Value = serde_json::from_slice(&output.stdout).unwrap();
    let app = spawn_app().await;
    let served: Value = app.post_tvi(&example_request()).await.json().await.unwrap();
    assert_eq!(printed, served);
}

#[test]
fn compute_reads_standard_input_and_fails_with_the_problem_on_stderr() {
    let output = run_with_input("compute", br#"{"vehicles": []}"#);
    assert!(!output.status.success());
    assert!(output.stdout.is_empty());
    let problem: Value = serde_json::from_slice(&output.stderr).unwrap();
    assert_eq!(problem["status"], 422);
    assert_eq!(problem["errors"][0]["pointer"], "/vehicles");
}

#[test]
fn help_lists_the_settings_and_their_variables() {
    let output = binary().arg("--help").output().unwrap();
    let help = String::from_utf8(output.stdout).unwrap();
    for setting in [
        "--listen",
        "TVI_LISTEN",
        "--workers",
        "--queue-capacity",
        "--max-body-bytes",
        "--max-vehicles",
        "--max-measurements",
        "--request-timeout-seconds",
        "--shutdown-grace-seconds",
        "--api-keys",
        "TVI_API_KEYS_FILE",
        "--cors-allow-origins",
        "compute",
    ] {
        assert!(help.contains(setting), "{setting} missing from --help");
    }
}

// `predict` is the same computation as `POST /transfer-mobility/predict`.
#[tokio::test]
async fn predict_prints_what_the_server_answers() {
    let request = serde_json::json!({"track": {"type": "slab"}, "distances_m": [8, 16],
        "bands_hz": [5, 50], "band_averaging": "centre"});
    let output = run_with_input("predict", request.to_string().as_bytes());
    assert!(output.status.success());
    let printed: Value = serde_json::from_slice(&output.stdout).unwrap();
    let app = spawn_app().await;
    let served: Value = app
        .client
        .post(app.url("/transfer-mobility/predict"))
        .json(&request)
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    for field in ["transfer_mobilities", "track_receptance", "parameters_used"] {
        assert_eq!(printed[field], served[field], "{field}");
    }
}

#[tokio::test]
async fn force_density_prints_the_servers_prediction() {
    let output = binary()
        .args(["force-density", "examples/force-density-intercity.json"])
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let printed: Value = serde_json::from_slice(&output.stdout).unwrap();
    let app = crate::helpers::spawn_app_sharing_models().await;
    let served: Value = app
        .post(
            "/force-density/predict",
            &crate::helpers::example("force-density-intercity"),
        )
        .await
        .json()
        .await
        .unwrap();
    for field in [
        "force_density",
        "axle_forces",
        "parameters_used",
        "model_version",
    ] {
        assert_eq!(printed[field], served[field], "{field}");
    }
    let bad = run_with_input("force-density", br#"{"speed_km_h": -3}"#);
    assert!(!bad.status.success());
    let problem: Value = serde_json::from_slice(&bad.stderr).unwrap();
    assert_eq!(problem["errors"][0]["pointer"], "/speed_km_h");
}

#[tokio::test]
async fn levels_prints_the_servers_building_levels() {
    let body = serde_json::json!({
        "vehicles": [crate::helpers::vehicle("A", 60.0), crate::helpers::vehicle("B", 63.0)],
        "situations": [{"id": "X", "site": {"track": {"type": "none"}, "band_averaging": "centre"},
                        "distances_m": [12], "building": "concrete-floors-fe-25"}]
    });
    let output = run_with_input("levels", body.to_string().as_bytes());
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let printed: Value = serde_json::from_slice(&output.stdout).unwrap();
    let app = crate::helpers::spawn_app_sharing_models().await;
    let served: Value = app.post("/levels", &body).await.json().await.unwrap();
    assert_eq!(printed["situations"], served["situations"]);
    // B's force density is 3 dB above A's in every band: so are its levels.
    let b = &printed["situations"][0]["distances"][0]["vehicles"][1];
    assert!((b["delta_vibration_db"].as_f64().unwrap() - 3.0).abs() < 1e-9);
    let bad = run_with_input("levels", br#"{"vehicles": [], "situations": []}"#);
    assert!(!bad.status.success());
    let problem: Value = serde_json::from_slice(&bad.stderr).unwrap();
    assert_eq!(problem["errors"][0]["pointer"], "/vehicles");
}
