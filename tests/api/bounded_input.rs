//! What the third hostile audit found in bodies, ids and answers: look-alike ids, unbounded labels,
//! jobs' memory outside every bound, and HTML answers whose policy was only in a meta tag.

use serde_json::{Value, json};
use tvi_service::startup::configuration::ServeSettings;

use crate::helpers::{example_request, pointers, problem, spawn_app, spawn_app_with, vehicle};

fn two_vehicles(second_id: &str) -> Value {
    json!({"vehicles": [vehicle("T1", 70.0), vehicle(second_id, 71.0)]})
}

// "T1" + U+200B, U+202E, a combining accent or NBSP were accepted beside "T1" and printed the
// same in the report. Invisible and control characters, other whitespace and combining marks on
// non-letters are refused at the id; canonically equal ids (NFC) are one id.
#[tokio::test]
async fn look_alike_ids_are_refused_at_the_id() {
    let app = spawn_app().await;
    for look_alike in [
        "T1\u{200B}",
        "\u{202E}T1",
        "T1\u{0301}",
        "T1\u{00A0}",
        "T1 ",
    ] {
        let refused = problem(app.post_tvi(&two_vehicles(look_alike)).await, 422).await;
        assert_eq!(
            pointers(&refused),
            ["/vehicles/1/id"],
            "{look_alike:?}: {refused}"
        );
    }
    // "é" precomposed and decomposed: one id, a duplicate.
    let body = json!({"vehicles": [vehicle("Zug \u{00E9}", 70.0), vehicle("Zug e\u{0301}", 71.0)]});
    let duplicate = problem(app.post_tvi(&body).await, 422).await;
    assert_eq!(pointers(&duplicate), ["/vehicles/1/id"]);
    assert!(duplicate.to_string().contains("NFC"), "{duplicate}");
    assert_eq!(app.post_tvi(&two_vehicles("T2")).await.status(), 200);
}

// Labels had no bound: 3 KB labels on 10,000 vehicles made a 115 MB report.
#[tokio::test]
async fn labels_are_bounded() {
    let app = spawn_app().await;
    let mut body = two_vehicles("T2");
    body["vehicles"][1]["label"] = json!("x".repeat(201));
    let refused = problem(app.post_tvi(&body).await, 422).await;
    assert_eq!(pointers(&refused), ["/vehicles/1/label"]);
    body["vehicles"][1]["label"] = json!("x".repeat(200));
    assert_eq!(app.post_tvi(&body).await.status(), 200);
}

// The report's Content-Security-Policy was in a meta tag only: a browser applies a header
// before it parses anything, and `nosniff` keeps any answer from being sniffed into HTML.
#[tokio::test]
async fn html_answers_carry_their_policy_as_headers() {
    let app = spawn_app().await;
    let report = app
        .client
        .post(app.url("/tvi"))
        .header("accept", "text/html")
        .json(&example_request())
        .send()
        .await
        .unwrap();
    assert_eq!(report.status(), 200);
    let policy = report.headers()["content-security-policy"]
        .to_str()
        .unwrap();
    assert!(policy.contains("default-src 'none'"), "{policy}");
    assert_eq!(report.headers()["x-content-type-options"], "nosniff");
    let json = app.post_tvi(&example_request()).await;
    assert_eq!(json.headers()["x-content-type-options"], "nosniff");
}

// Jobs' bodies and answers were outside every bound (14 queued 33.5 MB bodies held 627 MiB).
// They share one budget now: a job whose body does not fit is refused, an answer that does not
// fit is kept as a 507 problem.
#[tokio::test]
async fn jobs_hold_their_bodies_and_answers_within_one_budget() {
    let app = spawn_app_with(ServeSettings {
        job_memory_mib: 1,
        ..ServeSettings::default()
    })
    .await;
    // A body of more than the whole budget.
    let many: Vec<Value> = (0..6000)
        .map(|i| vehicle(&format!("V{i}"), 70.0 + f64::from(i % 7)))
        .collect();
    let large = json!({"vehicles": many});
    assert!(serde_json::to_vec(&large).unwrap().len() > 1 << 20);
    let refused = app
        .client
        .post(app.url("/tvi"))
        .header("prefer", "respond-async")
        .json(&large)
        .send()
        .await
        .unwrap();
    assert!(refused.headers().contains_key("retry-after"));
    let refused = problem(refused, 503).await;
    assert_eq!(refused["type"], "/problems/too-many-jobs");
    assert!(
        refused["detail"]
            .as_str()
            .unwrap()
            .contains("--job-memory-mib"),
        "{refused}"
    );
    // A body within the budget whose answer is over it.
    let some: Vec<Value> = (0..2500)
        .map(|i| vehicle(&format!("V{i}"), 70.0 + f64::from(i % 7)))
        .collect();
    let body = json!({"vehicles": some});
    assert!(serde_json::to_vec(&body).unwrap().len() < 1 << 20);
    let synchronous = app.post_tvi(&body).await.bytes().await.unwrap();
    assert!(synchronous.len() > 1 << 20, "{} bytes", synchronous.len());
    let kept = app
        .client
        .post(app.url("/tvi"))
        .header("prefer", "respond-async, wait=60")
        .json(&body)
        .send()
        .await
        .unwrap();
    let kept = problem(kept, 507).await;
    assert_eq!(kept["type"], "/problems/job-answer-too-large");
    assert!(app.state.jobs.memory_bytes() <= 1 << 20);
}
