//! The binary's entry: builds the application and binds its listener, so that tests can bind
//! port 0. Its command line and settings ([`configuration`]), logging ([`telemetry`]) and the
//! model commands run from a terminal ([`cli`], [`progress_bar`]) are the rest of the room.

pub mod cli;
pub mod compression;
pub mod configuration;
pub mod progress_bar;
pub mod request_id;
pub mod route_layers;
pub mod telemetry;

use std::future::Future;
use std::net::SocketAddr;
use std::sync::{Arc, OnceLock};
use std::time::Duration;

use axum::Router;
use axum::extract::DefaultBodyLimit;
use axum::http::{Request, Uri};
use tokio::net::TcpListener;
use tower_http::LatencyUnit;
use tower_http::catch_panic::CatchPanicLayer;
use tower_http::trace::{DefaultOnResponse, TraceLayer};
use utoipa_swagger_ui::SwaggerUi;

use crate::api::http::body::BodyLimit;
use crate::api::http::problem::ApiError;
use crate::api::openapi;
use crate::api::state::{AppState, SharedState};
use crate::domain::profile::ProfileCatalogue;
use crate::machinery::jobs::JobRegistry;
use crate::machinery::metrics::{self, Metrics};
use crate::machinery::model_cache::ModelCache;
use crate::machinery::valkey_connection::Valkey;
use crate::machinery::worker_pool::WorkerPool;
use crate::startup::configuration::ServeSettings;
use crate::startup::route_layers::RouteLayers;

/// Turns a panic in request handling into a 500 problem+json for that request only.
pub(crate) fn panic_to_problem()
-> CatchPanicLayer<fn(Box<dyn std::any::Any + Send + 'static>) -> axum::response::Response> {
    fn respond(_panic: Box<dyn std::any::Any + Send + 'static>) -> axum::response::Response {
        axum::response::IntoResponse::into_response(ApiError::Internal(
            "the request handler panicked".into(),
        ))
    }
    CatchPanicLayer::custom(respond)
}

/// The whole HTTP application for a state.
pub fn app(state: AppState, settings: &ServeSettings) -> Router {
    let max_body_bytes = settings.max_body_bytes;
    // Application::bind has already refused invalid origins with an error.
    let cors = settings.cors_layer().unwrap_or(None);
    let (api, document) = openapi::split();
    let route_layers = RouteLayers::new(
        state.clone(),
        crate::api::http::route_rules::RouteRules::from_document(&document),
        Duration::from_secs_f64(settings.request_timeout_seconds),
    );
    #[cfg(feature = "bench-echo")]
    let api = api.route(
        "/_echo",
        axum::routing::post(crate::api::tvi::bench_echo::echo),
    );
    // The document is serialised once: `/openapi.json` is public even with API keys, and
    // serialising its 0.5 MB per request cost about 2 ms of CPU on the I/O threads each time.
    let document_json = axum::body::Bytes::from(
        serde_json::to_vec(&openapi::finished(&document)).expect("serialises"),
    );
    let swagger_ui =
        SwaggerUi::new("/docs").config(utoipa_swagger_ui::Config::from("/openapi.json"));
    let routed = api
        .merge(swagger_ui)
        .route(
            "/openapi.json",
            axum::routing::get(move || {
                let json = document_json.clone();
                async move { ([(axum::http::header::CONTENT_TYPE, "application/json")], json) }
            }),
        )
        .merge(crate::api::ops::page::router())
        .fallback(|uri: Uri| async move { ApiError::NotFound { path: uri.path().to_string() } })
        .method_not_allowed_fallback(|| async { ApiError::MethodNotAllowed { method: None, allowed: Vec::new() } })
        .with_state(state.clone())
        // Router layers run once the route is matched: each sees its template (MatchedPath).
        // One `layer` call for all of them: axum boxes a route again for each call, and clones
        // every box per request.
        .layer(
            tower::ServiceBuilder::new()
                // Outermost first: the request's id, for everything after it to name.
                .layer(request_id::RequestIdLayer)
                .layer(
                    TraceLayer::new_for_http()
                        // A router layer: the route's template is known (`/jobs/{id}`, or
                        // `unmatched`), so that a request's lines are found by route as its
                        // metrics are.
                        .make_span_with(|request: &Request<_>| {
                            let id = request.headers().get(request_id::REQUEST_ID).and_then(|v| v.to_str().ok()).unwrap_or("-");
                            let route = request.extensions().get::<axum::extract::MatchedPath>().map_or("unmatched", |p| p.as_str());
                            tracing::info_span!("request", method = %request.method(), route, path = %request.uri().path(), request_id = %id)
                        })
                        .on_response(DefaultOnResponse::new().level(tracing::Level::INFO).latency_unit(LatencyUnit::Micros)),
                )
                // Outside everything that answers (keys, timeout, a panic): every answer is
                // counted.
                .layer(metrics::TrackLayer(state.metrics.clone()))
                .layer(panic_to_problem())
                // gzip, br or zstd as the client accepts (`Accept-Encoding`), for answers above
                // 32 KiB.
                .layer(compression::CompressLargeAnswers)
                .option_layer(cors)
                .layer(axum::Extension(BodyLimit(max_body_bytes)))
                .layer(DefaultBodyLimit::max(max_body_bytes))
                // Access control, the request timeout, the route rules and jobs, in this order,
                // as one layer. Jobs under the route rules: a job is made only of a request
                // they let through.
                .layer(axum::middleware::from_fn_with_state(route_layers, route_layers::every_route)),
        );
    // Around the whole router: only its answer carries the Allow header a 405 names.
    Router::new()
        .fallback_service(routed)
        .layer(crate::api::http::allowed_methods::NameAllowedMethods)
}

