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
    let mut printed: Value = serde_json::from_slice(&output.stdout).unwrap();
    let app = crate::helpers::spawn_app_sharing_models().await;
    let mut served: Value = app.post("/levels", &body).await.json().await.unwrap();
    // Another test may have had the shared app compute this site first: the flag says so.
    for answer in [&mut printed, &mut served] {
        answer["situations"][0]
            .as_object_mut()
            .unwrap()
            .remove("line_transfer_mobility_cached");
    }
    assert_eq!(printed["situations"], served["situations"]);
    // B's force density is 3 dB above A's in every band: so are its levels.
    let b = &printed["situations"][0]["distances"][0]["vehicles"][1];
    assert!((b["delta_vibration_db"].as_f64().unwrap() - 3.0).abs() < 1e-9);
    let bad = run_with_input("levels", br#"{"vehicles": [], "situations": []}"#);
    assert!(!bad.status.success());
    let problem: Value = serde_json::from_slice(&bad.stderr).unwrap();
    assert_eq!(problem["errors"][0]["pointer"], "/vehicles");
}

#[test]
fn each_command_takes_only_its_own_flags() {
    let help = |args: &[&str]| {
        let output = binary().args(args).output().unwrap();
        String::from_utf8(output.stdout).unwrap()
    };
    let compute = help(&["compute", "--help"]);
    for own in ["--max-vehicles", "--pretty", "--csv"] {
        assert!(compute.contains(own), "compute --help lacks {own}");
    }
    for server in ["--listen", "--workers", "--api-keys", "--max-connections"] {
        assert!(!compute.contains(server), "compute --help lists {server}");
    }
    assert!(help(&["serve", "--help"]).contains("--listen"));
    // A server flag with another command is refused, not silently ignored.
    let mixed = binary()
        .args(["--workers", "3", "compute", "examples/tvi-request.json"])
        .output()
        .unwrap();
    assert!(!mixed.status.success());
}

#[test]
fn a_reader_that_stops_early_ends_the_command_quietly() {
    // `tvi-service openapi | head -c 10`: standard output closes after 10 bytes.
    let mut child = binary()
        .arg("openapi")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let mut first = [0u8; 10];
    std::io::Read::read_exact(&mut stdout, &mut first).unwrap();
    drop(stdout);
    let output = child.wait_with_output().unwrap();
    assert_eq!(&first, b"{\n  \"opena");
    assert!(output.status.success(), "exit status {:?}", output.status);
    assert!(
        !String::from_utf8_lossy(&output.stderr).contains("panicked"),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}

#[test]
fn compute_pretty_prints_on_request_and_prints_the_ranking_as_csv() {
    let compact = binary()
        .args(["compute", "examples/tvi-request.json"])
        .output()
        .unwrap();
    let pretty = binary()
        .args(["compute", "--pretty", "examples/tvi-request.json"])
        .output()
        .unwrap();
    // Piped, the answer is one line; with --pretty it is indented, and the same JSON.
    assert_eq!(String::from_utf8_lossy(&compact.stdout).lines().count(), 1);
    assert!(String::from_utf8_lossy(&pretty.stdout).lines().count() > 100);
    let compact: Value = serde_json::from_slice(&compact.stdout).unwrap();
    assert_eq!(
        compact,
        serde_json::from_slice::<Value>(&pretty.stdout).unwrap()
    );
    let csv = binary()
        .args(["compute", "--csv", "examples/tvi-request.json"])
        .output()
        .unwrap();
    let table = String::from_utf8(csv.stdout).unwrap();
    let lines: Vec<&str> = table.lines().collect();
    assert!(lines[0].starts_with("vehicle_id,label,tvi_1_db,tvi_2_dba,"));
    assert_eq!(lines.len(), 7, "{table}");
    // Each row carries the JSON answer's TVI_1, as the JSON writes it (compared within an ulp
    // or so: serde_json's default float parsing, used here, is not exact).
    for (row, vehicle) in lines[1..]
        .iter()
        .zip(compact["vehicles"].as_array().unwrap())
    {
        let fields: Vec<&str> = row.rsplitn(9, ',').collect();
        let tvi_1: f64 = fields[7].parse().unwrap();
        let json = vehicle["tvi"]["vibration_db"].as_f64().unwrap();
        assert!((tvi_1 - json).abs() < 1e-12, "{row}");
    }
}

// Multi-threaded: the blocking command must not stop the server that answers it.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn healthcheck_is_zero_for_a_ready_service_and_one_without_one() {
    let app = spawn_app().await;
    let address = app.address.to_string();
    let ready = binary()
        .args(["healthcheck", "--listen", &address])
        .output()
        .unwrap();
    assert!(
        ready.status.success(),
        "{}",
        String::from_utf8_lossy(&ready.stderr)
    );
    // Nothing listens on port 9 of loopback.
    let absent = binary()
        .args([
            "healthcheck",
            "--listen",
            "127.0.0.1:9",
            "--timeout-seconds",
            "1",
        ])
        .output()
        .unwrap();
    assert!(!absent.status.success());
    assert!(String::from_utf8_lossy(&absent.stderr).contains("not ready"));
}

