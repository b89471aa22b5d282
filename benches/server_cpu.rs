//! Server CPU per request of `POST /tvi` against two floors that move the same bytes with no
//! domain work (parse the body into a `serde_json::Value`, serialise the held `/tvi` answer for
//! it):
//!
//! - `POST /_echo` of the service itself (feature `bench-echo`), through all its layers: what
//!   the domain work and the worker pool's hand-off cost;
//! - a bare axum router in a process of its own (this bench's executable, run with
//!   `--bare-floor`): one route, no layers: what the service's layers cost besides; and the same
//!   router served by the service's connection layer (`--connection-layer`), which tells that
//!   layer's share apart.
//!
//! Measured as each server process's own CPU time (`/proc/PID/stat`), rounds interleaved, so
//! that the client's share of the two cores does not enter. Run through `scripts/server-cpu.sh`.
//! `CPU_ROUNDS` (default 3) and `CPU_SECONDS` (server CPU per measurement, default 1.5) set the
//! length; `CPU_BASELINE_BINARY` names another build (an earlier commit's, with `bench-echo`) to
//! measure in the same rounds, before and after side by side.

mod support;

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use support::{Server, many_vehicles_request};

mod bare_floor {
    //! The bare floor: an axum 0.8 router with the one measured route and no layers.

    use std::sync::{Arc, Mutex};
    use std::time::Duration;

    use axum::body::Bytes;
    use axum::http::{StatusCode, header};
    use axum::response::IntoResponse;
    use axum::routing::{get, post, put};

    /// The answer `POST /bare` serialises, as `/_echo` holds it: a `Value`.
    static ANSWER: Mutex<Option<Arc<serde_json::Value>>> = Mutex::new(None);

    /// `POST /bare`: the body parsed into a `Value`, the held answer serialised.
    async fn bare(body: Bytes) -> impl IntoResponse {
        let Ok(_request) = serde_json::from_slice::<serde_json::Value>(&body) else {
            return (StatusCode::BAD_REQUEST, Vec::new()).into_response();
        };
        let answer = ANSWER.lock().unwrap().clone();
        let Some(answer) = answer else {
            return (StatusCode::CONFLICT, Vec::new()).into_response();
        };
        let json = serde_json::to_vec(answer.as_ref()).unwrap();
        ([(header::CONTENT_TYPE, "application/json")], json).into_response()
    }

    /// `PUT /_answer`: the answer to hold (outside the measurement).
    async fn hold(body: Bytes) -> StatusCode {
        match serde_json::from_slice(&body) {
            Ok(value) => {
                *ANSWER.lock().unwrap() = Some(Arc::new(value));
                StatusCode::NO_CONTENT
            }
            Err(_) => StatusCode::BAD_REQUEST,
        }
    }

    /// Serves the bare floor on `listen` until killed: with axum's own server, or with the
    /// service's connection layer (`src/machinery/server/`, its default limits), which tells
    /// what that layer costs apart from the router's layers.
    pub async fn serve(listen: &str, service_connections: bool) {
        let router = axum::Router::new()
            .route("/bare", post(bare))
            .route("/_answer", put(hold))
            .route("/readyz", get(|| async { StatusCode::OK }))
            // Not a layer on the way: axum's default 2 MB cap on a body, lifted for the large
            // requests and answers.
            .layer(axum::extract::DefaultBodyLimit::disable());
        let listener = tokio::net::TcpListener::bind(listen).await.unwrap();
        if !service_connections {
            axum::serve(listener, router).await.unwrap();
            return;
        }
        let defaults = tvi_service::startup::configuration::ServeSettings::default();
        let limits = tvi_service::machinery::server::ConnectionLimits {
            max_connections: 1024,
            header_read_timeout: Duration::from_secs_f64(defaults.header_read_timeout_seconds),
            idle_timeout: Duration::from_secs_f64(defaults.idle_timeout_seconds),
            write_timeout: Duration::from_secs_f64(defaults.write_timeout_seconds),
            http2: false,
        };
        let never = std::future::pending::<Option<Duration>>();
        tvi_service::machinery::server::serve(listener, router, limits, never)
            .await
            .unwrap();
    }
}

/// Keep-alive connections sending at once: enough to keep both server cores busy.
const CLIENTS: usize = 4;

