//! Load, overload and shutdown-under-load tests of the release binary on loopback, bounded in
//! time. Run through `scripts/load-test.sh` (which builds the binary with the `bench-echo`
//! baseline route); figures go to BENCHMARKS.md and RELIABILITY.md.
//!
//! Every scenario runs a fixed number of concurrent clients for a fixed time; latencies are
//! recorded per status, so that the accepted requests' percentiles are not diluted by fast 503s.

mod support;

use std::collections::BTreeMap;
use std::process::Command;
use std::sync::Arc;
use std::time::{Duration, Instant};

use support::{Server, many_vehicles_request};
use tokio::sync::Mutex;

#[derive(Default)]
struct Stats {
    latencies_ms: BTreeMap<u16, Vec<f64>>,
    connect_errors: u64,
    other_errors: u64,
}

impl Stats {
    fn count(&self, status: u16) -> usize {
        self.latencies_ms.get(&status).map_or(0, Vec::len)
    }
    fn percentile(&self, status: u16, p: f64) -> f64 {
        let Some(values) = self.latencies_ms.get(&status) else {
            return f64::NAN;
        };
        let mut sorted = values.clone();
        sorted.sort_by(f64::total_cmp);
        sorted[((sorted.len() as f64 - 1.0) * p).round() as usize]
    }
}

/// `clients` concurrent loops POSTing `body` to `url` for `duration`.
async fn run(
    url: &str,
    body: Arc<Vec<u8>>,
    clients: usize,
    duration: Duration,
    keep_alive: bool,
) -> (Stats, f64) {
    let client = if keep_alive {
        reqwest::Client::new()
    } else {
        reqwest::Client::builder()
            .pool_max_idle_per_host(0)
            .build()
            .unwrap()
    };
    let stats = Arc::new(Mutex::new(Stats::default()));
    let started = Instant::now();
    let tasks: Vec<_> = (0..clients)
        .map(|_| {
            let (client, url, body, stats) =
                (client.clone(), url.to_string(), body.clone(), stats.clone());
            tokio::spawn(async move {
                let mut local = Stats::default();
                while started.elapsed() < duration {
                    let sent = Instant::now();
                    let result = client
                        .post(&url)
                        .header("content-type", "application/json")
                        .body(body.as_ref().clone())
                        .send()
                        .await;
                    match result {
                        Ok(response) => {
                            let status = response.status().as_u16();
                            let _ = response.bytes().await;
                            local
                                .latencies_ms
                                .entry(status)
                                .or_default()
                                .push(sent.elapsed().as_secs_f64() * 1e3);
                        }
                        Err(error) if error.is_connect() => {
                            local.connect_errors += 1;
                            tokio::time::sleep(Duration::from_millis(5)).await;
                        }
                        Err(_) => local.other_errors += 1,
                    }
                }
                let mut all = stats.lock().await;
                for (status, values) in local.latencies_ms {
                    all.latencies_ms.entry(status).or_default().extend(values);
                }
                all.connect_errors += local.connect_errors;
                all.other_errors += local.other_errors;
            })
        })
        .collect();
    for task in tasks {
        task.await.unwrap();
    }
    let elapsed = started.elapsed().as_secs_f64();
    let stats = Arc::try_unwrap(stats).ok().unwrap().into_inner();
    (stats, elapsed)
}

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

