//! What a hostile or careless client can do to the service, and what it gets: each test is one
//! finding of the hardening review, failing before its fix.

use std::time::Duration;
use tvi_service::machinery::work_ledger::Lane;

use serde_json::{Value, json};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;

use tvi_service::startup::configuration::ServeSettings;

use crate::helpers::{LABELS_HZ, TestApp, pointers, problem, spawn_app, spawn_app_with, vehicle};

/// Reads until the server closes the connection (or `limit` passes: then `None`).
async fn read_until_closed(stream: &mut TcpStream, limit: Duration) -> Option<String> {
    let mut answer = Vec::new();
    match tokio::time::timeout(limit, stream.read_to_end(&mut answer)).await {
        Ok(Ok(_)) => Some(String::from_utf8_lossy(&answer).into_owned()),
        // A reset also means closed.
        Ok(Err(_)) => Some(String::from_utf8_lossy(&answer).into_owned()),
        Err(_) => None,
    }
}

#[tokio::test]
async fn an_answer_lists_at_most_100_errors_and_counts_the_rest() {
    // Finding 1: 3,000,000 bad frequencies made a 356 MB problem document.
    let app = spawn_app().await;
    let bad: Vec<f64> = (0..5000).map(|i| 1000.0 + i as f64).collect();
    let body = json!({"vehicles": [{"id": "A", "force_density": {"frequencies_hz": bad, "levels_db": vec![60.0; 5000]}}]});
    let response = app.post_tvi(&body).await;
    let problem = problem(response, 422).await;
    assert_eq!(problem["errors"].as_array().unwrap().len(), 100);
    let omitted = problem["errors_omitted"].as_u64().unwrap();
    assert!(omitted >= 4900, "{omitted}");
    assert!(problem["detail"].as_str().unwrap().contains("first 100"));
}

#[tokio::test]
async fn slow_uploads_do_not_keep_genuine_requests_out() {
    // Finding 2: slow uploads held the worker queue's places for the body-read timeout.
    let app = spawn_app_with(ServeSettings {
        workers: Some(1),
        queue_capacity: 1,
        body_read_timeout_seconds: 20.0,
        ..ServeSettings::default()
    })
    .await;
    let mut slow = Vec::new();
    for _ in 0..4 {
        let mut stream = TcpStream::connect(app.address).await.unwrap();
        stream
            .write_all(b"POST /tvi HTTP/1.1\r\nHost: t\r\nContent-Type: application/json\r\nContent-Length: 1000\r\n\r\n{\"veh")
            .await
            .unwrap();
        slow.push(stream);
    }
    tokio::time::sleep(Duration::from_millis(200)).await;
    let response = app
        .post_tvi(&json!({"vehicles": [vehicle("A", 40.0)]}))
        .await;
    assert_eq!(response.status(), 200);
    // Each slow body holds room for the 5 bytes it sent (one 64 KiB step), no more.
    let reserved = app.state.uploads.reserved_bytes();
    assert!((4..=4 * 64 * 1024).contains(&reserved), "{reserved}");
    drop(slow);
}

#[tokio::test]
async fn heads_without_bodies_reserve_nothing_in_the_upload_buffer() {
    // 32 connections sending only a chunked head (or a Content-Length of the body limit) reserved
    // the whole upload buffer, and genuine requests got 503.
    let app = spawn_app_with(ServeSettings {
        upload_buffer_mib: 1,
        body_read_timeout_seconds: 20.0,
        ..ServeSettings::default()
    })
    .await;
    let mut holders = Vec::new();
    for i in 0..32 {
        let framing = if i % 2 == 0 {
            "Transfer-Encoding: chunked"
        } else {
            "Content-Length: 33554432"
        };
        let mut stream = TcpStream::connect(app.address).await.unwrap();
        stream
            .write_all(
                format!("POST /tvi HTTP/1.1\r\nHost: t\r\nContent-Type: application/json\r\n{framing}\r\n\r\n")
                    .as_bytes(),
            )
            .await
            .unwrap();
        holders.push(stream);
    }
    tokio::time::sleep(Duration::from_millis(300)).await;
    let vehicles: Vec<Value> = (0..40)
        .map(|i| vehicle(&format!("V{i}"), 40.0 + f64::from(i % 7)))
        .collect();
    let body = json!({ "vehicles": vehicles });
    assert!(body.to_string().len() > 10_000);
    for _ in 0..5 {
        let response = app.post_tvi(&body).await;
        assert_eq!(response.status(), 200);
    }
    assert_eq!(app.state.uploads.reserved_bytes(), 0);
    // Bytes that arrive take room as they come: with 600 KiB of a slow body held, a 700 KiB
    // body does not fit the 1 MiB buffer and is refused with 503.
    let mut slow = TcpStream::connect(app.address).await.unwrap();
    slow.write_all(b"POST /tvi HTTP/1.1\r\nHost: t\r\nContent-Type: application/json\r\nContent-Length: 1000000\r\n\r\n")
        .await
        .unwrap();
    slow.write_all(&vec![b' '; 600 << 10]).await.unwrap();
    tokio::time::sleep(Duration::from_millis(300)).await;
    assert!(app.state.uploads.reserved_bytes() >= 600 << 10);
    let big = json!({"vehicles": [{"id": "A", "label": "x".repeat(700 << 10), "force_density": {"frequencies_hz": [10.0], "levels_db": [60.0]}}]});
    let response = app.post_tvi(&big).await;
    problem(response, 503).await;
    drop(slow);
    drop(holders);
}