/// Puts the nominal site's rail receptance into the model cache (seconds of CPU on the worker
/// threads' share of the machine), logging how long it took or why it failed.
#[tracing::instrument(name = "warm_vehicle_model", skip_all)]
fn warm_vehicle_model(state: &AppState) {
    let started = std::time::Instant::now();
    let budget = crate::machinery::model_budget::ModelBudget {
        threads: state.pool.workers(),
        ..crate::machinery::model_budget::ModelBudget::unlimited()
    };
    match crate::api::model_runs::receptance::rail_receptance_table(
        &crate::domain::profile::nominal_site(),
        &state.model_cache,
        &budget,
        "",
    ) {
        // Read from the persistent cache: warm at once, and no measure of the machine's pace.
        Ok((_, true)) => tracing::info!(
            milliseconds = started.elapsed().as_secs_f64() * 1e3,
            "read the nominal site's rail receptance for the vehicle model from the cache"
        ),
        Ok((_, false)) => {
            // The first measurement of the machine's pace at model work: the estimate is
            // calibrated on an idle machine, this one may be slower or busier.
            let site = crate::domain::profile::nominal_site();
            let estimate_s = site.site.estimated_receptance_seconds(
                &crate::domain::profile::profile_bands(),
                site.averaging,
                &crate::domain::track_ground::Discretisation::default(),
            ) / budget.threads as f64;
            let took_s = started.elapsed().as_secs_f64();
            state.pool.ledger().observe(estimate_s, took_s);
            tracing::info!(
                milliseconds = took_s * 1e3,
                estimated_milliseconds = estimate_s * 1e3,
                pace = state.pool.ledger().pace(),
                "computed the nominal site's rail receptance for the vehicle model"
            )
        }
        Err(error) => tracing::warn!(
            ?error,
            "could not compute the nominal site's rail receptance"
        ),
    }
}

/// A bound, ready-to-run service.
pub struct Application {
    listener: TcpListener,
    router: Router,
    state: AppState,
    connection_limits: crate::machinery::server::ConnectionLimits,
}

impl Application {
    /// Binds the listener with the built-in profiles (read from the tables this build carries:
    /// ready at once) and, if asked, warms the vehicle model's nominal site in the background.
    pub async fn build(settings: &ServeSettings) -> std::io::Result<Self> {
        let catalogue = ProfileCatalogue::built_in();
        for profile in catalogue.all() {
            tracing::info!(
                profile = profile.id,
                version = profile.version,
                tabulated = profile.tabulated.is_some(),
                milliseconds = profile.computation_time.as_secs_f64() * 1e3,
                "weighting profile"
            );
        }
        let application = Self::bind(
            settings,
            Arc::new(OnceLock::from(Arc::new(catalogue))),
            None,
        )
        .await?;
        tracing::info!("ready");
        if settings.warm_vehicle_model {
            let state = application.state.clone();
            tokio::task::spawn_blocking(move || warm_vehicle_model(&state));
        }
        Ok(application)
    }

