//! Jobs (`Prefer: respond-async`, RFC 7240): submission, progress, answer, cancelling, expiry,
//! the bound on jobs and their keys.

use std::time::{Duration, Instant};

use serde_json::{Value, json};
use tvi_service::startup::configuration::ServeSettings;

use crate::held::{Hold, Service};
use crate::helpers::{TestApp, problem, spawn_app_with};

/// A ground-model prediction of many bands and frequencies at one distance, a site no other test
/// uses (so no cache answers it). How long it takes does not matter: the tests that need it
/// unfinished hold it ([`crate::held`]).
fn slow_prediction(s_wave_m_s: f64) -> Value {
    json!({
        "track": {"type": "ballasted"},
        "ground": {"s_wave_m_s": s_wave_m_s, "p_wave_m_s": 2.0 * s_wave_m_s, "density_kg_m3": 1800, "damping_ratio": 0.025},
        "distances_m": [16],
        "frequencies_per_band": 3
    })
}

/// A prediction of a few tens of milliseconds.
fn quick_prediction(s_wave_m_s: f64) -> Value {
    json!({
        "track": {"type": "ballasted"},
        "ground": {"s_wave_m_s": s_wave_m_s, "p_wave_m_s": 2.0 * s_wave_m_s, "density_kg_m3": 1800, "damping_ratio": 0.025},
        "distances_m": [16],
        "bands_hz": [10, 12.5, 16],
        "frequencies_per_band": 1
    })
}

async fn submit(app: &TestApp, path: &str, body: &Value, prefer: &str) -> reqwest::Response {
    app.client
        .post(app.url(path))
        .header("prefer", prefer)
        .json(body)
        .send()
        .await
        .unwrap()
}

async fn status(app: &TestApp, location: &str) -> Value {
    let response = app.get(location).await;
    assert_eq!(response.status(), 200, "GET {location}");
    response.json().await.unwrap()
}

/// The job's status once it has ended, with every status seen on the way.
async fn until_finished(app: &TestApp, location: &str) -> (Value, Vec<Value>) {
    let started = Instant::now();
    let mut seen = Vec::new();
    loop {
        let job = status(app, location).await;
        if job["result"].is_string() {
            return (job, seen);
        }
        assert!(started.elapsed() < Duration::from_secs(120), "{job}");
        seen.push(job);
        tokio::time::sleep(Duration::from_millis(40)).await;
    }
}

fn location(response: &reqwest::Response) -> String {
    response.headers()["location"].to_str().unwrap().to_string()
}

fn one_worker() -> ServeSettings {
    ServeSettings {
        workers: Some(1),
        ..ServeSettings::default()
    }
}

#[tokio::test]
async fn a_job_that_ends_within_its_wait_is_answered_at_once_and_forgotten_after_its_retention() {
    let app = spawn_app_with(ServeSettings {
        job_retention_seconds: 0.5,
        ..ServeSettings::default()
    })
    .await;
    let response = submit(
        &app,
        "/transfer-mobility/predict",
        &quick_prediction(243.0),
        "respond-async, wait=60",
    )
    .await;
    assert_eq!(response.status(), 200);
    let kept_at = response.headers()["content-location"]
        .to_str()
        .unwrap()
        .to_string();
    let answer: Value = response.json().await.unwrap();
    assert_eq!(answer["transfer_mobilities"][0]["distance_m"], 16.0);
    let job = kept_at.trim_end_matches("/result").to_string();
    assert_eq!(status(&app, &job).await["state"], "succeeded");
    assert_eq!(app.get(&kept_at).await.status(), 200);
    let metrics = app.get("/metrics").await.text().await.unwrap();
    assert!(
        metrics.contains("tvi_jobs{state=\"finished\"} 1"),
        "{metrics}"
    );

    tokio::time::sleep(Duration::from_millis(700)).await;
    let gone = problem(app.get(&job).await, 404).await;
    assert!(
        gone["detail"]
            .as_str()
            .unwrap()
            .contains("--job-retention-seconds"),
        "{gone}"
    );
    problem(app.get(&kept_at).await, 404).await;
}

