//! Replicas sharing a real Valkey/Redis server (`--cache-url`): service processes of the release
//! binary and a server process of Debian's `valkey-server` or `redis-server`, each test with its
//! own, so that either can be killed for real (SIGKILL) mid-run.
//!
//! `.ci/run` installs the server and sets `TVI_REQUIRE_VALKEY=1`: then a missing server fails
//! these tests instead of skipping them.

use std::io::{Read, Write};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::{Value, json};

use crate::held::Hold;
use crate::helpers::free_port;

/// The server binary: `TVI_VALKEY_SERVER`, else `valkey-server` or `redis-server` on the PATH.
fn server_binary() -> Option<String> {
    if let Ok(path) = std::env::var("TVI_VALKEY_SERVER") {
        return Some(path);
    }
    ["valkey-server", "redis-server"]
        .into_iter()
        .find_map(|name| {
            std::env::var_os("PATH").and_then(|paths| {
                std::env::split_paths(&paths)
                    .map(|dir| dir.join(name))
                    .find(|path| path.is_file())
                    .map(|path| path.display().to_string())
            })
        })
}

/// The server binary, or `None` (the test skips) when there is none and CI does not require it.
fn require_server() -> Option<String> {
    let found = server_binary();
    if found.is_none() {
        assert!(
            std::env::var_os("TVI_REQUIRE_VALKEY").is_none(),
            "TVI_REQUIRE_VALKEY is set but neither valkey-server nor redis-server is installed"
        );
        eprintln!("skipped: no valkey-server or redis-server (apt-get install redis-server)");
    }
    found
}

/// A child process killed (SIGKILL) when dropped.
struct Process(Child);