async fn app_with_short_timeouts(max_connections: usize) -> TestApp {
    spawn_app_with(ServeSettings {
        header_read_timeout_seconds: 0.3,
        idle_timeout_seconds: 0.3,
        max_connections: Some(max_connections),
        ..ServeSettings::default()
    })
    .await
}

#[tokio::test]
async fn a_request_head_that_does_not_arrive_in_time_closes_the_connection() {
    // Finding 3: half-sent headers and silent connections stayed open indefinitely.
    let app = app_with_short_timeouts(64).await;
    let mut half_sent = TcpStream::connect(app.address).await.unwrap();
    half_sent
        .write_all(b"GET /healthz HTTP/1.1\r\nHost: t\r\n")
        .await
        .unwrap();
    let mut silent = TcpStream::connect(app.address).await.unwrap();
    for stream in [&mut half_sent, &mut silent] {
        let closed = read_until_closed(stream, Duration::from_secs(5)).await;
        assert!(closed.is_some(), "the connection is still open");
    }
}

#[tokio::test]
async fn an_idle_keep_alive_connection_is_closed() {
    let app = app_with_short_timeouts(64).await;
    let mut stream = TcpStream::connect(app.address).await.unwrap();
    stream
        .write_all(b"GET /healthz HTTP/1.1\r\nHost: t\r\n\r\n")
        .await
        .unwrap();
    let answer = read_until_closed(&mut stream, Duration::from_secs(5))
        .await
        .expect("closed once idle");
    assert!(answer.starts_with("HTTP/1.1 200"), "{answer}");
}

#[tokio::test]
async fn connections_over_the_cap_each_with_a_request_in_flight_are_answered_503() {
    // Long timeouts: the four uploads stay in flight until they are dropped.
    let app = spawn_app_with(ServeSettings {
        header_read_timeout_seconds: 60.0,
        idle_timeout_seconds: 60.0,
        body_read_timeout_seconds: 60.0,
        max_connections: Some(4),
        ..ServeSettings::default()
    })
    .await;
    let mut uploading = Vec::new();
    for _ in 0..4 {
        let mut stream = TcpStream::connect(app.address).await.unwrap();
        stream
            .write_all(b"POST /tvi HTTP/1.1\r\nHost: t\r\nContent-Type: application/json\r\nContent-Length: 1000\r\n\r\n{")
            .await
            .unwrap();
        uploading.push(stream);
    }
    tokio::time::sleep(Duration::from_millis(100)).await;
    let mut over = TcpStream::connect(app.address).await.unwrap();
    let answer = read_until_closed(&mut over, Duration::from_secs(5))
        .await
        .expect("closed at once");
    assert!(answer.starts_with("HTTP/1.1 503"), "{answer}");
    assert!(answer.contains("/problems/overloaded"), "{answer}");
    // The uploads end: /healthz is reachable again.
    drop(uploading);
    tokio::time::sleep(Duration::from_millis(200)).await;
    assert_eq!(app.get("/healthz").await.status(), 200);
}

/// A client without a connection pool: each request on a new connection.
fn fresh_client() -> reqwest::Client {
    reqwest::Client::builder()
        .pool_max_idle_per_host(0)
        .build()
        .unwrap()
}