    /// Binds the listener for an already computed catalogue (tests share one).
    pub async fn build_with_catalogue(
        settings: &ServeSettings,
        catalogue: Arc<ProfileCatalogue>,
    ) -> std::io::Result<Self> {
        Self::bind(settings, Arc::new(OnceLock::from(catalogue)), None).await
    }

    /// As [`Application::build_with_catalogue`], with a model cache shared with other instances
    /// (tests share the nominal site's rail receptance).
    pub async fn build_with_shared_cache(
        settings: &ServeSettings,
        catalogue: Arc<ProfileCatalogue>,
        model_cache: Arc<ModelCache>,
    ) -> std::io::Result<Self> {
        Self::bind(
            settings,
            Arc::new(OnceLock::from(catalogue)),
            Some(model_cache),
        )
        .await
    }

    /// The model cache of `settings`: in memory, in front of the persistent store when there is
    /// one: the shared server of `--cache-url`, else the directory (one that cannot be used is
    /// warned about: memory only).
    fn model_cache(
        settings: &ServeSettings,
        valkey: Option<&Arc<Valkey>>,
        seal: crate::machinery::model_store::entry::Seal,
    ) -> ModelCache {
        if let Some(valkey) = valkey {
            let ttl = Duration::from_secs_f64(settings.cache_ttl_hours * 3600.0);
            tracing::info!(
                address = valkey.address(),
                ttl_hours = settings.cache_ttl_hours,
                "shared model cache"
            );
            let store = crate::machinery::model_store::ValkeyStore::new(valkey.clone(), ttl)
                .sealed_with(seal);
            return ModelCache::with_store(settings.model_cache_entries, Some(Arc::new(store)));
        }
        let dir = settings.persistent_cache_dir();
        if dir.is_none() && !settings.no_persistent_cache {
            tracing::warn!(
                "neither XDG_CACHE_HOME nor HOME is set and --cache-dir is not given: model results are kept in memory only"
            );
        }
        let store = dir.and_then(|dir| {
            let max_bytes = settings.cache_dir_max_mib.saturating_mul(1 << 20);
            match crate::machinery::model_store::DirectoryStore::open(&dir, max_bytes) {
                Ok(store) => {
                    let store = store.sealed_with(seal);
                    tracing::info!(directory = %store.dir().display(),
                        bytes = crate::machinery::model_store::ModelStore::bytes(&store),
                        max_mib = settings.cache_dir_max_mib, "persistent model cache");
                    Some(Arc::new(store) as Arc<dyn crate::machinery::model_store::ModelStore>)
                }
                Err(error) => {
                    tracing::warn!(%error, directory = %dir.display(),
                        "cannot use the persistent model cache's directory; model results are kept in memory only");
                    None
                }
            }
        });
        ModelCache::with_store(settings.model_cache_entries, store)
    }

