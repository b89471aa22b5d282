use serde_json::Value;

use crate::helpers::spawn_app;

fn committed() -> Value {
    serde_json::from_str(include_str!("../../openapi/openapi.json")).unwrap()
}

// When this fails, regenerate: cargo run -- openapi > openapi/openapi.json
#[test]
fn committed_document_matches_the_code() {
    let generated = tvi_service::api::openapi::document_json();
    // Not assert_eq!: the document is too long to be worth printing.
    assert!(
        generated == include_str!("../../openapi/openapi.json"),
        "openapi/openapi.json is stale: run `cargo run -- openapi > openapi/openapi.json`"
    );
}

#[tokio::test]
async fn served_document_is_the_committed_one() {
    let app = spawn_app().await;
    let served: Value = app.get("/openapi.json").await.json().await.unwrap();
    assert!(
        served == committed(),
        "GET /openapi.json differs from openapi/openapi.json"
    );
    assert!(served["openapi"].as_str().unwrap().starts_with("3.1"));
}

#[tokio::test]
async fn swagger_ui_is_served_offline() {
    let app = spawn_app().await;
    let response = app.get("/docs/").await;
    assert_eq!(response.status(), 200);
    assert!(response.text().await.unwrap().contains("swagger"));
    let response = app.get("/docs/swagger-ui.css").await;
    assert_eq!(response.status(), 200);
}