#[tokio::test]
async fn at_the_cap_silent_and_one_byte_clients_give_way_to_a_genuine_request() {
    // With the cap held by clients that sent one byte (and reconnected when closed), /healthz
    // answered 0 of 149 tries.
    let app = spawn_app_with(ServeSettings {
        header_read_timeout_seconds: 60.0,
        idle_timeout_seconds: 60.0,
        max_connections: Some(4),
        ..ServeSettings::default()
    })
    .await;
    let mut holding = Vec::new();
    for i in 0..4 {
        let mut stream = TcpStream::connect(app.address).await.unwrap();
        if i % 2 == 0 {
            stream.write_all(b"G").await.unwrap();
        }
        holding.push(stream);
    }
    tokio::time::sleep(Duration::from_millis(100)).await;
    let client = fresh_client();
    for _ in 0..3 {
        let health = client.get(app.url("/healthz")).send().await.unwrap();
        assert_eq!(health.status(), 200);
    }
    // Now with four clients that send one byte and reconnect as soon as they are closed.
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let address = app.address;
    let attackers: Vec<_> = (0..4)
        .map(|_| {
            let stop = stop.clone();
            tokio::spawn(async move {
                while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                    let Ok(mut stream) = TcpStream::connect(address).await else {
                        continue;
                    };
                    let _ = stream.write_all(b"G").await;
                    let _ = read_until_closed(&mut stream, Duration::from_millis(500)).await;
                }
            })
        })
        .collect();
    tokio::time::sleep(Duration::from_millis(100)).await;
    for _ in 0..10 {
        let health = client.get(app.url("/healthz")).send().await.unwrap();
        assert_eq!(health.status(), 200);
    }
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    for attacker in attackers {
        attacker.await.unwrap();
    }
}

#[tokio::test]
async fn a_client_that_does_not_read_its_answer_is_cut_off() {
    // Finding 1, second half: clients that did not read their answers held them in memory.
    let app = spawn_app_with(ServeSettings {
        write_timeout_seconds: 0.5,
        ..ServeSettings::default()
    })
    .await;
    // About 30 MB of answer: far more than the socket buffers hold.
    let vehicles: Vec<Value> = (0..6000)
        .map(|i| json!({"id": format!("V{i}"), "force_density": {"frequencies_hz": &LABELS_HZ[..25], "levels_db": vec![60.0 + (i % 7) as f64; 25]}}))
        .collect();
    let body = serde_json::to_vec(&json!({"vehicles": vehicles})).unwrap();
    let mut stream = TcpStream::connect(app.address).await.unwrap();
    stream
        .write_all(
            format!(
                "POST /tvi HTTP/1.1\r\nHost: t\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n",
                body.len()
            )
            .as_bytes(),
        )
        .await
        .unwrap();
    stream.write_all(&body).await.unwrap();
    // Do not read for a while, then read what is left: the server gave up and closed.
    tokio::time::sleep(Duration::from_secs(4)).await;
    let answer = read_until_closed(&mut stream, Duration::from_secs(10))
        .await
        .expect("the connection was closed");
    let declared: usize = answer
        .lines()
        .find_map(|l| l.strip_prefix("content-length: "))
        .and_then(|n| n.trim().parse().ok())
        .unwrap_or(usize::MAX);
    assert!(
        answer.len() < declared,
        "the whole answer arrived ({} of {declared} bytes): the server waited",
        answer.len()
    );
}

#[tokio::test]
async fn over_long_or_unprintable_request_ids_are_replaced_and_ids_are_bounded() {
    // Finding 6: a 390 KB x-request-id was echoed and logged.
    let app = spawn_app().await;
    let long = "a".repeat(1000);
    for sent in [long.as_str(), "line\tbreak", ""] {
        let response = app
            .client
            .get(app.url("/healthz"))
            .header("x-request-id", sent)
            .send()
            .await
            .unwrap();
        let echoed = response.headers()["x-request-id"]
            .to_str()
            .unwrap()
            .to_string();
        assert_ne!(echoed, sent);
        assert_eq!(echoed.len(), 36, "a generated UUID: {echoed}");
    }
    let kept = app
        .client
        .get(app.url("/healthz"))
        .header("x-request-id", "portal-42.run:7")
        .send()
        .await
        .unwrap();
    assert_eq!(kept.headers()["x-request-id"], "portal-42.run:7");
    for id in ["x".repeat(129), "two\nlines".to_string()] {
        let body = json!({"vehicles": [vehicle(&id, 40.0)]});
        let problem = problem(app.post_tvi(&body).await, 422).await;
        assert_eq!(pointers(&problem), vec!["/vehicles/0/id"], "{problem}");
    }
}