    async fn bind(
        settings: &ServeSettings,
        catalogue: Arc<OnceLock<Arc<ProfileCatalogue>>>,
        model_cache: Option<Arc<ModelCache>>,
    ) -> std::io::Result<Self> {
        let valkey = settings
            .cache_url
            .as_deref()
            .map(|url| Valkey::open(url).map(Arc::new))
            .transpose()
            .map_err(std::io::Error::other)?;
        let seal = settings.cache_seal()?;
        if matches!(seal, crate::machinery::model_store::entry::Seal::Keyed(_)) {
            tracing::info!("model store entries sealed with the key of --cache-key-file");
        }
        let state = AppState::new(SharedState {
            catalogue,
            pool: WorkerPool::new(settings.worker_count(), settings.queue_capacity),
            uploads: crate::machinery::upload_buffer::UploadBuffer::new(
                settings.upload_buffer_mib.saturating_mul(1 << 20),
            ),
            limits: settings.limits(),
            metrics: Arc::new(Metrics::new()),
            api_keys: settings.api_keys()?,
            model_cache: model_cache
                .unwrap_or_else(|| Arc::new(Self::model_cache(settings, valkey.as_ref(), seal))),
            jobs: Arc::new(match &valkey {
                Some(valkey) => JobRegistry::with_shared(
                    settings.job_settings(),
                    Arc::new(crate::machinery::jobs::valkey_records::SharedJobs::new(
                        valkey.clone(),
                    )),
                ),
                None => JobRegistry::new(settings.job_settings()),
            }),
        });
        if let Some(store) = state.model_cache.store() {
            state.metrics.register_model_store(store.counters());
        }
        if let Some(valkey) = &valkey {
            state.metrics.register_valkey(valkey.counters());
        }
        settings.cors_layer()?;
        let listener = TcpListener::bind(settings.listen).await?;
        let router = app(state.clone(), settings);
        Ok(Self {
            listener,
            router,
            state,
            connection_limits: settings.connection_limits(),
        })
    }

    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.listener.local_addr()
    }

    pub fn state(&self) -> &AppState {
        &self.state
    }

    /// Serves until `shutdown` completes, then closes idle connections and finishes the
    /// requests in flight.
    pub async fn run_until(
        self,
        shutdown: impl Future<Output = ()> + Send + 'static,
    ) -> std::io::Result<()> {
        let _sharing = self.share_jobs();
        crate::machinery::server::serve(self.listener, self.router, self.connection_limits, async {
            shutdown.await;
            None
        })
        .await
        .map(|_| ())
    }

    /// With a shared server: the heartbeat and takeover of jobs, for as long as the guard lives.
    fn share_jobs(&self) -> Option<AbortOnDrop> {
        self.state.jobs.shared()?;
        let task = tokio::spawn(crate::api::jobs::takeover::share_jobs(
            self.state.clone(),
            self.router.clone(),
        ));
        Some(AbortOnDrop(task.abort_handle()))
    }

    /// Serves until `shutdown` completes; then, within `grace` in all: takes no new job and
    /// finishes the running ones (serving on meanwhile, so that their clients can fetch the
    /// answers), closes idle connections and finishes the requests in flight
    /// ([`crate::api::jobs::stopping`]). Says what it could not finish.
    pub async fn run_until_with_grace(
        self,
        shutdown: impl Future<Output = ()> + Send + 'static,
        grace: Duration,
    ) -> std::io::Result<Stopped> {
        let _sharing = self.share_jobs();
        let state = self.state.clone();
        let (report, drained) = tokio::sync::oneshot::channel();
        let draining = async move {
            shutdown.await;
            let deadline = std::time::Instant::now() + grace;
            let _ = report.send(crate::api::jobs::stopping::drain(&state, deadline).await);
            Some(deadline.saturating_duration_since(std::time::Instant::now()))
        };
        let requests_finished = crate::machinery::server::serve(
            self.listener,
            self.router,
            self.connection_limits,
            draining,
        )
        .await?;
        Ok(Stopped {
            requests_finished,
            jobs: drained.await.unwrap_or_default(),
        })
    }
}

/// How the service stopped.
#[derive(Debug)]
pub struct Stopped {
    /// Every request in flight finished within the grace.
    pub requests_finished: bool,
    pub jobs: crate::api::jobs::stopping::JobsDrain,
}

impl Stopped {
    /// Nothing was left unfinished.
    pub fn is_clean(&self) -> bool {
        self.requests_finished && self.jobs.abandoned.is_empty()
    }
}

/// Aborts a task when dropped.
struct AbortOnDrop(tokio::task::AbortHandle);

impl Drop for AbortOnDrop {
    fn drop(&mut self) {
        self.0.abort();
    }
}

/// Completes on SIGINT or SIGTERM. The handlers are installed when this is called, not when the
/// future is first polled (the server polls it in a task of its own): a SIGTERM that comes as
/// soon as the service says it is serving drains it rather than killing it. Call it within the
/// runtime, before saying so.
#[cfg(unix)]
pub fn shutdown_signal() -> impl Future<Output = ()> + Send + 'static {
    use tokio::signal::unix::{SignalKind, signal};
    let mut interrupt = signal(SignalKind::interrupt()).expect("installing the SIGINT handler");
    let mut terminate = signal(SignalKind::terminate()).expect("installing the SIGTERM handler");
    async move {
        tokio::select! {
            _ = interrupt.recv() => tracing::info!("SIGINT received, draining"),
            _ = terminate.recv() => tracing::info!("SIGTERM received, draining"),
        }
    }
}

