//! The request path without sockets: CPU per `POST /tvi` of the README example through the whole
//! router (every layer, the handler, the answer's body collected), against the bare axum route
//! of `benches/server_cpu.rs` and, with `--features bench-echo`, the service's `/_echo`, in one
//! thread, rounds interleaved. What `server_cpu` measures less the kernel and the connection
//! layer: a profile of this loop shows the layers and the domain work alone.
//! Measured as the thread's CPU time. Run: `cargo bench --bench request_path [--features bench-echo]`; `PATH_ROUNDS` (default 7)
//! and `PATH_REQUESTS` (per measurement, default 3,000) set the length; `PATH_ONLY=/tvi` (or
//! `/bare`, `/_echo`) sends to that route alone, for a profile.

use std::sync::Arc;

use axum::Router;
use axum::body::{Body, Bytes};
use axum::http::{Request, header};
use axum::response::IntoResponse;
use axum::routing::post;
use http_body_util::BodyExt;
use tower::ServiceExt;
use tvi_service::api::examples::TVI_REQUEST_JSON;
use tvi_service::domain::profile::ProfileCatalogue;
use tvi_service::startup::configuration::ServeSettings;
use tvi_service::startup::{Application, app};

/// The bare floor's one route, as in `benches/server_cpu.rs`: the body parsed into a `Value`, the
/// held answer serialised.
fn bare_router(answer: serde_json::Value) -> Router {
    let answer = Arc::new(answer);
    Router::new().route(
        "/bare",
        post(move |body: Bytes| {
            let answer = answer.clone();
            async move {
                let _request: serde_json::Value = serde_json::from_slice(&body).unwrap();
                let json = serde_json::to_vec(answer.as_ref()).unwrap();
                ([(header::CONTENT_TYPE, "application/json")], json).into_response()
            }
        }),
    )
}

fn request(path: &str) -> Request<Body> {
    Request::post(path)
        .header(header::CONTENT_TYPE, "application/json")
        .body(Body::from(TVI_REQUEST_JSON))
        .unwrap()
}

/// Sends one request through `router` and reads its whole answer, which must be 200.
async fn once(router: &Router, path: &str) -> Bytes {
    let response = router.clone().oneshot(request(path)).await.unwrap();
    assert_eq!(response.status(), 200, "{path}");
    response.into_body().collect().await.unwrap().to_bytes()
}

/// This thread's CPU time: the shared machine's stolen time is not counted in it.
fn thread_cpu_seconds() -> f64 {
    let mut now = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `now` is a valid timespec for the call to write.
    let status = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut now) };
    assert_eq!(status, 0, "clock_gettime");
    now.tv_sec as f64 + now.tv_nsec as f64 * 1e-9
}

/// CPU seconds per request over `count` requests.
async fn per_request(router: &Router, path: &str, count: usize) -> f64 {
    let started = thread_cpu_seconds();
    for _ in 0..count {
        std::hint::black_box(once(router, path).await);
    }
    (thread_cpu_seconds() - started) / count as f64
}

/// Parts of each round's requests, taken in turns by the routes.
const SLICES: usize = 10;

fn env(name: &str, default: usize) -> usize {
    std::env::var(name)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

fn main() {
    // One thread, as one request runs: nothing here waits for another.
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap();
    // The service's own logging, as it runs: with `RUST_LOG` (`warn` unless set), what a
    // disabled span or event still costs is counted.
    if std::env::var_os("RUST_LOG").is_none() {
        // SAFETY: no other thread runs yet to read the environment.
        unsafe { std::env::set_var("RUST_LOG", "warn") };
    }
    tvi_service::startup::telemetry::init();
    runtime.block_on(async {
        let settings = ServeSettings {
            warm_vehicle_model: false,
            no_persistent_cache: true,
            ..ServeSettings::default()
        };
        let application =
            Application::build_with_catalogue(&settings, Arc::new(ProfileCatalogue::built_in()))
                .await
                .unwrap();
        let service = app(application.state().clone(), &settings);
        let answer = once(&service, "/tvi").await;
        let bare = bare_router(serde_json::from_slice(&answer).unwrap());
        let mut routes: Vec<(&str, &Router, &str)> =
            vec![("bare axum", &bare, "/bare"), ("/tvi", &service, "/tvi")];
        if cfg!(feature = "bench-echo") {
            routes.insert(1, ("/_echo", &service, "/_echo"));
        }
        for (_, router, path) in &routes {
            per_request(router, path, 200).await;
        }
        // For a profile of one route: it alone, for as long as the rounds would take.
        if let Ok(only) = std::env::var("PATH_ONLY") {
            let (_, router, path) = routes
                .iter()
                .find(|r| r.2 == only)
                .expect("a measured path");
            let count = env("PATH_ROUNDS", 7) * env("PATH_REQUESTS", 3_000);
            println!(
                "{path}: {:.1} µs",
                per_request(router, path, count).await * 1e6
            );
            return;
        }
        let (rounds, count) = (env("PATH_ROUNDS", 7), env("PATH_REQUESTS", 3_000));
        println!(
            "# the request path in one thread, {rounds} interleaved rounds of {count} requests"
        );
        println!(
            "\n| round | {} | bare ÷ `/tvi` |",
            routes
                .iter()
                .map(|r| format!("{} µs", r.0))
                .collect::<Vec<_>>()
                .join(" | ")
        );
        println!("|---:|{}---:|", "---:|".repeat(routes.len()));
        let mut ratios = Vec::new();
        for round in 1..=rounds {
            // Each route's requests in SLICES parts, taking turns part by part, so that a change
            // of the shared machine's pace falls on every route alike.
            let mut times = vec![0.0; routes.len()];
            for _ in 0..SLICES {
                for ((_, router, path), time) in routes.iter().zip(&mut times) {
                    *time += per_request(router, path, count / SLICES).await / SLICES as f64;
                }
            }
            let ratio = times[0] / times[times.len() - 1];
            ratios.push(ratio);
            println!(
                "| {round} | {} | {ratio:.2} |",
                times
                    .iter()
                    .map(|t| format!("{:.1}", t * 1e6))
                    .collect::<Vec<_>>()
                    .join(" | ")
            );
        }
        ratios.sort_by(f64::total_cmp);
        println!(
            "| median | {}| **{:.2}** |",
            " |".repeat(routes.len()),
            ratios[rounds / 2]
        );
    });
}