#[tokio::test]
async fn a_declared_body_over_the_limit_is_413_at_once() {
    // Finding 7: it waited for the body-read timeout, then answered 408.
    let app = spawn_app_with(ServeSettings {
        body_read_timeout_seconds: 30.0,
        ..ServeSettings::default()
    })
    .await;
    let mut stream = TcpStream::connect(app.address).await.unwrap();
    stream
        .write_all(b"POST /tvi HTTP/1.1\r\nHost: t\r\nContent-Type: application/json\r\nContent-Length: 1000000000\r\nConnection: close\r\n\r\n")
        .await
        .unwrap();
    let answer = read_until_closed(&mut stream, Duration::from_secs(10))
        .await
        .expect("answered before the body-read timeout");
    assert!(answer.starts_with("HTTP/1.1 413"), "{answer}");
}

#[tokio::test]
async fn a_site_that_cannot_finish_in_time_is_refused_before_any_work() {
    // Finding 5: this was accepted and answered 503 at the 30 s timeout. Refused on its
    // estimate against a 1 s timeout: whether it could finish in 30 s is a matter of the
    // model's speed, which keeps growing.
    let app = spawn_app_with(ServeSettings {
        request_timeout_seconds: 1.0,
        ..ServeSettings::default()
    })
    .await;
    let body = json!({"track": {"type": "ballasted"},
        "ground": {"s_wave_m_s": 50, "p_wave_m_s": 1000, "density_kg_m3": 1800, "damping_ratio": 0.01},
        "distances_m": [10, 20, 30, 40, 50, 60, 70, 80, 90, 98],
        "band_averaging": "energy", "frequencies_per_band": 4});
    let problem = problem(app.post("/transfer-mobility/predict", &body).await, 422).await;
    assert!(
        problem["detail"]
            .as_str()
            .unwrap()
            .contains("would take about"),
        "{problem}"
    );
}

#[tokio::test]
async fn an_array_where_the_schema_has_an_object_is_400() {
    // Finding 8: `"thresholds_db": [0.1, 99]` was read by position and answered 200.
    let app = spawn_app().await;
    let body =
        json!({"vehicles": [vehicle("A", 40.0), vehicle("B", 41.0)], "thresholds_db": [0.1, 99]});
    let positional = problem(app.post_tvi(&body).await, 400).await;
    assert_eq!(positional["type"], "/problems/wrong-type");
    assert_eq!(
        pointers(&positional),
        vec!["/thresholds_db"],
        "{positional}"
    );
    let nested = json!({"vehicles": [{"id": "A", "force_density": [[10], [60]]}]});
    let nested = problem(app.post_tvi(&nested).await, 400).await;
    assert_eq!(
        pointers(&nested),
        vec!["/vehicles/0/force_density"],
        "{nested}"
    );
}

async fn post_raw(app: &TestApp, path: &str, content_type: &str, body: Vec<u8>) -> (u16, Vec<u8>) {
    let response = reqwest::Client::new()
        .post(app.url(path))
        .header("content-type", content_type)
        .body(body)
        .send()
        .await
        .unwrap();
    let status = response.status().as_u16();
    (status, response.bytes().await.unwrap().to_vec())
}

