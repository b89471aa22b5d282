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