/// A prediction of about a second: enough frequencies for the bar to be drawn a few times.
fn second_long_prediction() -> Value {
    serde_json::json!({"track": {"type": "ballasted"},
        "ground": {"s_wave_m_s": 190, "p_wave_m_s": 380, "density_kg_m3": 1800, "damping_ratio": 0.03},
        "distances_m": [16], "frequencies_per_band": 2})
}

// The model commands draw their progress on standard error when it is a terminal (here a
// pseudo-terminal made by util-linux `script`), and write nothing there otherwise.
#[test]
fn model_commands_show_their_progress_on_a_terminal_only() {
    let path = std::env::temp_dir().join(format!("tvi-progress-{}.json", std::process::id()));
    std::fs::write(&path, second_long_prediction().to_string()).unwrap();
    let piped = binary()
        .args(["predict", path.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(piped.status.success());
    assert!(
        piped.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&piped.stderr)
    );
    let command = format!(
        "{} predict {} > /dev/null",
        env!("CARGO_BIN_EXE_tvi-service"),
        path.display()
    );
    let on_terminal = Command::new("script")
        .args(["-q", "-e", "-f", "-c", &command, "/dev/null"])
        .env("TERM", "xterm")
        .output()
        .expect("util-linux `script` runs (Debian's bsdutils, an essential package)");
    std::fs::remove_file(&path).unwrap();
    assert!(on_terminal.status.success());
    let drawn = String::from_utf8_lossy(&on_terminal.stdout);
    assert!(drawn.contains("frequencies"), "{drawn:?}");
}

/// `compute` reads a CSV body as `POST /tvi` does: a `*.csv` file, or standard input with
/// `--csv-body`, with the query's options in `--query`.
#[tokio::test]
async fn compute_reads_a_csv_request() {
    let output = binary()
        .args(["compute", "examples/tvi-request.csv"])
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let printed: Value = serde_json::from_slice(&output.stdout).unwrap();
    let app = spawn_app().await;
    let served: Value = app
        .client
        .post(app.url("/tvi"))
        .header("content-type", "text/csv")
        .body(include_str!("../../examples/tvi-request.csv"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(printed, served);
    let csv = "vehicle_id,source,measurement,frequency_hz,level_db\nA,force_density,,0.8,60\nA,force_density,,1,60\n";
    let mut child = binary()
        .args([
            "compute",
            "--csv-body",
            "--query",
            "outside_bands=ignore&band_policy=common&detail=summary",
        ])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(csv.as_bytes())
        .unwrap();
    let output = child.wait_with_output().unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let summary: Value = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(summary["detail"], "summary");
    assert!(summary["notes"][0].as_str().unwrap().contains("0.8 Hz"));
    // A CSV option with a JSON body is refused, as the server refuses it.
    let refused = binary()
        .args([
            "compute",
            "--query",
            "outside_bands=ignore",
            "examples/tvi-request.json",
        ])
        .output()
        .unwrap();
    assert!(!refused.status.success());
    let problem: Value = serde_json::from_slice(&refused.stderr).unwrap();
    assert_eq!(problem["errors"][0]["pointer"], "/query/outside_bands");
}

#[test]
fn each_commands_help_shows_only_its_own_limits() {
    let help = |command: &str| {
        let output = binary().args([command, "--help"]).output().unwrap();
        String::from_utf8(output.stdout).unwrap()
    };
    let compute = help("compute");
    for own in [
        "--max-vehicles",
        "--max-measurements",
        "--csv-body",
        "--query",
    ] {
        assert!(compute.contains(own), "compute --help lacks {own}");
    }
    for other in [
        "--max-level-situations",
        "--max-level-distances",
        "POST /levels",
    ] {
        assert!(!compute.contains(other), "compute --help lists {other}");
    }
    let levels = help("levels");
    for own in ["--max-level-situations", "--max-level-distances"] {
        assert!(levels.contains(own), "levels --help lacks {own}");
    }
    for other in ["--max-vehicles", "--max-measurements", "POST /tvi"] {
        assert!(!levels.contains(other), "levels --help lists {other}");
    }
}

/// `--pretty` indents the answer and keeps its keys in the order the server writes them.
#[test]
fn compute_pretty_keeps_the_answers_key_order() {
    let run = |pretty: bool| {
        let mut command = binary();
        command.arg("compute");
        if pretty {
            command.arg("--pretty");
        }
        let output = command.arg("examples/tvi-request.json").output().unwrap();
        String::from_utf8(output.stdout).unwrap()
    };
    let (compact, pretty) = (run(false), run(true));
    assert!(pretty.lines().count() > 100);
    // Indenting adds whitespace between tokens only: without any, both are the same text.
    let squeezed = |text: &str| text.split_whitespace().collect::<String>();
    assert_eq!(squeezed(&compact), squeezed(&pretty));
}