#[tokio::test]
async fn a_failed_job_keeps_the_problem_its_request_would_have_had() {
    let app = spawn_app_with(ServeSettings::default()).await;
    let response = submit(&app, "/levels", &json!({"vehicles": []}), "respond-async").await;
    assert_eq!(response.status(), 202);
    let (done, _) = until_finished(&app, &location(&response)).await;
    assert_eq!(done["state"], "failed");
    let synchronous = app.post("/levels", &json!({"vehicles": []})).await;
    let status_code = synchronous.status().as_u16();
    assert_eq!(done["result_status"], status_code);
    let expected: Value = synchronous.json().await.unwrap();
    let kept = problem(app.get(done["result"].as_str().unwrap()).await, status_code).await;
    assert_eq!(kept, expected);
}

#[tokio::test]
async fn cancelling_a_job_stops_its_computation_and_forgets_it() {
    let app = spawn_app_with(one_worker()).await;
    let response = submit(
        &app,
        "/transfer-mobility/predict",
        &slow_prediction(257.0),
        "respond-async",
    )
    .await;
    let location = location(&response);
    let started = Instant::now();
    while status(&app, &location).await["progress"]["frequencies_done"].as_u64() == Some(0) {
        assert!(started.elapsed() < Duration::from_secs(60));
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let deleted = app.client.delete(app.url(&location)).send().await.unwrap();
    assert_eq!(deleted.status(), 204);
    problem(app.get(&location).await, 404).await;
    problem(
        app.client.delete(app.url(&location)).send().await.unwrap(),
        404,
    )
    .await;
    // The worker is freed before the computation could have ended (it stops before its next
    // frequency), and its claim on the model work is given back.
    let cancelled = Instant::now();
    while app.state.pool.running_jobs() > 0 {
        assert!(
            cancelled.elapsed() < Duration::from_secs(5),
            "still running"
        );
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    assert_eq!(
        app.state
            .pool
            .ledger()
            .committed_seconds(tvi_service::machinery::work_ledger::Lane::Job),
        0.0
    );
}

#[tokio::test]
async fn a_job_is_seen_by_the_key_that_submitted_it_only() {
    let app = spawn_app_with(ServeSettings {
        api_keys: Some("k1,k2".into()),
        ..ServeSettings::default()
    })
    .await;
    let response = app
        .client
        .post(app.url("/transfer-mobility/predict"))
        .bearer_auth("k1")
        .header("prefer", "respond-async")
        .json(&quick_prediction(269.0))
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), 202);
    let location = location(&response);
    let get = |key: Option<&'static str>| {
        let mut request = app.client.get(app.url(&location));
        if let Some(key) = key {
            request = request.bearer_auth(key);
        }
        request.send()
    };
    assert_eq!(get(None).await.unwrap().status(), 401);
    problem(get(Some("k2")).await.unwrap(), 404).await;
    assert_eq!(get(Some("k1")).await.unwrap().status(), 200);
    let foreign = app
        .client
        .delete(app.url(&location))
        .bearer_auth("k2")
        .send()
        .await
        .unwrap();
    assert_eq!(foreign.status(), 404);
    assert_eq!(get(Some("k1")).await.unwrap().status(), 200);
}

#[tokio::test]
async fn the_preference_is_ignored_where_there_is_no_model_work_and_rules_apply_first() {
    let app = spawn_app_with(ServeSettings::default()).await;
    let profiles = app
        .client
        .get(app.url("/profiles"))
        .header("prefer", "respond-async")
        .send()
        .await
        .unwrap();
    assert_eq!(profiles.status(), 200);
    assert!(profiles.headers().get("preference-applied").is_none());
    // An undeclared query parameter is refused before any job is made.
    let refused = submit(&app, "/levels?detial=full", &json!({}), "respond-async").await;
    problem(refused, 400).await;
    assert_eq!(app.state.jobs.counts(), (0, 0, 0));
    // A body over the limit too.
    let app = spawn_app_with(ServeSettings {
        max_body_bytes: 64,
        ..ServeSettings::default()
    })
    .await;
    let large = submit(
        &app,
        "/levels",
        &json!({"x": "y".repeat(100)}),
        "respond-async",
    )
    .await;
    problem(large, 413).await;
    assert_eq!(app.state.jobs.counts(), (0, 0, 0));
}