// An answer is a small multiple of the problem it reports, whatever the body quotes. Each case once
// made an answer hundreds of megabytes long.
#[tokio::test]
async fn errors_about_huge_csv_cells_quote_short_excerpts_and_are_capped() {
    let app = spawn_app().await;
    let header = "vehicle_id,source,measurement,frequency_hz,level_db,label\n";
    // A 1 MB label, then 300 rows labelling the same vehicle otherwise: 300 conflicts, each of
    // which quoted the first label (a 600 MB answer).
    let mut csv = format!("{header}A,force_density,,10,60,{}\n", "L".repeat(1 << 20));
    for i in 0..300 {
        csv.push_str(&format!("A,force_density,,10,60,x{i}\n"));
    }
    let (status, body) = post_raw(&app, "/tvi", "text/csv", csv.into_bytes()).await;
    assert_eq!(status, 422);
    assert!(body.len() < 100_000, "{} bytes", body.len());
    let problem: Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(problem["errors"].as_array().unwrap().len(), 100);
    assert_eq!(problem["errors_omitted"], 200);

    // A 5 MB header and a 5 MB cell: each quoted, once as pointer and once as detail.
    let column = "c".repeat(5 << 20);
    let csv = format!("vehicle_id,source,measurement,frequency_hz,level_db,{column}\n");
    let (status, body) = post_raw(&app, "/tvi", "text/csv", csv.into_bytes()).await;
    assert_eq!(status, 422);
    assert!(body.len() < 10_000, "{} bytes", body.len());
    let csv = format!("{header}A,force_density,,{column},60,\n");
    let (status, body) = post_raw(&app, "/tvi", "text/csv", csv.into_bytes()).await;
    assert_eq!(status, 422);
    assert!(body.len() < 10_000, "{} bytes", body.len());

    // 200 000 rows of empty cells: every error counted, 100 listed, none held beyond that.
    let csv = format!("{header}{}", ",,,,,\n".repeat(200_000));
    let (status, body) = post_raw(&app, "/tvi", "text/csv", csv.into_bytes()).await;
    assert_eq!(status, 422);
    assert!(body.len() < 100_000, "{} bytes", body.len());
    let problem: Value = serde_json::from_slice(&body).unwrap();
    assert!(
        problem["errors_omitted"].as_u64().unwrap() > 400_000,
        "{}",
        problem["detail"]
    );

    // 4 MB of control bytes as a time history's CSV: its header was echoed twice, escaped.
    let (status, body) = post_raw(
        &app,
        "/spectra/time-history?sampling_rate_hz=1000",
        "text/csv",
        vec![1u8; 4 << 20],
    )
    .await;
    assert!(status == 400 || status == 422, "{status}");
    assert!(body.len() < 10_000, "{} bytes", body.len());
}

#[tokio::test]
async fn a_force_density_with_a_receiver_is_estimated_whole_before_any_work() {
    // The receptance and the TM_L to the receiver were estimated apart; this ran 28.6 s and then
    // answered 422 for the second stage. A 1 s timeout: the site's estimate is over it, whatever
    // the model's speed.
    let app = spawn_app_with(ServeSettings {
        request_timeout_seconds: 1.0,
        ..ServeSettings::default()
    })
    .await;
    let body = json!({"speed_km_h": 100,
        "site": {"ground": {"s_wave_m_s": 50, "p_wave_m_s": 1000, "density_kg_m3": 1800,
                            "damping_ratio": 0.01},
                 "distance_m": 100}});
    let started = std::time::Instant::now();
    let problem = problem(app.post("/force-density/predict", &body).await, 422).await;
    // A generous bound: refused on its estimate, not after computing the first stage.
    assert!(
        started.elapsed() < Duration::from_secs(10),
        "computed first"
    );
    assert_eq!(pointers(&problem), vec!["/site".to_string()], "{problem}");
    assert!(
        problem["detail"]
            .as_str()
            .unwrap()
            .contains("would take about"),
        "{problem}"
    );
}

#[tokio::test]
async fn model_work_admitted_before_a_request_is_accounted_for() {
    // A model request admitted behind other model work ran into the timeout after burning its CPU.
    // Behind 1000 s of admitted work it is refused at once with 503 and the wait; once that work is
    // done, the same request is computed.
    let app = spawn_app_with(ServeSettings {
        model_cache_entries: 0,
        ..ServeSettings::default()
    })
    .await;
    let body = json!({"distances_m": [8], "bands_hz": [10, 20]});
    let ledger = app.state.pool.ledger().clone();
    let ahead = ledger.claim(
        1000.0,
        ledger.forecast(1000.0, app.state.pool.workers(), Lane::Synchronous),
        Lane::Synchronous,
    );
    let response = app.post("/transfer-mobility/predict", &body).await;
    let retry_after: u64 = response.headers()["retry-after"]
        .to_str()
        .unwrap()
        .parse()
        .unwrap();
    let busy = problem(response, 503).await;
    assert_eq!(busy["type"], "/problems/overloaded");
    assert!(
        busy["detail"].as_str().unwrap().contains("admitted before"),
        "{busy}"
    );
    assert!(retry_after >= 100, "{retry_after}");
    drop(ahead);
    let response = app.post("/transfer-mobility/predict", &body).await;
    assert_eq!(response.status(), 200);
    assert_eq!(
        ledger.committed_seconds(Lane::Job),
        0.0,
        "claims end with their requests"
    );
}
