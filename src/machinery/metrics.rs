//! Service metrics for `GET /metrics` (OpenMetrics text, which Prometheus scrapes): requests by
//! route and status, latency histograms by route, worker queue depth, shed and timed-out requests,
//! jobs held by state.

use std::borrow::Cow;
use std::sync::Mutex;
use std::time::Instant;

use axum::extract::{MatchedPath, Request, State};
use axum::http::Method;
use axum::middleware::Next;
use axum::response::Response;
use prometheus_client::encoding::EncodeLabelSet;
use prometheus_client::encoding::text::encode;
use prometheus_client::metrics::counter::Counter;
use prometheus_client::metrics::family::Family;
use prometheus_client::metrics::gauge::Gauge;
use prometheus_client::metrics::histogram::{Histogram, exponential_buckets};
use prometheus_client::registry::Registry;

use crate::machinery::jobs::JobRegistry;
use crate::machinery::worker_pool::WorkerPool;

#[derive(Clone, Debug, Hash, PartialEq, Eq, EncodeLabelSet)]
pub(crate) struct RequestLabels {
    pub route: String,
    /// The standard methods' own names, without an allocation per request.
    pub method: Cow<'static, str>,
    pub status: u16,
}

#[derive(Clone, Debug, Hash, PartialEq, Eq, EncodeLabelSet)]
pub(crate) struct RouteLabels {
    pub route: String,
}

#[derive(Clone, Debug, Hash, PartialEq, Eq, EncodeLabelSet)]
pub(crate) struct JobLabels {
    /// `queued`, `running` or `finished`.
    pub state: &'static str,
}

#[derive(Debug)]
pub struct Metrics {
    registry: Mutex<Registry>,
    requests: Family<RequestLabels, Counter>,
    latency: Family<RouteLabels, Histogram>,
    queue_depth: Gauge,
    running_jobs: Gauge,
    shed: Counter,
    timeouts: Counter,
    jobs: Family<JobLabels, Gauge>,
}

impl Default for Metrics {
    fn default() -> Self {
        Self::new()
    }
}

impl Metrics {
    pub fn new() -> Self {
        let mut registry = Registry::with_prefix("tvi");
        let requests = Family::<RequestLabels, Counter>::default();
        // 100 µs to about 13 s, doubling.
        let latency = Family::<RouteLabels, Histogram>::new_with_constructor(|| {
            Histogram::new(exponential_buckets(1e-4, 2.0, 18))
        });
        let (queue_depth, running_jobs) = (Gauge::default(), Gauge::default());
        let (shed, timeouts) = (Counter::default(), Counter::default());
        registry.register(
            "http_requests",
            "HTTP requests answered, by route, method and status",
            requests.clone(),
        );
        registry.register(
            "http_request_duration_seconds",
            "Time to answer a request, by route",
            latency.clone(),
        );
        registry.register(
            "worker_queue_depth",
            "Requests admitted and waiting for a worker",
            queue_depth.clone(),
        );
        registry.register(
            "worker_running_jobs",
            "Requests being computed by workers",
            running_jobs.clone(),
        );
        registry.register(
            "shed_requests",
            "Requests refused with 503 because the worker queue was full",
            shed.clone(),
        );
        registry.register(
            "timed_out_requests",
            "Requests answered 503 because they exceeded the request timeout",
            timeouts.clone(),
        );
        let jobs = Family::<JobLabels, Gauge>::default();
        registry.register(
            "jobs",
            "Jobs (Prefer: respond-async) held, by state: queued, running, finished",
            jobs.clone(),
        );
        Self {
            jobs,
            registry: Mutex::new(registry),
            requests,
            latency,
            queue_depth,
            running_jobs,
            shed,
            timeouts,
        }
    }

    /// Shows the persistent model store's counters (`tvi_model_store_*`).
    pub(crate) fn register_model_store(
        &self,
        counters: &crate::machinery::model_store::StoreCounters,
    ) {
        let mut registry = self.registry.lock().expect("metrics registry lock");
        counters.register(&mut registry);
    }

    /// Shows the shared cache's connection counters (`tvi_valkey_*`).
    pub(crate) fn register_valkey(
        &self,
        counters: &crate::machinery::valkey_connection::ValkeyCounters,
    ) {
        let mut registry = self.registry.lock().expect("metrics registry lock");
        counters.register(&mut registry);
    }

    pub(crate) fn record_shed(&self) {
        self.shed.inc();
    }

    pub(crate) fn record_timeout(&self) {
        self.timeouts.inc();
    }

    /// The metrics as OpenMetrics text, with the pool's and the jobs' gauges read now.
    pub(crate) fn render(&self, pool: &WorkerPool, jobs: &JobRegistry) -> String {
        self.queue_depth.set(pool.queue_depth() as i64);
        self.running_jobs.set(pool.running_jobs() as i64);
        let (queued, running, finished) = jobs.counts();
        for (state, count) in [
            ("queued", queued),
            ("running", running),
            ("finished", finished),
        ] {
            self.jobs
                .get_or_create(&JobLabels { state })
                .set(count as i64);
        }
        let mut text = String::new();
        let registry = self.registry.lock().expect("metrics registry lock");
        encode(&mut text, &registry).expect("writing to a String does not fail");
        text
    }
}

/// Route layer: counts each answered request and its latency under its route template.
/// A method's label: a static name for the standard ones.
fn method_label(method: &Method) -> Cow<'static, str> {
    static STANDARD: [Method; 9] = [
        Method::GET,
        Method::POST,
        Method::PUT,
        Method::DELETE,
        Method::HEAD,
        Method::OPTIONS,
        Method::CONNECT,
        Method::PATCH,
        Method::TRACE,
    ];
    match STANDARD.iter().find(|standard| *standard == method) {
        Some(standard) => Cow::Borrowed(standard.as_str()),
        None => Cow::Owned(method.to_string()),
    }
}

pub async fn track(
    State(metrics): State<std::sync::Arc<Metrics>>,
    request: Request,
    next: Next,
) -> Response {
    let started = Instant::now();
    let route = request
        .extensions()
        .get::<MatchedPath>()
        .map_or_else(|| "unmatched".to_string(), |p| p.as_str().to_string());
    let method = method_label(request.method());
    let response = next.run(request).await;
    let mut labels = RouteLabels { route };
    metrics
        .latency
        .get_or_create(&labels)
        .observe(started.elapsed().as_secs_f64());
    metrics
        .requests
        .get_or_create(&RequestLabels {
            route: std::mem::take(&mut labels.route),
            method,
            status: response.status().as_u16(),
        })
        .inc();
    response
}