#[tokio::test]
async fn a_job_keeps_the_media_type_its_accept_asked_for() {
    let app = spawn_app_with(ServeSettings::default()).await;
    let request = crate::helpers::example_request();
    for (accept, media_type) in [
        ("text/csv", "text/csv; charset=utf-8"),
        ("text/html", "text/html; charset=utf-8"),
    ] {
        let response = app
            .client
            .post(app.url("/tvi"))
            .header("prefer", "respond-async")
            .header("accept", accept)
            .json(&request)
            .send()
            .await
            .unwrap();
        assert_eq!(response.status(), 202, "{accept}");
        let (done, _) = until_finished(&app, &location(&response)).await;
        let result = app
            .client
            .get(app.url(done["result"].as_str().unwrap()))
            .header("accept", accept)
            .send()
            .await
            .unwrap();
        assert_eq!(result.status(), 200, "{accept}");
        assert_eq!(result.headers()["content-type"], media_type);
        let synchronous = app
            .client
            .post(app.url("/tvi"))
            .header("accept", accept)
            .json(&request)
            .send()
            .await
            .unwrap()
            .text()
            .await
            .unwrap();
        // A report says when it was computed: the two differ in that only.
        assert_eq!(
            crate::report::with_example_date(&result.text().await.unwrap()),
            crate::report::with_example_date(&synchronous),
            "{accept}"
        );
    }
}

// Tests of jobs that need a computation unfinished while they look: a service process whose
// model work they hold ([`crate::held`]), so that none depends on how long the model takes.

/// A `POST /tvi` of two stages, a site's profile and (for its model vehicle) the site's rail
/// receptance, announces both before the first starts: what a watcher sees planned never
/// grows, so the fraction never falls; the first status says 0, not null.
#[tokio::test]
async fn a_tvi_job_announces_its_whole_plan_before_its_first_stage() {
    let body = json!({
        "site": {"track": {"type": "slab"}, "ground": {"s_wave_m_s": 137, "p_wave_m_s": 274},
                 "distance_m": 16, "band_averaging": "centre"},
        "vehicles": [
            {"id": "A", "model": {"vehicle": {"preset": "intercity"}, "speed_km_h": 120}},
            {"id": "B", "model": {"vehicle": {"preset": "freight"}, "speed_km_h": 80}}
        ]
    });
    job_announces_its_whole_plan("/tvi", &body, 2).await;
}

/// So does `POST /levels` of two situations on sites not cached: both TM_L announced at once.
#[tokio::test]
async fn a_levels_job_announces_its_situations_before_the_first() {
    let site = |s_wave_m_s: f64| {
        json!({"track": {"type": "slab"}, "band_averaging": "centre",
               "ground": {"s_wave_m_s": s_wave_m_s, "p_wave_m_s": 2.0 * s_wave_m_s}})
    };
    let body = json!({
        "vehicles": [{"id": "A", "force_density": {"frequencies_hz": [10, 12.5, 16],
                                                   "levels_db": [60, 61, 62]}}],
        "band_policy": "common",
        "situations": [
            {"id": "one", "site": site(141.0), "distances_m": [16]},
            {"id": "two", "site": site(143.0), "distances_m": [16]}
        ]
    });
    job_announces_its_whole_plan("/levels", &body, 2).await;
}

/// Submits `body` as a job held at its first model computation, then watches it to its end:
/// `frequencies_planned` is the same at every look, the fraction never falls, and all planned
/// (`stages` computations of the same frequencies) is done.
async fn job_announces_its_whole_plan(path: &str, body: &Value, stages: u64) {
    let hold = Hold::new();
    let service = Service::start(&hold, &["--workers", "1"]);
    let response = service.submit(path, body, None, "").await;
    let status = response.status();
    let accepted: Value = response.json().await.unwrap();
    assert_eq!(status, 202, "{accepted}");
    assert_eq!(accepted["progress"]["fraction"], 0.0, "{accepted}");
    let id = accepted["id"].as_str().unwrap();
    // Held at the start of its first stage: every stage planned already.
    let running = service.job_until_planned(id, None).await;
    let planned = running["progress"]["frequencies_planned"].as_u64().unwrap();
    hold.release();
    let mut fractions = vec![running["progress"]["fraction"].as_f64().unwrap()];
    let done = loop {
        let status = service.job(id, None).await;
        assert_eq!(
            status["progress"]["frequencies_planned"], planned,
            "{status}"
        );
        fractions.push(status["progress"]["fraction"].as_f64().unwrap());
        if status["state"] != "running" && status["state"] != "queued" {
            break status;
        }
        tokio::time::sleep(Duration::from_millis(5)).await;
    };
    assert_eq!(done["state"], "succeeded", "{done}");
    assert_eq!(done["result_status"], 200, "{done}");
    assert!(fractions.windows(2).all(|w| w[0] <= w[1]), "{fractions:?}");
    assert_eq!(done["progress"]["frequencies_done"], planned, "{done}");
    assert_eq!(planned % stages, 0, "{done}");
}