impl Process {
    fn kill(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

impl Drop for Process {
    fn drop(&mut self) {
        self.kill();
    }
}

/// A cache server on `port`, in memory only, once it answers PING.
fn start_server(binary: &str, port: u16) -> Process {
    start_server_with(binary, port, &[])
}

/// Sends one inline command to the cache server on `port` and reads the first line back.
fn server_command(port: u16, command: &str) -> String {
    let mut stream = std::net::TcpStream::connect(("127.0.0.1", port)).unwrap();
    stream
        .write_all(format!("{command}\r\n").as_bytes())
        .unwrap();
    let mut line = Vec::new();
    let mut byte = [0u8; 1];
    while stream.read_exact(&mut byte).is_ok() && byte[0] != b'\n' {
        line.push(byte[0]);
    }
    String::from_utf8_lossy(&line).trim().to_string()
}

/// [`start_server`] with more of the server's options (`--maxmemory 20mb`, …).
fn start_server_with(binary: &str, port: u16, extra: &[&str]) -> Process {
    let child = Command::new(binary)
        .args(["--port", &port.to_string(), "--bind", "127.0.0.1"])
        .args(["--save", "", "--appendonly", "no"])
        .args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let process = Process(child);
    let started = Instant::now();
    while started.elapsed() < Duration::from_secs(10) {
        if let Ok(mut stream) = std::net::TcpStream::connect(("127.0.0.1", port)) {
            let mut answer = [0u8; 7];
            if stream.write_all(b"PING\r\n").is_ok()
                && stream.read_exact(&mut answer).is_ok()
                && &answer == b"+PONG\r\n"
            {
                return process;
            }
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    panic!("the cache server did not start on {port}");
}

/// A service process on a free port using the cache server on `cache_port`.
struct Replica {
    process: Process,
    base: String,
}

impl Replica {
    async fn start(cache_port: u16, extra: &[&str]) -> Replica {
        Self::start_held(cache_port, extra, None).await
    }

    /// A replica whose model work waits while `hold` exists ([`crate::held`]).
    async fn start_held(cache_port: u16, extra: &[&str], hold: Option<&Hold>) -> Replica {
        let port = free_port();
        let mut command = Command::new(env!("CARGO_BIN_EXE_tvi-service"));
        if let Some(hold) = hold {
            command.env("TVI_TEST_HOLD_MODEL_WORK", hold.path());
        }
        let child = command
            .args(["serve", "--listen", &format!("127.0.0.1:{port}")])
            .args(["--warm-vehicle-model", "false", "--workers", "2"])
            .args(["--cache-url", &format!("redis://127.0.0.1:{cache_port}/0")])
            .args(extra)
            .env("RUST_LOG", "warn")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let replica = Replica {
            process: Process(child),
            base: format!("http://127.0.0.1:{port}"),
        };
        let client = reqwest::Client::new();
        for _ in 0..1000 {
            if let Ok(r) = client.get(replica.url("/readyz")).send().await
                && r.status() == 200
            {
                return replica;
            }
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
        panic!("the replica did not become ready");
    }

    fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }

    /// The sum of a metric's samples whose line starts with `prefix` (name and labels).
    async fn metric(&self, prefix: &str) -> f64 {
        let text = reqwest::get(self.url("/metrics"))
            .await
            .unwrap()
            .text()
            .await
            .unwrap();
        text.lines()
            .filter(|line| line.starts_with(prefix))
            .filter_map(|line| line.rsplit(' ').next()?.parse::<f64>().ok())
            .sum()
    }
}

/// A site of its own (its rail pad names it), one distance, a few bands: tens of milliseconds.
fn site(i: usize) -> Value {
    json!({"track": {"type": "ballasted", "railpad_stiffness_n_m": 1.1e8 + 1e6 * i as f64},
        "distances_m": [8, 16, 32], "bands_hz": [16, 31.5, 63, 125],
        "band_averaging": "centre"})
}

async fn predict(client: &reqwest::Client, replica: &Replica, body: &Value) -> (Value, f64) {
    let started = Instant::now();
    let response = client
        .post(replica.url("/transfer-mobility/predict"))
        .json(body)
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), 200);
    let answer: Value = response.json().await.unwrap();
    (answer, started.elapsed().as_secs_f64() * 1e3)
}

const PREDICTIONS: &str = "tvi_model_store_computations_total{kind=\"prediction\"}";

// Replica B answers a site replica A computed from the shared cache, as cached and with A's
// numbers, computing nothing; two replicas asked for one new site at the same moment compute it
// once (the other waits for the first's claim, or reads its value).
#[tokio::test]
async fn replicas_share_computed_sites_and_compute_a_new_one_once() {
    let Some(binary) = require_server() else {
        return;
    };
    let cache_port = free_port();
    let _server = start_server(&binary, cache_port);
    let a = Replica::start(cache_port, &[]).await;
    let b = Replica::start(cache_port, &[]).await;
    let client = reqwest::Client::new();

    let (cold, cold_ms) = predict(&client, &a, &site(1)).await;
    let (shared, shared_ms) = predict(&client, &b, &site(1)).await;
    eprintln!(
        "a new site on A: {cold_ms:.1} ms; the same on B from the shared cache: {shared_ms:.1} ms"
    );
    assert_eq!(cold["cached"], false);
    assert_eq!(shared["cached"], true);
    assert_eq!(shared["transfer_mobilities"], cold["transfer_mobilities"]);
    assert_eq!(b.metric(PREDICTIONS).await, 0.0, "B computed nothing");

    for round in 0..3 {
        let body = site(100 + round);
        let (first, second) =
            tokio::join!(predict(&client, &a, &body), predict(&client, &b, &body));
        assert_eq!(
            first.0["transfer_mobilities"],
            second.0["transfer_mobilities"]
        );
        let cached = [&first.0, &second.0]
            .iter()
            .filter(|answer| answer["cached"] == true)
            .count();
        assert_eq!(cached, 1, "round {round}: one computed, one shared");
    }
    let computed = a.metric(PREDICTIONS).await + b.metric(PREDICTIONS).await;
    assert_eq!(computed, 4.0, "one computation per site over both replicas");
}

// The cache server killed mid-run loses no request: every answer is computed while it is away
// (the replica says so in /metrics), and once it is back the replica reconnects and stores again.
#[tokio::test]
async fn a_cache_server_that_dies_loses_no_request() {
    let Some(binary) = require_server() else {
        return;
    };
    let cache_port = free_port();
    let mut server = start_server(&binary, cache_port);
    let a = Replica::start(cache_port, &[]).await;
    let client = reqwest::Client::new();
    for i in 0..12 {
        if i == 4 {
            server.kill();
        }
        if i == 8 {
            server = start_server(&binary, cache_port);
        }
        let (answer, _) = predict(&client, &a, &site(200 + i)).await;
        assert_eq!(answer["cached"], false, "request {i}");
        assert!(
            answer["transfer_mobilities"][0]["line_transfer_mobility"]["levels_db"][0].is_number()
        );
        if i == 6 {
            assert_eq!(a.metric("tvi_valkey_up").await, 0.0);
            assert!(a.metric("tvi_valkey_failures_total").await >= 1.0);
        }
    }
    // Back: it answers again after the back-off, and what is computed is stored.
    let started = Instant::now();
    let mut i = 300;
    loop {
        predict(&client, &a, &site(i)).await;
        if a.metric("tvi_valkey_reconnects_total").await >= 1.0 {
            break;
        }
        assert!(started.elapsed() < Duration::from_secs(20), "no reconnect");
        i += 1;
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
    assert_eq!(a.metric("tvi_valkey_up").await, 1.0);
    // The site after the reconnect is stored: another replica reads it.
    predict(&client, &a, &site(i + 1)).await;
    let b = Replica::start(cache_port, &[]).await;
    let (from_b, _) = predict(&client, &b, &site(i + 1)).await;
    assert_eq!(from_b["cached"], true, "stored after the reconnect");
    drop(server);
}

async fn submit_job(
    client: &reqwest::Client,
    replica: &Replica,
    key: &str,
    path: &str,
    body: &Value,
) -> String {
    let response = client
        .post(replica.url(path))
        .bearer_auth(key)
        .header("prefer", "respond-async")
        .json(body)
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), 202);
    let status: Value = response.json().await.unwrap();
    status["id"].as_str().unwrap().to_string()
}

/// `GET path` on `replica` with the API key `key` (none with keys off: it is not looked at).
async fn get_with_key(
    client: &reqwest::Client,
    replica: &Replica,
    key: &str,
    path: &str,
) -> reqwest::Response {
    client
        .get(replica.url(path))
        .bearer_auth(key)
        .send()
        .await
        .unwrap()
}

/// Polls job `id` on `replica` until it is in `state`; that status.
async fn until_state(client: &reqwest::Client, replica: &Replica, id: &str, state: &str) -> Value {
    let started = Instant::now();
    loop {
        let status: Value = get_with_key(client, replica, "", &format!("/jobs/{id}"))
            .await
            .json()
            .await
            .unwrap();
        if status["state"] == state {
            return status;
        }
        assert!(
            started.elapsed() < Duration::from_secs(30),
            "job {id} still {status}"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// Polls job `id` on `replica` until it has ended; its last status.
async fn until_ended(
    client: &reqwest::Client,
    replica: &Replica,
    key: &str,
    id: &str,
    within: Duration,
) -> Value {
    let started = Instant::now();
    loop {
        let response = get_with_key(client, replica, key, &format!("/jobs/{id}")).await;
        assert_eq!(response.status(), 200, "job {id}");
        let status: Value = response.json().await.unwrap();
        if status["state"] == "succeeded" || status["state"] == "failed" {
            return status;
        }
        assert!(started.elapsed() < within, "job {id} still {status}");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

// A job submitted to A is seen, followed and read through B, by its own key only (the replicas
// list their keys in different orders); cancelled through B, it is gone from A too.
#[tokio::test]
async fn a_job_submitted_to_one_replica_is_read_through_another() {
    let Some(binary) = require_server() else {
        return;
    };
    let cache_port = free_port();
    let _server = start_server(&binary, cache_port);
    let a = Replica::start(cache_port, &["--api-keys", "key-one,key-two"]).await;
    let b = Replica::start(cache_port, &["--api-keys", "key-two,key-one"]).await;
    let client = reqwest::Client::new();

    let id = submit_job(
        &client,
        &a,
        "key-one",
        "/transfer-mobility/predict",
        &site(400),
    )
    .await;
    let status = until_ended(&client, &b, "key-one", &id, Duration::from_secs(60)).await;
    assert_eq!(status["state"], "succeeded");
    assert_eq!(status["result_status"], 200);
    // Its progress as A ended it, not as A's last heartbeat left it.
    let progress = &status["progress"];
    assert!(
        progress["frequencies_done"].as_u64().unwrap() > 0,
        "{status}"
    );
    assert_eq!(
        progress["frequencies_done"],
        progress["frequencies_planned"]
    );
    let result = get_with_key(&client, &b, "key-one", &format!("/jobs/{id}/result")).await;
    assert_eq!(result.status(), 200);
    assert_eq!(
        result.headers()["content-location"],
        format!("/jobs/{id}/result").as_str()
    );
    let answer: Value = result.json().await.unwrap();
    let direct: Value = client
        .post(a.url("/transfer-mobility/predict"))
        .bearer_auth("key-one")
        .json(&site(400))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(answer["transfer_mobilities"], direct["transfer_mobilities"]);

    for replica in [&a, &b] {
        let other_key = get_with_key(&client, replica, "key-two", &format!("/jobs/{id}")).await;
        assert_eq!(other_key.status(), 404, "another key does not see it");
    }
    let cancelled = client
        .delete(b.url(&format!("/jobs/{id}")))
        .bearer_auth("key-one")
        .send()
        .await
        .unwrap();
    assert_eq!(cancelled.status(), 204);
    for replica in [&a, &b] {
        let gone = get_with_key(&client, replica, "key-one", &format!("/jobs/{id}")).await;
        assert_eq!(gone.status(), 404, "cancelled through B, gone everywhere");
    }
}

/// A site of the model: how long it takes does not matter, the tests hold its computation
/// ([`crate::held`]) for as long as they need it running.
fn slow_site() -> Value {
    json!({"track": {"type": "ballasted"}, "distances_m": [8, 16, 32], "bands_hz": [10, 20, 40]})
}

// A replica killed (SIGKILL) while it computes a job: another replica takes the job over once its
// lease has ended, runs it again, and answers it; the job is never lost.
#[tokio::test]
async fn the_job_of_a_replica_that_dies_is_taken_over() {
    let Some(binary) = require_server() else {
        return;
    };
    let cache_port = free_port();
    let _server = start_server(&binary, cache_port);
    // The job's computation waits until the test lets it go: A is killed while it runs, however
    // fast the model has become (it once finished in 0.304 s, before a kill at 0.3 s).
    let hold = Hold::new();
    let mut a = Replica::start_held(cache_port, &[], Some(&hold)).await;
    let b = Replica::start_held(cache_port, &[], Some(&hold)).await;
    let client = reqwest::Client::new();

    let id = submit_job(&client, &a, "", "/transfer-mobility/predict", &slow_site()).await;
    // Running on A, its model at its held start (frequencies planned), as B sees it from A's
    // heartbeats: a job is running as soon as a worker has it, before its model plans.
    let started = Instant::now();
    loop {
        let seen = until_state(&client, &b, &id, "running").await;
        if seen["progress"]["frequencies_planned"].as_u64() > Some(0) {
            break;
        }
        assert!(started.elapsed() < Duration::from_secs(30), "{seen}");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    a.process.kill();
    let killed = Instant::now();
    // B takes it over (its computation held in turn), then it is let go.
    while b.metric("tvi_jobs{state=\"running\"}").await < 1.0 {
        assert!(
            killed.elapsed() < Duration::from_secs(60),
            "B did not take the job over"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    hold.release();
    let status = until_ended(&client, &b, "", &id, Duration::from_secs(90)).await;
    eprintln!(
        "the job of the killed replica answered by the other {:.1} s after the kill",
        killed.elapsed().as_secs_f64()
    );
    assert_eq!(status["state"], "succeeded", "{status}");
    // Run on B as any job runs, its progress counted into the job's.
    assert!(
        status["progress"]["frequencies_planned"].as_u64().unwrap() > 0,
        "{status}"
    );
    let result: Value = get_with_key(&client, &b, "", &format!("/jobs/{id}/result"))
        .await
        .json()
        .await
        .unwrap();
    assert_eq!(result["transfer_mobilities"].as_array().unwrap().len(), 3);
}

// A job that every replica running it dies under is not run a third time: the replica that
// finds it orphaned again reports it failed (503, problem `job-lost`), never losing it silently.
#[tokio::test]
async fn a_job_whose_replicas_keep_dying_is_reported_lost() {
    let Some(binary) = require_server() else {
        return;
    };
    let cache_port = free_port();
    let _server = start_server(&binary, cache_port);
    // Held for the whole test: every replica that runs the job is killed while it does.
    let hold = Hold::new();
    let mut a = Replica::start_held(cache_port, &[], Some(&hold)).await;
    let mut others = [
        Replica::start_held(cache_port, &[], Some(&hold)).await,
        Replica::start_held(cache_port, &[], Some(&hold)).await,
    ];
    let client = reqwest::Client::new();
    let id = submit_job(&client, &a, "", "/transfer-mobility/predict", &slow_site()).await;
    until_state(&client, &others[0], &id, "running").await;
    a.process.kill();
    // Whichever of the two takes it over is killed in its turn.
    let started = Instant::now();
    let runner = loop {
        let mut found = None;
        for (index, replica) in others.iter().enumerate() {
            let held = replica.metric("tvi_jobs{state=\"queued\"}").await
                + replica.metric("tvi_jobs{state=\"running\"}").await;
            if held > 0.0 {
                found = Some(index);
            }
        }
        if let Some(index) = found {
            break index;
        }
        assert!(
            started.elapsed() < Duration::from_secs(30),
            "nobody took it over"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    others[runner].process.kill();
    let last = &others[1 - runner];
    let status = until_ended(&client, last, "", &id, Duration::from_secs(60)).await;
    assert_eq!(status["state"], "failed", "{status}");
    assert_eq!(status["result_status"], 503);
    let result = get_with_key(&client, last, "", &format!("/jobs/{id}/result")).await;
    assert_eq!(result.status(), 503);
    let problem: Value = result.json().await.unwrap();
    assert!(
        problem["type"].as_str().unwrap().ends_with("job-lost"),
        "{problem}"
    );
    assert!(
        problem["detail"].as_str().unwrap().contains("run 2 times"),
        "{problem}"
    );
}

/// A `POST /tvi` of `vehicles` vehicles with force densities given: an answer of megabytes,
/// computed in milliseconds.
fn large_tvi(vehicles: usize) -> Value {
    let level = |i: usize| 70.0 + (i % 13) as f64 * 0.5;
    let vehicles: Vec<Value> = (0..vehicles)
        .map(|i| crate::helpers::vehicle(&format!("V{i}"), level(i)))
        .collect();
    json!({"vehicles": vehicles})
}

// With `maxmemory 20mb`, a job's answer of megabytes was re-sent every second
// and evicted other keys, other jobs' records included. Now a value over a sixteenth of the
// server's maxmemory is refused once (counted), the replica that ran the job answers it in
// full, the others say where it is, and a small job's record is left alone.
#[tokio::test]
async fn an_answer_the_server_cannot_hold_is_refused_once() {
    let Some(binary) = require_server() else {
        return;
    };
    let cache_port = free_port();
    let _server = start_server_with(
        &binary,
        cache_port,
        &["--maxmemory", "20mb", "--maxmemory-policy", "allkeys-lru"],
    );
    let a = Replica::start(cache_port, &[]).await;
    let b = Replica::start(cache_port, &[]).await;
    let client = reqwest::Client::new();
    let small = submit_job(&client, &a, "", "/tvi", &large_tvi(2)).await;
    until_ended(&client, &b, "", &small, Duration::from_secs(60)).await;
    let large = submit_job(&client, &a, "", "/tvi", &large_tvi(4000)).await;
    let status = until_ended(&client, &b, "", &large, Duration::from_secs(60)).await;
    // B holds only the problem that says where the answer is.
    assert_eq!(status["result_status"], 507, "{status}");
    let elsewhere = get_with_key(&client, &b, "", &format!("/jobs/{large}/result")).await;
    assert_eq!(elsewhere.status(), 507);
    let problem: Value = elsewhere.json().await.unwrap();
    assert!(
        problem["detail"]
            .as_str()
            .unwrap()
            .contains("only the replica that ran it"),
        "{problem}"
    );
    // A answers it in full.
    let whole = get_with_key(&client, &a, "", &format!("/jobs/{large}/result")).await;
    assert_eq!(whole.status(), 200);
    let answer: Value = whole.json().await.unwrap();
    assert_eq!(answer["vehicles"].as_array().unwrap().len(), 4000);
    // Refused once, not at every heartbeat; the small job's record is still there.
    let refused = a.metric("tvi_valkey_refused_values_total").await;
    assert!(refused >= 1.0, "{refused}");
    tokio::time::sleep(Duration::from_millis(2500)).await;
    assert_eq!(a.metric("tvi_valkey_refused_values_total").await, refused);
    let kept = get_with_key(&client, &b, "", &format!("/jobs/{small}/result")).await;
    assert_eq!(kept.status(), 200);
}

// While the server was down or just flushed, another replica answered 404 ("never submitted or
// expired") for a live job. Now it answers 503 with Retry-After while the server cannot say, and
// the job again once its replica has published it anew.
#[tokio::test]
async fn a_live_job_is_never_404_while_the_server_cannot_say() {
    let Some(binary) = require_server() else {
        return;
    };
    let cache_port = free_port();
    let mut server = start_server(&binary, cache_port);
    let hold = Hold::new();
    let a = Replica::start_held(cache_port, &[], Some(&hold)).await;
    let b = Replica::start_held(cache_port, &[], Some(&hold)).await;
    let client = reqwest::Client::new();
    let id = submit_job(&client, &a, "", "/transfer-mobility/predict", &slow_site()).await;
    until_state(&client, &b, &id, "running").await;
    // Flushed: B finds nothing, but cannot tell a lost record from no job.
    // Until A publishes it again at its next heartbeat, B says it cannot say (503), then shows
    // it again: never 404.
    assert_eq!(server_command(cache_port, "FLUSHALL"), "+OK");
    let flushed = Instant::now();
    loop {
        let seen = get_with_key(&client, &b, "", &format!("/jobs/{id}")).await;
        if seen.status() == 200 {
            break;
        }
        assert_eq!(seen.status(), 503, "a live job answered {}", seen.status());
        assert!(seen.headers().contains_key("retry-after"));
        let problem: Value = seen.json().await.unwrap();
        assert_eq!(problem["type"], "/problems/job-store-unavailable");
        assert!(
            flushed.elapsed() < Duration::from_secs(30),
            "not published again"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    // Down: 503 as well, never 404.
    server.kill();
    let down = get_with_key(&client, &b, "", &format!("/jobs/{id}")).await;
    assert_eq!(down.status(), 503);
    let problem: Value = down.json().await.unwrap();
    assert_eq!(problem["type"], "/problems/job-store-unavailable");
    hold.release();
    // A, which holds it, answers it all along.
    let status = a_status(&client, &a, &id).await;
    assert!(
        status["state"] == "running" || status["state"] == "succeeded",
        "{status}"
    );
}

async fn a_status(client: &reqwest::Client, replica: &Replica, id: &str) -> Value {
    get_with_key(client, replica, "", &format!("/jobs/{id}"))
        .await
        .json()
        .await
        .unwrap()
}