/// Slices of each measurement, taken in turns by the servers.
const CHUNKS: usize = 8;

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
    let args: Vec<String> = std::env::args().collect();
    if args.iter().any(|a| a == "--bare-floor") {
        let listen = args
            .iter()
            .skip_while(|a| *a != "--listen")
            .nth(1)
            .expect("--listen ADDRESS");
        bare_floor::serve(listen, args.iter().any(|a| a == "--connection-layer")).await;
        return;
    }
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
    // The build under test, and another one (an earlier commit's) measured in the same rounds.
    let mut builds = vec![("now", Server::start(18190, quiet).await)];
    if let Ok(baseline) = std::env::var("CPU_BASELINE_BINARY") {
        let args = ["--no-persistent-cache", quiet[0], quiet[1]];
        builds.insert(
            0,
            (
                "before",
                Server::start_binary(&baseline, 18193, &args).await,
            ),
        );
    }
    let this_bench = std::env::current_exe().unwrap();
    let bare = Server::start_binary(this_bench.to_str().unwrap(), 18192, &["--bare-floor"]).await;
    let bare_connections = Server::start_binary(
        this_bench.to_str().unwrap(),
        18194,
        &["--bare-floor", "--connection-layer"],
    )
    .await;
    let client = reqwest::Client::new();
    println!(
        "\n| request | round | build | `/tvi` ms | `/_echo` ms | bare axum ms | bare, service's connections ms | `/_echo` ÷ `/tvi` | bare ÷ `/tvi` |"
    );
    println!("|---|---:|---|---:|---:|---:|---:|---:|---:|");
    for (name, body) in &bodies {
        // Warm-up, which also holds the floors' answer; the count is sized from /tvi's cost over
        // enough requests for the CPU clock's ticks (10 ms) not to matter.
        for (_, server) in &builds {
            cpu_per_request(server, &client, "/_echo", body, 2).await;
        }
        let answer: axum::body::Bytes = client
            .post(format!("{}/tvi", builds[0].1.url))
            .header("content-type", "application/json")
            .body(body.as_ref().clone())
            .send()
            .await
            .unwrap()
            .bytes()
            .await
            .unwrap();
        let held = client
            .put(format!("{}/_answer", bare.url))
            .body(answer.clone())
            .send()
            .await
            .unwrap();
        assert_eq!(held.status(), 204);
        let held = client
            .put(format!("{}/_answer", bare_connections.url))
            .body(answer)
            .send()
            .await
            .unwrap();
        assert_eq!(held.status(), 204);
        cpu_per_request(&bare, &client, "/bare", body, 2).await;
        cpu_per_request(&bare_connections, &client, "/bare", body, 2).await;
        let mut warm_count = 2;
        let per_request = loop {
            let server = &builds[0].1;
            let per_request = cpu_per_request(server, &client, "/tvi", body, warm_count).await;
            if per_request * warm_count as f64 >= 0.2 {
                break per_request;
            }
            warm_count *= 2;
        };
        let count = ((seconds_per_measurement / per_request) as usize).clamp(CHUNKS, 50_000);
        let mut ratios = vec![(Vec::new(), Vec::new()); builds.len()];
        let chunk = (count / CHUNKS).max(1);
        for round in 1..=rounds {
            // Every server's requests in CHUNKS slices, taking turns slice by slice, so that the
            // shared machine's changes of pace fall on all of them alike; the builds also take
            // turns going first.
            let mut order: Vec<usize> = (0..builds.len()).collect();
            order.rotate_left(round % builds.len());
            let (mut floor, mut floor_connections) = (0.0, 0.0);
            let mut per_build = vec![(0.0, 0.0); builds.len()];
            for _ in 0..CHUNKS {
                floor +=
                    cpu_per_request(&bare, &client, "/bare", body, chunk).await / CHUNKS as f64;
                floor_connections +=
                    cpu_per_request(&bare_connections, &client, "/bare", body, chunk).await
                        / CHUNKS as f64;
                for &b in &order {
                    let server = &builds[b].1;
                    let tvi = cpu_per_request(server, &client, "/tvi", body, chunk).await;
                    let echo = cpu_per_request(server, &client, "/_echo", body, chunk).await;
                    per_build[b].0 += tvi / CHUNKS as f64;
                    per_build[b].1 += echo / CHUNKS as f64;
                }
            }
            for &b in &order {
                let (build, (tvi, echo)) = (builds[b].0, per_build[b]);
                let (echo_ratios, bare_ratios) = &mut ratios[b];
                echo_ratios.push(echo / tvi);
                bare_ratios.push(floor / tvi);
                println!(
                    "| {name} ({} requests) | {round} | {build} | {:.3} | {:.3} | {:.3} | {:.3} | {:.2} | {:.2} |",
                    chunk * CHUNKS,
                    tvi * 1e3,
                    echo * 1e3,
                    floor * 1e3,
                    floor_connections * 1e3,
                    echo / tvi,
                    floor / tvi
                );
            }
        }
        let median = |ratios: &mut Vec<f64>| {
            ratios.sort_by(f64::total_cmp);
            ratios[ratios.len() / 2]
        };
        for ((build, _), (echo_ratios, bare_ratios)) in builds.iter().zip(&mut ratios) {
            println!(
                "| {name} | median | {build} | | | | | **{:.2}** | **{:.2}** |",
                median(echo_ratios),
                median(bare_ratios)
            );
        }
    }
    drop((bare, bare_connections));
    drop(builds);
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
