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
    use tvi_service::configuration::ServeSettings;
    use tvi_service::state::AppState;
    use tvi_service::worker_pool::WorkerPool;
    let state = AppState {
        catalog: Arc::new(OnceLock::new()),
        pool: WorkerPool::new(1, 1),
        uploads: tvi_service::upload_buffer::UploadBuffer::new(1 << 20),
        limits: Default::default(),
        metrics: Default::default(),
        api_keys: Default::default(),
        model_cache: Default::default(),
    };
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
