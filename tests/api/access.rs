//! API keys and CORS.

use serde_json::json;
use tvi_service::startup::configuration::ServeSettings;

use crate::helpers::{problem, spawn_app, spawn_app_with, vehicle};

fn with_keys() -> ServeSettings {
    ServeSettings {
        api_keys: Some("portal-key-1, portal-key-2".into()),
        ..ServeSettings::default()
    }
}

#[tokio::test]
async fn with_keys_configured_the_api_needs_a_bearer_key() {
    let app = spawn_app_with(with_keys()).await;
    let body = json!({"vehicles": [vehicle("A", 40.0)]});
    let missing = app.post_tvi(&body).await;
    assert_eq!(missing.headers()["www-authenticate"], "Bearer");
    assert_eq!(
        problem(missing, 401).await["type"],
        "/problems/unauthorized"
    );
    let wrong = app
        .client
        .post(app.url("/tvi"))
        .bearer_auth("portal-key-3")
        .json(&body)
        .send()
        .await
        .unwrap();
    problem(wrong, 403).await;
    let right = app
        .client
        .post(app.url("/tvi"))
        .bearer_auth("portal-key-2")
        .json(&body)
        .send()
        .await
        .unwrap();
    assert_eq!(right.status(), 200);
    // The scheme's name is case-insensitive (RFC 9110 §11.1): a lower-case `bearer` is accepted.
    let lower_case = app
        .client
        .post(app.url("/tvi"))
        .header("authorization", "bearer portal-key-2")
        .json(&body)
        .send()
        .await
        .unwrap();
    assert_eq!(lower_case.status(), 200);
    problem(app.get("/profiles").await, 401).await;
    problem(app.get("/metrics").await, 401).await;
    // Health, readiness, documentation, problem types and the page with its assets stay open.
    for path in [
        "/",
        "/assets/page.js",
        "/assets/page.css",
        "/healthz",
        "/readyz",
        "/openapi.json",
        "/docs/",
        "/problems/unauthorized",
    ] {
        assert_eq!(app.get(path).await.status(), 200, "{path}");
    }
}

// The key is asked for before anything else is looked at: a caller without one learns nothing of
// an operation's rules (an unknown query parameter, an `Accept` it cannot serve, a job) but 401.
#[tokio::test]
async fn without_a_key_a_request_is_refused_before_its_query_accept_or_job_is_read() {
    let app = spawn_app_with(with_keys()).await;
    problem(app.get("/profiles?bogus=1").await, 401).await;
    let unservable = app
        .client
        .get(app.url("/profiles"))
        .header("accept", "image/png")
        .send()
        .await
        .unwrap();
    problem(unservable, 401).await;
    let job = app
        .client
        .post(app.url("/tvi"))
        .header("prefer", "respond-async")
        .json(&json!({"vehicles": [vehicle("A", 40.0)]}))
        .send()
        .await
        .unwrap();
    problem(job, 401).await;
    // With the key, the same query is the route rules' 400.
    let with_key = app
        .client
        .get(app.url("/profiles?bogus=1"))
        .bearer_auth("portal-key-1")
        .send()
        .await
        .unwrap();
    problem(with_key, 400).await;
}

#[tokio::test]
async fn without_keys_access_is_open_and_cors_is_off() {
    let app = spawn_app().await;
    let response = app
        .client
        .get(app.url("/profiles"))
        .header("origin", "https://portal.example")
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), 200);
    assert!(
        response
            .headers()
            .get("access-control-allow-origin")
            .is_none()
    );
}

#[tokio::test]
async fn cors_allows_only_the_configured_origins() {
    let app = spawn_app_with(ServeSettings {
        cors_allow_origins: Some("https://portal.example".into()),
        ..with_keys()
    })
    .await;
    let preflight = app
        .client
        .request(reqwest::Method::OPTIONS, app.url("/tvi"))
        .header("origin", "https://portal.example")
        .header("access-control-request-method", "POST")
        .header(
            "access-control-request-headers",
            "content-type, authorization",
        )
        .send()
        .await
        .unwrap();
    assert!(preflight.status().is_success(), "a preflight needs no key");
    assert_eq!(
        preflight.headers()["access-control-allow-origin"],
        "https://portal.example"
    );
    let other = app
        .client
        .get(app.url("/healthz"))
        .header("origin", "https://elsewhere.example")
        .send()
        .await
        .unwrap();
    assert!(other.headers().get("access-control-allow-origin").is_none());
}