/// Completes on Ctrl-C.
#[cfg(not(unix))]
pub fn shutdown_signal() -> impl Future<Output = ()> + Send + 'static {
    async {
        let _ = tokio::signal::ctrl_c().await;
        tracing::info!("Ctrl-C received, draining");
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::progress::WorkProgress;
    use crate::startup::route_layers::TimeoutPolicy;
    use axum::body::Body;
    use axum::routing::get;
    use tower::ServiceExt;

    async fn boom() -> &'static str {
        panic!("boom")
    }

    /// A router whose one handler marks its work as `mark` does, then outlasts a 100 ms timeout.
    fn timing_out(mark: fn(&WorkProgress)) -> Router {
        let handler = move |request: axum::extract::Request| async move {
            let progress = request
                .extensions()
                .get::<Arc<WorkProgress>>()
                .expect("the timeout's layer gives every request a progress")
                .clone();
            mark(&progress);
            tokio::time::sleep(Duration::from_secs(5)).await;
            "late"
        };
        let policy = TimeoutPolicy {
            limit: Duration::from_millis(100),
            metrics: Arc::new(Metrics::new()),
            pool: WorkerPool::new(1, 1),
        };
        Router::new()
            .route("/slow", get(handler))
            .layer(axum::middleware::from_fn(
                move |request, next: axum::middleware::Next| {
                    let policy = policy.clone();
                    async move { policy.run(request, |request| next.run(request)).await }
                },
            ))
    }

    async fn timeout_problem(router: Router) -> (Option<String>, serde_json::Value) {
        let request = Request::builder().uri("/slow").body(Body::empty()).unwrap();
        let response = router.oneshot(request).await.unwrap();
        assert_eq!(response.status(), 503);
        let retry_after = response
            .headers()
            .get("retry-after")
            .map(|v| v.to_str().unwrap().to_string());
        let body = axum::body::to_bytes(response.into_body(), 1 << 16)
            .await
            .unwrap();
        (retry_after, serde_json::from_slice(&body).unwrap())
    }

    // A request that timed out while waiting for a computation another runs says that it goes
    // on and that a retry may be answered from the cache; one whose own computation stopped says
    // how far it got and that a retry takes as long, and points at jobs.
    #[tokio::test]
    async fn a_timeout_says_whether_the_work_goes_on() {
        let (retry_after, shared) = timeout_problem(timing_out(|p| p.waits_for_shared())).await;
        assert_eq!(shared["type"], "/problems/timeout");
        assert_eq!(shared["work_goes_on"], true);
        let detail = shared["detail"].as_str().unwrap();
        assert!(
            detail.contains("goes on") && detail.contains("from the cache"),
            "{detail}"
        );
        assert_eq!(retry_after.as_deref(), Some("1"));

        let (_, own) = timeout_problem(timing_out(|p| {
            p.plan(10);
            (0..3).for_each(|_| p.frequency_done());
        }))
        .await;
        assert_eq!(own["work_goes_on"], false);
        let detail = own["detail"].as_str().unwrap();
        assert!(detail.contains("3 of 10 frequencies"), "{detail}");
        assert!(detail.contains("Prefer: respond-async"), "{detail}");
    }

    // A panicking handler answers 500 problem+json, and the router keeps serving.
    #[tokio::test]
    async fn a_panic_becomes_a_500_problem_and_serving_goes_on() {
        let router = Router::new()
            .route("/boom", get(boom))
            .route("/fine", get(|| async { "fine" }))
            .layer(panic_to_problem());
        let request = |path: &str| Request::builder().uri(path).body(Body::empty()).unwrap();
        let response = router.clone().oneshot(request("/boom")).await.unwrap();
        assert_eq!(response.status(), 500);
        assert_eq!(
            response.headers()["content-type"],
            "application/problem+json"
        );
        let body = axum::body::to_bytes(response.into_body(), 1 << 16)
            .await
            .unwrap();
        let problem: serde_json::Value = serde_json::from_slice(&body).unwrap();
        assert_eq!(problem["type"], "/problems/internal");
        let response = router.oneshot(request("/fine")).await.unwrap();
        assert_eq!(response.status(), 200);
    }
}