#[tokio::test]
async fn a_job_is_accepted_at_once_reports_its_progress_and_answers_as_the_request_would() {
    let hold = Hold::new();
    let service = Service::start(&hold, &["--workers", "1"]);
    let body = slow_prediction(231.0);
    let response = service
        .submit("/transfer-mobility/predict", &body, None, "")
        .await;
    assert_eq!(response.status(), 202);
    assert_eq!(response.headers()["preference-applied"], "respond-async");
    let location = location(&response);
    let accepted: Value = response.json().await.unwrap();
    assert_eq!(
        location,
        format!("/jobs/{}", accepted["id"].as_str().unwrap())
    );
    assert_eq!(accepted["operation"], "POST /transfer-mobility/predict");
    assert!(["queued", "running"].contains(&accepted["state"].as_str().unwrap()));
    assert_eq!(accepted["result"], Value::Null);
    let id = accepted["id"].as_str().unwrap();
    // Under way (held at its start): its frequencies planned, none done yet.
    let running = service.job_until_planned(id, None).await;
    let progress = &running["progress"];
    assert!(
        progress["frequencies_planned"].as_u64() > Some(0),
        "{running}"
    );
    assert_eq!(progress["frequencies_done"], 0, "{running}");
    assert_eq!(progress["fraction"], 0.0, "{running}");
    hold.release();
    let done = service
        .job_until(id, None, Duration::from_secs(120), |s| s == "succeeded")
        .await;
    assert_eq!(done["result_status"], 200);
    assert_eq!(done["progress"]["fraction"], 1.0);
    assert_eq!(
        done["progress"]["frequencies_done"],
        done["progress"]["frequencies_planned"]
    );
    let result = service.get(done["result"].as_str().unwrap(), None).await;
    assert_eq!(result.status(), 200);
    assert_eq!(result.headers()["content-type"], "application/json");
    let from_job: Value = result.json().await.unwrap();
    // The same request synchronously (now from the cache the job filled) answers the same.
    let synchronous: Value = service
        .client
        .post(service.url("/transfer-mobility/predict"))
        .json(&body)
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(synchronous["cached"], true);
    assert_eq!(from_job["cached"], false);
    assert_eq!(
        from_job["transfer_mobilities"],
        synchronous["transfer_mobilities"]
    );
}

#[tokio::test]
async fn jobs_are_bounded_and_a_finished_one_makes_room() {
    let hold = Hold::new();
    let service = Service::start(&hold, &["--workers", "1", "--max-jobs", "1"]);
    let first = service
        .submit(
            "/transfer-mobility/predict",
            &slow_prediction(263.0),
            None,
            "",
        )
        .await;
    assert_eq!(first.status(), 202);
    let first = location(&first);
    let refused = service
        .submit(
            "/transfer-mobility/predict",
            &quick_prediction(263.0),
            None,
            "",
        )
        .await;
    assert_eq!(refused.headers()["retry-after"], "5");
    let refused = problem(refused, 503).await;
    assert_eq!(refused["type"], "/problems/too-many-jobs");
    let deleted = service
        .client
        .delete(service.url(&first))
        .send()
        .await
        .unwrap();
    assert_eq!(deleted.status(), 204);
    hold.release();
    // Once ended, a job makes room for the next.
    let second = service
        .submit(
            "/transfer-mobility/predict",
            &quick_prediction(263.0),
            None,
            ", wait=60",
        )
        .await;
    assert_eq!(second.status(), 200);
    let third = service
        .submit(
            "/transfer-mobility/predict",
            &quick_prediction(263.0),
            None,
            "",
        )
        .await;
    assert_eq!(third.status(), 202);
}

#[tokio::test]
async fn an_unfinished_jobs_result_is_a_409_and_an_unknown_job_a_404() {
    let hold = Hold::new();
    let service = Service::start(&hold, &["--workers", "1"]);
    let response = service
        .submit(
            "/transfer-mobility/predict",
            &slow_prediction(277.0),
            None,
            "",
        )
        .await;
    let location = location(&response);
    let early = service.get(&format!("{location}/result"), None).await;
    assert_eq!(early.headers()["retry-after"], "1");
    let early = problem(early, 409).await;
    assert_eq!(early["type"], "/problems/job-unfinished");
    let unknown = problem(service.get("/jobs/not-a-job", None).await, 404).await;
    assert!(unknown["detail"].as_str().unwrap().contains("not-a-job"));
    hold.release();
}