#[tokio::main(flavor = "multi_thread", worker_threads = 2)]
async fn main() {
    let seconds: u64 = std::env::var("LOAD_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    let repeats: usize = std::env::var("LOAD_REPEATS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    let duration = Duration::from_secs(seconds);
    let small = Arc::new(include_bytes!("../examples/tvi-request.json").to_vec());
    let large = Arc::new(many_vehicles_request(1000));
    println!(
        "# load test: {seconds} s per run, {repeats} runs, medians; 2-core machine, client and server share it"
    );
    println!(
        "date: {}",
        String::from_utf8_lossy(&Command::new("date").arg("-u").output().unwrap().stdout).trim()
    );

    println!("\n## Throughput and latency, 16 clients, keep-alive\n");
    println!("| request | route | requests/s | p50 ms | p90 ms | p99 ms | non-200 |");
    println!("|---|---|---|---|---|---|---|");
    let server = Server::start(18090, &[]).await;
    for (name, body) in [
        ("small (6 vehicles)", &small),
        ("large (1000 vehicles)", &large),
    ] {
        let mut ratios = Vec::new();
        let mut rows = Vec::new();
        for route in ["/tvi", "/_echo"] {
            let (mut rps, mut p50, mut p90, mut p99, mut non_ok) =
                (vec![], vec![], vec![], vec![], 0);
            for _ in 0..repeats {
                let (stats, elapsed) = run(
                    &format!("{}{route}", server.url),
                    body.clone(),
                    16,
                    duration,
                    true,
                )
                .await;
                rps.push(stats.count(200) as f64 / elapsed);
                p50.push(stats.percentile(200, 0.5));
                p90.push(stats.percentile(200, 0.9));
                p99.push(stats.percentile(200, 0.99));
                non_ok += stats
                    .latencies_ms
                    .iter()
                    .filter(|(s, _)| **s != 200)
                    .map(|(_, v)| v.len())
                    .sum::<usize>()
                    + (stats.connect_errors + stats.other_errors) as usize;
            }
            let rps = median(rps);
            ratios.push(rps);
            rows.push(format!(
                "| {name} | `{route}` | {rps:.0} | {:.2} | {:.2} | {:.2} | {non_ok} |",
                median(p50),
                median(p90),
                median(p99)
            ));
        }
        for row in rows {
            println!("{row}");
        }
        println!(
            "| {name} | ratio `/_echo` ÷ `/tvi` | {:.2} | | | | |",
            ratios[1] / ratios[0]
        );
    }
    println!(
        "\npeak RSS after the throughput runs: {:.1} MiB",
        server.peak_rss_mib()
    );
    drop(server);

    println!("\n## Overload: 256 clients against 2 workers and a queue of 8, large requests\n");
    println!(
        "| run | 200/s | 503/s | accepted p50 ms | accepted p99 ms | 503 p99 ms | errors | peak RSS MiB |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let server = Server::start(18091, &["--workers", "2", "--queue-capacity", "8"]).await;
    for run_index in 0..repeats {
        let (stats, elapsed) = run(
            &format!("{}/tvi", server.url),
            large.clone(),
            256,
            duration,
            true,
        )
        .await;
        println!(
            "| {} | {:.0} | {:.0} | {:.1} | {:.1} | {:.2} | {} | {:.1} |",
            run_index + 1,
            stats.count(200) as f64 / elapsed,
            stats.count(503) as f64 / elapsed,
            stats.percentile(200, 0.5),
            stats.percentile(200, 0.99),
            stats.percentile(503, 0.99),
            stats.connect_errors + stats.other_errors,
            server.peak_rss_mib()
        );
    }
    drop(server);

    println!(
        "\n## Shutdown under load: 64 clients, no keep-alive, SIGTERM after 2 s of a 5 s run\n"
    );
    println!(
        "| run | completed 200 | completed other | refused (connect) | lost (accepted, no answer) | exit status | drain s |"
    );
    println!("|---|---|---|---|---|---|---|");
    for run_index in 0..repeats {
        let mut server = Server::start(18092 + run_index as u16, &[]).await;
        let url = format!("{}/tvi", server.url);
        let load = tokio::spawn(run_leak(url, large.clone()));
        tokio::time::sleep(Duration::from_secs(2)).await;
        let signalled = Instant::now();
        server.terminate();
        let status = tokio::task::spawn_blocking(move || {
            let status = server.child.wait().unwrap();
            (status, signalled.elapsed().as_secs_f64(), server)
        })
        .await
        .unwrap();
        let (stats, _) = load.await.unwrap();
        let completed_other: usize = stats
            .latencies_ms
            .iter()
            .filter(|(s, _)| **s != 200)
            .map(|(_, v)| v.len())
            .sum();
        println!(
            "| {} | {} | {} | {} | {} | {} | {:.2} |",
            run_index + 1,
            stats.count(200),
            completed_other,
            stats.connect_errors,
            stats.other_errors,
            status.0,
            status.1
        );
    }
}

async fn run_leak(url: String, body: Arc<Vec<u8>>) -> (Stats, f64) {
    run(&url, body, 64, Duration::from_secs(5), false).await
}
