//! Server CPU per request of `POST /tvi` against its fair floor `POST /_echo` (parse the body into
//! a `serde_json::Value`, serialise the held `/tvi` answer for it: the same bytes in and out, no
//! domain work), measured as the server process's own CPU time (`/proc/PID/stat`), rounds
//! interleaved, so that the client's share of the two cores does not enter. Run through
//! `scripts/server-cpu.sh`. `CPU_ROUNDS` (default 3) and `CPU_SECONDS` (server CPU per
//! measurement, default 1.5) set the length.

mod support;

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use support::{Server, many_vehicles_request};

/// Keep-alive connections sending at once: enough to keep both server cores busy.
const CLIENTS: usize = 4;

/// Sends `count` requests over `CLIENTS` connections; every answer must be 200.
async fn send(client: &reqwest::Client, url: &str, body: &Arc<Vec<u8>>, count: usize) {
    let next = Arc::new(AtomicUsize::new(0));
    let tasks: Vec<_> = (0..CLIENTS)
        .map(|_| {
            let (client, url, body, next) =
                (client.clone(), url.to_string(), body.clone(), next.clone());
            tokio::spawn(async move {
                while next.fetch_add(1, Ordering::Relaxed) < count {
                    let response = client
                        .post(&url)
                        .header("content-type", "application/json")
                        .body(body.as_ref().clone())
                        .send()
                        .await
                        .unwrap();
                    assert_eq!(response.status(), 200, "{url}");
                    response.bytes().await.unwrap();
                }
            })
        })
        .collect();
    for task in tasks {
        task.await.unwrap();
    }
}

/// Server CPU seconds per request for `count` requests.
async fn cpu_per_request(
    server: &Server,
    client: &reqwest::Client,
    route: &str,
    body: &Arc<Vec<u8>>,
    count: usize,
) -> f64 {
    let url = format!("{}{route}", server.url);
    let before = server.cpu_seconds();
    send(client, &url, body, count).await;
    (server.cpu_seconds() - before) / count as f64
}

#[tokio::main(flavor = "multi_thread", worker_threads = 2)]
async fn main() {
    let env = |name: &str, default: f64| {
        std::env::var(name)
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(default)
    };
    let rounds = env("CPU_ROUNDS", 3.0) as usize;
    let seconds_per_measurement = env("CPU_SECONDS", 1.5);
    let bodies = [
        (
            "README example (6 vehicles)",
            Arc::new(include_bytes!("../examples/tvi-request.json").to_vec()),
        ),
        ("1,000 vehicles", Arc::new(many_vehicles_request(1_000))),
        ("10,000 vehicles", Arc::new(many_vehicles_request(10_000))),
    ];
    println!(
        "# server CPU per request, {rounds} interleaved rounds, {CLIENTS} keep-alive clients; {}",
        String::from_utf8_lossy(
            &std::process::Command::new("date")
                .arg("-u")
                .output()
                .unwrap()
                .stdout
        )
        .trim()
    );
    // No vehicle-model warm-up in the background: it would be counted as request CPU.
    let quiet: &[&str] = &["--warm-vehicle-model", "false"];
    let server = Server::start(18190, quiet).await;
    let client = reqwest::Client::new();
    println!("\n| request | round | `/tvi` ms | floor `/_echo` ms | floor ÷ `/tvi` |");
    println!("|---|---:|---:|---:|---:|");
    for (name, body) in &bodies {
        // Warm-up, which also holds the floor's answer; the count is sized from /tvi's cost over
        // enough requests for the CPU clock's ticks (10 ms) not to matter.
        cpu_per_request(&server, &client, "/_echo", body, 2).await;
        let mut warm_count = 2;
        let per_request = loop {
            let per_request = cpu_per_request(&server, &client, "/tvi", body, warm_count).await;
            if per_request * warm_count as f64 >= 0.2 {
                break per_request;
            }
            warm_count *= 2;
        };
        let count = ((seconds_per_measurement / per_request) as usize).clamp(4, 50_000);
        let mut ratios = Vec::new();
        for round in 1..=rounds {
            let tvi = cpu_per_request(&server, &client, "/tvi", body, count).await;
            let floor = cpu_per_request(&server, &client, "/_echo", body, count).await;
            ratios.push(floor / tvi);
            println!(
                "| {name} ({count} requests) | {round} | {:.3} | {:.3} | {:.2} |",
                tvi * 1e3,
                floor * 1e3,
                floor / tvi
            );
        }
        ratios.sort_by(f64::total_cmp);
        println!(
            "| {name} | median | | | **{:.2}** |",
            ratios[ratios.len() / 2]
        );
    }
    drop(server);
    // Peak memory of one large answer, on a fresh server (the runs above hold several at once).
    let (name, body) = &bodies[2];
    for detail in ["full", "summary"] {
        let server = Server::start(18191, quiet).await;
        let before = server.peak_rss_mib();
        let url = format!("/tvi?detail={detail}");
        cpu_per_request(&server, &client, &url, body, 1).await;
        println!(
            "\n{name}, `?detail={detail}`, one request on a fresh server: peak RSS {before:.0} MiB \
             before, {:.0} MiB after",
            server.peak_rss_mib()
        );
    }
}
