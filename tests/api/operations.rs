use serde_json::Value;

use crate::helpers::{example_request, spawn_app};

#[tokio::test]
async fn health_answers_ok() {
    let app = spawn_app().await;
    let body: Value = app.get("/healthz").await.json().await.unwrap();
    assert_eq!(body["status"], "ok");
}

#[tokio::test]
async fn problem_types_are_documented() {
    let app = spawn_app().await;
    let body: Value = app
        .get("/problems/invalid-input")
        .await
        .json()
        .await
        .unwrap();
    assert_eq!(body["type"], "/problems/invalid-input");
}

#[tokio::test]
async fn request_ids_are_generated_or_echoed() {
    let app = spawn_app().await;
    let response = app
        .client
        .post(app.url("/tvi"))
        .header("x-request-id", "abc-123")
        .json(&example_request())
        .send()
        .await
        .unwrap();
    assert_eq!(response.headers()["x-request-id"], "abc-123");
    let response = app.get("/healthz").await;
    assert_eq!(
        response.headers()["x-request-id"].to_str().unwrap().len(),
        36
    );
}

#[tokio::test]
async fn ready_once_the_profiles_are_computed() {
    let app = spawn_app().await;
    let body: Value = app.get("/readyz").await.json().await.unwrap();
    assert_eq!(body["status"], "ready");
}

// Before the profiles are computed: alive, not ready, and computing endpoints answer 503.
#[tokio::test]
async fn not_ready_while_the_profiles_are_computed() {
    use std::sync::{Arc, OnceLock};
    use tvi_service::api::state::{AppState, SharedState};
    use tvi_service::machinery::worker_pool::WorkerPool;
    use tvi_service::startup::configuration::ServeSettings;
    let state = AppState::new(SharedState {
        catalogue: Arc::new(OnceLock::new()),
        pool: WorkerPool::new(1, 1),
        uploads: tvi_service::machinery::upload_buffer::UploadBuffer::new(1 << 20),
        limits: Default::default(),
        metrics: Default::default(),
        api_keys: Default::default(),
        model_cache: Default::default(),
        jobs: Arc::new(tvi_service::machinery::jobs::JobRegistry::new(
            Default::default(),
        )),
    });
    let router = tvi_service::startup::app(state, &ServeSettings::default());
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let address = listener.local_addr().unwrap();
    tokio::spawn(async move { axum::serve(listener, router).await });
    let client = reqwest::Client::new();
    let url = |path: &str| format!("http://{address}{path}");
    assert_eq!(
        client.get(url("/healthz")).send().await.unwrap().status(),
        200
    );
    let not_ready = client.get(url("/readyz")).send().await.unwrap();
    assert_eq!(not_ready.headers()["retry-after"], "1");
    let body = crate::helpers::problem(not_ready, 503).await;
    assert_eq!(body["type"], "/problems/not-ready");
    let tvi = client
        .post(url("/tvi"))
        .json(&example_request())
        .send()
        .await
        .unwrap();
    crate::helpers::problem(tvi, 503).await;
}

