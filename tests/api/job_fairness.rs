//! Jobs beside synchronous requests, and jobs at shutdown, on real processes whose model work is
//! held ([`crate::held`]).

use std::time::{Duration, Instant};

use serde_json::{Value, json};

use crate::held::{Hold, Service, accepted_id, small_site};

const TWO_KEYS: [&str; 2] = ["--api-keys", "key-one,key-two"];

/// A narrowband spectrum to one-third-octave bands: synchronous work of the pool, no model.
fn narrowband() -> Value {
    let frequencies: Vec<f64> = (0..4_000).map(|i| 0.5 + f64::from(i) * 0.1).collect();
    json!({"kind": "velocity_psd", "frequencies_hz": frequencies, "values": vec![1e-12; 4_000]})
}

// Item 1: `Prefer: respond-async, wait=3` with a 1 s request timeout once answered 503 after
// 1 s with no Location, and the job ran on with nobody able to poll or cancel it. A job is a
// job: 202 with its Location once the wait is over.
#[tokio::test]
async fn a_job_whose_wait_outlasts_the_request_timeout_answers_202() {
    let hold = Hold::new();
    let service = Service::start(&hold, &["--request-timeout-seconds", "1"]);
    let started = Instant::now();
    let response = service
        .submit(
            "/transfer-mobility/predict",
            &small_site(0),
            None,
            ", wait=3",
        )
        .await;
    let waited = started.elapsed();
    let location = response
        .headers()
        .get("location")
        .map(|v| v.to_str().unwrap().to_string());
    let id = accepted_id(response).await;
    assert!(
        waited >= Duration::from_secs(3),
        "{waited:?}: the wait was not honoured"
    );
    assert_eq!(location, Some(format!("/jobs/{id}")));
    // Its job is there to poll, and ends once its work may.
    hold.release();
    let status = service
        .job_until(&id, None, Duration::from_secs(60), |s| s == "succeeded")
        .await;
    assert_eq!(status["result_status"], 200);
}

// Item 2: one key's backlog of jobs took every place and every worker: another key's
// synchronous request waited 30 s for a 503, and its job was refused. Now a key holds at most
// its share of unfinished jobs, jobs leave a worker to synchronous requests, and the job places
// go to the keys in turn.
#[tokio::test]
async fn one_keys_jobs_do_not_starve_another_key() {
    let hold = Hold::new();
    let service = Service::start(
        &hold,
        &[
            TWO_KEYS[0],
            TWO_KEYS[1],
            "--workers",
            "2",
            "--max-jobs-per-key",
            "3",
        ],
    );
    let one = Some("key-one");
    let mut ids = Vec::new();
    for n in 0..3 {
        let response = service
            .submit("/transfer-mobility/predict", &small_site(n), one, "")
            .await;
        ids.push(accepted_id(response).await);
    }
    // Its share is taken: the next one is refused, naming the share.
    let refused = service
        .submit("/transfer-mobility/predict", &small_site(9), one, "")
        .await;
    assert_eq!(refused.status(), 503);
    assert!(refused.headers().contains_key("retry-after"));
    let problem: Value = refused.json().await.unwrap();
    assert_eq!(problem["type"], "/problems/too-many-jobs");
    assert!(
        problem["detail"]
            .as_str()
            .unwrap()
            .contains("--max-jobs-per-key"),
        "{problem}"
    );
    // The first job runs (held); the other two wait for the one job place of two workers.
    service
        .job_until(&ids[0], one, Duration::from_secs(30), |s| s == "running")
        .await;
    let two = Some("key-two");
    let other_job = accepted_id(
        service
            .submit("/transfer-mobility/predict", &small_site(20), two, "")
            .await,
    )
    .await;
    // Key two's synchronous request has the worker jobs leave: answered (200), not refused at
    // the request timeout (503) behind them.
    let spectrum = service
        .client
        .post(service.url("/spectra/third-octave"))
        .bearer_auth("key-two")
        .json(&narrowband())
        .send()
        .await
        .unwrap();
    assert_eq!(spectrum.status(), 200);
    // The running job of key one is cancelled: its place goes to key two's job, in its turn,
    // before key one's two queued ones.
    let cancelled = service
        .client
        .delete(service.url(&format!("/jobs/{}", ids[0])))
        .bearer_auth("key-one")
        .send()
        .await
        .unwrap();
    assert_eq!(cancelled.status(), 204);
    service
        .job_until(&other_job, two, Duration::from_secs(30), |s| s == "running")
        .await;
    for id in &ids[1..] {
        assert_eq!(service.job(id, one).await["state"], "queued");
    }
    hold.release();
    for (id, key) in [(&other_job, two), (&ids[1], one), (&ids[2], one)] {
        let status = service
            .job_until(id, key, Duration::from_secs(60), |s| s == "succeeded")
            .await;
        assert_eq!(status["result_status"], 200);
    }
}

