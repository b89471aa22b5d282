//! The model at interactive speed, measured against the release binary over loopback:
//! time from process start to `/readyz` 200, and the paper's Table 6 (`POST /levels`) and
//! Table 5 (`POST /studies/robustness`) examples cold (a fresh process, nothing computed, the
//! vehicle model's warm-up off so that the request computes every site itself), warm (the same
//! request again) and after a restart on the same persistent cache directory. Each figure is
//! the client's wall-clock time and the server's own CPU time for the request.
//!
//! Run through `scripts/model-speed.sh`. `MODEL_SPEED_BINARIES` (comma-separated) compares
//! several builds side by side in one run, e.g. a build of the commit before a change; a binary
//! without `--cache-dir` is run without the persistent rows. `MODEL_SPEED_STARTS` (default 9)
//! sets how many starts are timed.

mod support;

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use support::Server;

const PORT: u16 = 18290;

/// The median, minimum and maximum of `values` (seconds) as "median (min–max)".
fn spread(mut values: Vec<f64>) -> String {
    values.sort_by(f64::total_cmp);
    format!(
        "{:.3} ({:.3}–{:.3})",
        values[values.len() / 2],
        values[0],
        values[values.len() - 1]
    )
}

/// Seconds from spawning `binary` to the first 200 of `/readyz`, polled every 2 ms.
async fn start_to_ready(binary: &str, client: &reqwest::Client) -> f64 {
    let listen = format!("127.0.0.1:{PORT}");
    let started = Instant::now();
    let mut child = Command::new(binary)
        .args(["--listen", &listen, "--warm-vehicle-model", "false"])
        .args(persistent_cache_off(binary))
        .env("RUST_LOG", "warn")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("the binary runs");
    let ready = loop {
        if let Ok(r) = client.get(format!("http://{listen}/readyz")).send().await
            && r.status() == 200
        {
            break started.elapsed().as_secs_f64();
        }
        assert!(started.elapsed() < Duration::from_secs(60), "not ready");
        tokio::time::sleep(Duration::from_millis(2)).await;
    };
    let _ = child.kill();
    let _ = child.wait();
    ready
}

/// Whether `binary` has a persistent model cache (`--cache-dir`), from its help.
fn has_persistent_cache(binary: &str) -> bool {
    Command::new(binary)
        .args(["serve", "--help"])
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).contains("--cache-dir"))
}

fn persistent_cache_off(binary: &str) -> Vec<&'static str> {
    if has_persistent_cache(binary) {
        vec!["--no-persistent-cache"]
    } else {
        vec![]
    }
}

/// Client wall-clock and server CPU seconds of one request; the answer must be 200.
async fn timed(server: &Server, client: &reqwest::Client, path: &str, body: &str) -> (f64, f64) {
    let cpu_before = server.cpu_seconds();
    let started = Instant::now();
    let response = client
        .post(format!("{}{path}", server.url))
        .header("content-type", "application/json")
        .timeout(Duration::from_secs(600))
        .body(body.to_string())
        .send()
        .await
        .unwrap();
    let status = response.status();
    let text = response.text().await.unwrap();
    assert_eq!(status, 200, "{path}: {}", &text[..text.len().min(400)]);
    (
        started.elapsed().as_secs_f64(),
        server.cpu_seconds() - cpu_before,
    )
}

fn row(binary: &str, what: &str, (wall, cpu): (f64, f64)) {
    println!("| `{binary}` | {what} | {wall:.3} | {cpu:.3} |");
}

/// The paper's examples cold, warm and, with a persistent cache, after a restart on it.
async fn examples(binary: &str, client: &reqwest::Client) {
    let cases = [
        (
            "Table 6, `POST /levels`",
            "/levels",
            include_str!("../examples/paper-table-6.json"),
        ),
        (
            "Table 5, `POST /studies/robustness`",
            "/studies/robustness",
            include_str!("../examples/paper-table-5.json"),
        ),
    ];
    let persistent = has_persistent_cache(binary);
    for (name, path, body) in cases {
        let directory = std::env::temp_dir().join(format!(
            "tvi-model-speed-{}-{}",
            std::process::id(),
            path.replace('/', "_")
        ));
        let _ = std::fs::remove_dir_all(&directory);
        let cache_dir = directory.to_string_lossy().into_owned();
        let mut args = vec!["--warm-vehicle-model", "false"];
        if persistent {
            args.extend(["--cache-dir", &cache_dir]);
        }
        let server = Server::start_binary(binary, PORT, &args).await;
        row(
            binary,
            &format!("{name}, cold"),
            timed(&server, client, path, body).await,
        );
        row(
            binary,
            &format!("{name}, warm"),
            timed(&server, client, path, body).await,
        );
        drop(server);
        if persistent {
            let server = Server::start_binary(binary, PORT, &args).await;
            row(
                binary,
                &format!("{name}, restarted on its cache directory"),
                timed(&server, client, path, body).await,
            );
        }
        let _ = std::fs::remove_dir_all(&directory);
    }
}

#[tokio::main(flavor = "current_thread")]
async fn main() {
    let binaries = std::env::var("MODEL_SPEED_BINARIES")
        .unwrap_or_else(|_| "target/release/tvi-service".into());
    let starts: usize = std::env::var("MODEL_SPEED_STARTS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(9);
    let client = reqwest::Client::new();
    println!(
        "# model speed; {}",
        String::from_utf8_lossy(&Command::new("date").arg("-u").output().unwrap().stdout).trim()
    );
    println!("\n| binary | start to `/readyz` 200, s: median (min–max) of {starts} |");
    println!("|---|---:|");
    for binary in binaries.split(',') {
        let mut times = Vec::new();
        for _ in 0..starts {
            times.push(start_to_ready(binary, &client).await);
        }
        println!("| `{binary}` | {} |", spread(times));
    }
    println!("\n| binary | request | wall-clock s | server CPU s |");
    println!("|---|---|---:|---:|");
    for binary in binaries.split(',') {
        examples(binary, &client).await;
    }
}