#[tokio::test]
async fn metrics_count_requests_by_route_and_status_and_expose_the_queue() {
    let app = spawn_app().await;
    app.post_tvi(&example_request()).await;
    app.post_tvi(&serde_json::json!({"vehicles": []})).await;
    let response = app.get("/metrics").await;
    assert!(
        response.headers()["content-type"]
            .to_str()
            .unwrap()
            .starts_with("application/openmetrics-text")
    );
    let text = response.text().await.unwrap();
    assert!(
        text.contains(r#"tvi_http_requests_total{route="/tvi",method="POST",status="200"} 1"#),
        "{text}"
    );
    assert!(text.contains(r#"tvi_http_requests_total{route="/tvi",method="POST",status="422"} 1"#));
    assert!(text.contains(r#"tvi_http_request_duration_seconds_count{route="/tvi"} 2"#));
    assert!(text.contains("tvi_worker_queue_depth 0"));
    assert!(text.contains("tvi_shed_requests_total 0"));
}

#[tokio::test]
async fn every_answer_is_counted_by_route_and_status() {
    // 401, 403 and 503 answers (given before the route's handler) had no line.
    let app = crate::helpers::spawn_app_with(tvi_service::startup::configuration::ServeSettings {
        api_keys: Some("k1".into()),
        request_timeout_seconds: 0.001,
        ..Default::default()
    })
    .await;
    let post = |key: Option<&str>| {
        let request = app.client.post(app.url("/tvi")).json(&example_request());
        match key {
            Some(key) => request.bearer_auth(key),
            None => request,
        }
    };
    assert_eq!(post(None).send().await.unwrap().status(), 401);
    assert_eq!(post(Some("wrong")).send().await.unwrap().status(), 403);
    // A body that does not arrive within the 1 ms request timeout: the timeout layer's 503.
    {
        use tokio::io::{AsyncReadExt, AsyncWriteExt};
        let mut stream = tokio::net::TcpStream::connect(app.address).await.unwrap();
        stream
            .write_all(b"POST /tvi HTTP/1.1\r\nHost: t\r\nAuthorization: Bearer k1\r\nContent-Type: application/json\r\nContent-Length: 100\r\nConnection: close\r\n\r\n{")
            .await
            .unwrap();
        let mut answer = Vec::new();
        let _ = tokio::time::timeout(
            std::time::Duration::from_secs(10),
            stream.read_to_end(&mut answer),
        )
        .await;
        let answer = String::from_utf8_lossy(&answer);
        assert!(answer.starts_with("HTTP/1.1 503"), "{answer}");
    }
    let nowhere = app.client.get(app.url("/nowhere")).bearer_auth("k1").send();
    assert_eq!(nowhere.await.unwrap().status(), 404);
    let text = app
        .client
        .get(app.url("/metrics"))
        .bearer_auth("k1")
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    for status in [401, 403, 503] {
        let line =
            format!(r#"tvi_http_requests_total{{route="/tvi",method="POST",status="{status}"}} 1"#);
        assert!(text.contains(&line), "{line} in {text}");
    }
    assert!(
        text.contains(r#"tvi_http_requests_total{route="unmatched",method="GET",status="404"} 1"#),
        "{text}"
    );
}

#[tokio::test]
async fn every_operation_refuses_undeclared_query_parameters_and_unacceptable_types() {
    // GET routes ignored unknown query parameters and `Accept` while POST routes refused unknown
    // parameters; one rule now, from the OpenAPI document.
    let app = spawn_app().await;
    let get_with = |path: &str, accept: &str| {
        app.client
            .get(app.url(path))
            .header("accept", accept)
            .send()
    };
    let unknown = crate::helpers::problem(app.get("/buildings?colour=red").await, 400).await;
    assert_eq!(
        crate::helpers::pointers(&unknown),
        vec!["/query/colour".to_string()]
    );
    let post = app
        .client
        .post(app.url("/tvi?colour=red"))
        .json(&example_request())
        .send()
        .await
        .unwrap();
    let unknown = crate::helpers::problem(post, 400).await;
    assert_eq!(
        crate::helpers::pointers(&unknown),
        vec!["/query/colour".to_string()]
    );
    let svg = get_with("/buildings", "image/svg+xml").await.unwrap();
    let refused = crate::helpers::problem(svg, 406).await;
    assert_eq!(refused["type"], "/problems/not-acceptable");
    assert!(
        refused["detail"]
            .as_str()
            .unwrap()
            .contains("application/json")
    );
    let svg = app
        .client
        .post(app.url("/tvi"))
        .header("accept", "image/png")
        .json(&example_request())
        .send()
        .await
        .unwrap();
    crate::helpers::problem(svg, 406).await;
    // What a browser or a probe sends is fine, and so are declared parameters.
    for accept in [
        "text/html,application/xhtml+xml,*/*;q=0.8",
        "application/*",
        "*/*",
    ] {
        assert_eq!(get_with("/buildings", accept).await.unwrap().status(), 200);
    }
    let csv = app
        .client
        .post(app.url("/tvi?detail=summary"))
        .header("accept", "text/csv")
        .json(&example_request())
        .send()
        .await
        .unwrap();
    assert_eq!(csv.status(), 200);
}

// Two instances behind a client that spreads requests over them (a load balancer's job): the
// service keeps no state but its model cache, so either instance gives the same answer, to the
// bit, whichever served the previous request (BENCHMARKS.md, "what one core serves").
#[tokio::test]
async fn two_instances_answer_alike_whichever_serves_a_request() {
    use crate::helpers::{example, example_request, spawn_app};
    let instances = [spawn_app().await, spawn_app().await];
    let site_request = example("tvi-site");
    let bodies = [
        example_request(),
        site_request.clone(),
        example_request(),
        site_request,
    ];
    let mut answers: Vec<Vec<serde_json::Value>> = vec![Vec::new(); bodies.len()];
    for round in 0..2 {
        for (i, body) in bodies.iter().enumerate() {
            // Round-robin: request i of round r goes to instance (i + r) mod 2.
            let app = &instances[(i + round) % 2];
            let response = app.post_tvi(body).await;
            assert_eq!(response.status(), 200);
            answers[i].push(response.json().await.unwrap());
        }
    }
    for per_body in &answers {
        assert!(
            per_body.windows(2).all(|w| w[0] == w[1]),
            "instances disagree"
        );
    }
}

/// Each request's log lines carry its span: method, route template, path and request id; the
/// line that ends it adds the status and the latency. A job's status is found by its route
/// `/jobs/{id}`, as in the metrics, whatever the id.
#[tokio::test]
async fn a_requests_log_lines_name_its_route_and_request_id() {
    let hold = crate::held::Hold::new();
    hold.release();
    let service = crate::held::Service::start(&hold, &[]);
    let answered = service
        .client
        .post(service.url("/tvi"))
        .header("x-request-id", "log-check-1")
        .json(&example_request())
        .send()
        .await
        .unwrap();
    assert_eq!(answered.status(), 200);
    let missing = service
        .client
        .get(service.url("/jobs/nothing-here"))
        .send()
        .await
        .unwrap();
    assert_eq!(missing.status(), 404);
    let finished = |route: &str| {
        for _ in 0..200 {
            let lines = service.logged("finished processing request");
            if let Some(line) = lines.iter().find(|l| l["span"]["route"] == route) {
                return line.clone();
            }
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        panic!("no line of {route}: {:?}", service.log.lock().unwrap());
    };
    let tvi = finished("/tvi");
    assert_eq!(tvi["span"]["method"], "POST");
    assert_eq!(tvi["span"]["request_id"], "log-check-1");
    assert_eq!(tvi["fields"]["status"], 200);
    assert!(
        tvi["fields"]["latency"].as_str().unwrap().ends_with("μs"),
        "{tvi}"
    );
    let job = finished("/jobs/{id}");
    assert_eq!(job["span"]["path"], "/jobs/nothing-here");
    assert_eq!(job["fields"]["status"], 404);
}