// Item 3: with a job's model work admitted (held, far beyond the request timeout at the
// machine's pace) and a worker free, a site already cached once answered 503 `overloaded`
// with the job's work as its Retry-After. Admission counts uncached work only, and a job's work
// is not ahead of a synchronous request.
#[tokio::test]
async fn a_cached_site_answers_while_a_job_runs() {
    let hold = Hold::new();
    hold.release();
    let service = Service::start(&hold, &["--workers", "2", "--request-timeout-seconds", "2"]);
    let cached = small_site(0);
    let first = service
        .client
        .post(service.url("/transfer-mobility/predict"))
        .json(&cached)
        .send()
        .await
        .unwrap();
    assert_eq!(first.status(), 200);
    std::fs::write(hold.path(), b"held").unwrap();
    // A job on a soft, damped site of every band, four frequencies each, at four distances:
    // far more than the 2 s of the request timeout of estimated work (and held: it stays
    // admitted for as long as the test needs).
    let heavy = json!({"ground": {"s_wave_m_s": 100, "p_wave_m_s": 200, "density_kg_m3": 1800,
                                  "damping_ratio": 0.05},
                       "distances_m": [8, 16, 32, 64], "frequencies_per_band": 4});
    let id = accepted_id(
        service
            .submit("/transfer-mobility/predict", &heavy, None, "")
            .await,
    )
    .await;
    // Its work admitted (planned): what the cached site once waited behind.
    service.job_until_planned(&id, None).await;
    for _ in 0..2 {
        let again = service
            .client
            .post(service.url("/transfer-mobility/predict"))
            .json(&cached)
            .send()
            .await
            .unwrap();
        let status = again.status();
        let text = again.text().await.unwrap();
        assert_eq!(status, 200, "{text}");
        let answer: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(answer["cached"], true);
    }
    // A new small site too: the job's work is not ahead of it.
    hold.release();
    let new_site = service
        .client
        .post(service.url("/transfer-mobility/predict"))
        .json(&small_site(5))
        .send()
        .await
        .unwrap();
    assert_eq!(new_site.status(), 200);
}

// Item 6: SIGTERM once exited 0 in 0.17 s, "every request finished", with two jobs running and
// two queued, all lost. Now the queued ones are given up at once (answered 503 `stopping`),
// the running one is finished within the grace while the service still answers its polls,
// new jobs are refused, readiness says so, and the log and the exit status name what was
// given up.
#[tokio::test]
async fn sigterm_finishes_the_running_job_and_names_those_given_up() {
    let hold = Hold::new();
    let mut service = Service::start(&hold, &["--workers", "2", "--shutdown-grace-seconds", "60"]);
    let running = accepted_id(
        service
            .submit("/transfer-mobility/predict", &small_site(0), None, "")
            .await,
    )
    .await;
    service
        .job_until(&running, None, Duration::from_secs(30), |s| s == "running")
        .await;
    let queued = accepted_id(
        service
            .submit("/transfer-mobility/predict", &small_site(1), None, "")
            .await,
    )
    .await;
    assert_eq!(service.job(&queued, None).await["state"], "queued");
    service.terminate();
    let given_up = service
        .job_until(&queued, None, Duration::from_secs(10), |s| s == "failed")
        .await;
    assert_eq!(given_up["result_status"], 503);
    let problem: Value = service
        .get(&format!("/jobs/{queued}/result"), None)
        .await
        .json()
        .await
        .unwrap();
    assert_eq!(problem["type"], "/problems/stopping");
    // Stopping: not ready, no new job.
    assert_eq!(service.get("/readyz", None).await.status(), 503);
    let refused = service
        .submit("/transfer-mobility/predict", &small_site(2), None, "")
        .await;
    assert_eq!(refused.status(), 503);
    assert!(refused.headers().contains_key("retry-after"));
    let refused: Value = refused.json().await.unwrap();
    assert_eq!(refused["type"], "/problems/stopping");
    // The running job is finished, and its answer can be fetched before the process exits.
    assert_eq!(service.job(&running, None).await["state"], "running");
    hold.release();
    service
        .job_until(&running, None, Duration::from_secs(30), |s| {
            s == "succeeded"
        })
        .await;
    let result = service.get(&format!("/jobs/{running}/result"), None).await;
    assert_eq!(result.status(), 200);
    let status = service.wait_exit(Duration::from_secs(30));
    assert_eq!(status.code(), Some(1), "a job was given up: exit status 1");
    let abandoned = service.logged("job abandoned at shutdown");
    assert_eq!(abandoned.len(), 1, "{abandoned:?}");
    assert_eq!(abandoned[0]["fields"]["job"], queued.as_str());
    assert_eq!(abandoned[0]["fields"]["state"], "queued");
    let finished = service.logged("job finished during the shutdown");
    assert_eq!(finished.len(), 1, "{finished:?}");
    assert_eq!(finished[0]["fields"]["job"], running.as_str());
}

// Item 6, the grace running out: a job still running at its end is given up and named, and the
// process exits 1 within the grace.
#[tokio::test]
async fn a_job_unfinished_at_the_end_of_the_grace_is_named() {
    let hold = Hold::new();
    let mut service = Service::start(&hold, &["--shutdown-grace-seconds", "1"]);
    let running = accepted_id(
        service
            .submit("/transfer-mobility/predict", &small_site(0), None, "")
            .await,
    )
    .await;
    service
        .job_until(&running, None, Duration::from_secs(30), |s| s == "running")
        .await;
    service.terminate();
    // A bound for a hung process only: the grace is 1 s.
    let status = service.wait_exit(Duration::from_secs(20));
    assert_eq!(status.code(), Some(1));
    let abandoned = service.logged("job abandoned at shutdown");
    assert_eq!(abandoned.len(), 1, "{abandoned:?}");
    assert_eq!(abandoned[0]["fields"]["job"], running.as_str());
    assert_eq!(abandoned[0]["fields"]["state"], "running");
    assert!(
        service
            .logged("stopped: every request and job finished")
            .is_empty()
    );
}
