//! Service metrics for `GET /metrics` (OpenMetrics text, which Prometheus scrapes): requests by
//! route and status, latency histograms by route, worker queue depth, shed and timed-out requests,
//! jobs held by state.

use std::borrow::Cow;
use std::collections::HashSet;
use std::future::Future;
use std::pin::Pin;
use std::sync::{Arc, LazyLock, Mutex, RwLock};
use std::task::{Context, Poll, ready};
use std::time::Instant;

use axum::extract::MatchedPath;
use axum::http::{Method, Request, Response};
use prometheus_client::encoding::EncodeLabelSet;
use prometheus_client::encoding::text::encode;
use prometheus_client::metrics::counter::Counter;
use prometheus_client::metrics::family::Family;
use prometheus_client::metrics::gauge::Gauge;
use prometheus_client::metrics::histogram::{Histogram, exponential_buckets};
use prometheus_client::registry::Registry;
use tower::{Layer, Service};

use crate::machinery::jobs::JobRegistry;
use crate::machinery::worker_pool::WorkerPool;

#[derive(Clone, Debug, Hash, PartialEq, Eq, EncodeLabelSet)]
pub(crate) struct RequestLabels {
    pub route: &'static str,
    /// The standard methods' own names, without an allocation per request.
    pub method: Cow<'static, str>,
    pub status: u16,
}

#[derive(Clone, Debug, Hash, PartialEq, Eq, EncodeLabelSet)]
pub(crate) struct RouteLabels {
    pub route: &'static str,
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

/// Route layer: counts each answered request and its latency under its route template.
#[derive(Clone, Debug)]
pub(crate) struct TrackLayer(pub Arc<Metrics>);

impl<S> Layer<S> for TrackLayer {
    type Service = Tracked<S>;

    fn layer(&self, inner: S) -> Self::Service {
        Tracked {
            inner,
            metrics: self.0.clone(),
        }
    }
}

/// The service of [`TrackLayer`].
#[derive(Clone, Debug)]
pub(crate) struct Tracked<S> {
    inner: S,
    metrics: Arc<Metrics>,
}

impl<S, B, A> Service<Request<B>> for Tracked<S>
where
    S: Service<Request<B>, Response = Response<A>>,
{
    type Response = Response<A>;
    type Error = S::Error;
    type Future = TrackedAnswer<S::Future>;

    fn poll_ready(&mut self, cx: &mut Context<'_>) -> Poll<Result<(), Self::Error>> {
        self.inner.poll_ready(cx)
    }

    fn call(&mut self, request: Request<B>) -> Self::Future {
        let route = request
            .extensions()
            .get::<MatchedPath>()
            .map_or("unmatched", |path| route_label(path.as_str()));
        let method = method_label(request.method());
        TrackedAnswer {
            inner: self.inner.call(request),
            metrics: Some(self.metrics.clone()),
            started: Instant::now(),
            route,
            method,
        }
    }
}

pin_project_lite::pin_project! {
    /// The answer of [`Tracked`], counted when it is ready.
    pub(crate) struct TrackedAnswer<F> {
        #[pin]
        inner: F,
        metrics: Option<Arc<Metrics>>,
        started: Instant,
        route: &'static str,
        method: Cow<'static, str>,
    }
}

impl<F, A, E> Future for TrackedAnswer<F>
where
    F: Future<Output = Result<Response<A>, E>>,
{
    type Output = F::Output;

    fn poll(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<Self::Output> {
        let this = self.project();
        let answer = ready!(this.inner.poll(cx));
        if let (Ok(response), Some(metrics)) = (&answer, this.metrics.take()) {
            let route = *this.route;
            metrics
                .latency
                .get_or_create(&RouteLabels { route })
                .observe(this.started.elapsed().as_secs_f64());
            metrics
                .requests
                .get_or_create(&RequestLabels {
                    route,
                    method: std::mem::take(this.method),
                    status: response.status().as_u16(),
                })
                .inc();
        }
        Poll::Ready(answer)
    }
}

/// A route template as a label of `'static` life, kept once: the router's templates are a fixed
/// set (a request that matches none is `unmatched`), so the labels need no allocation per
/// request and the set stays as small as the route table.
fn route_label(template: &str) -> &'static str {
    static TEMPLATES: LazyLock<RwLock<HashSet<&'static str>>> = LazyLock::new(Default::default);
    let known = TEMPLATES
        .read()
        .unwrap_or_else(|p| p.into_inner())
        .get(template)
        .copied();
    if let Some(label) = known {
        return label;
    }
    let mut templates = TEMPLATES.write().unwrap_or_else(|p| p.into_inner());
    if let Some(label) = templates.get(template) {
        return label;
    }
    let label: &'static str = Box::leak(template.into());
    templates.insert(label);
    label
}

#[cfg(test)]
mod tests {
    use super::*;

    // A route template is kept once, however many requests name it: the labels of a long-running
    // service take no memory per request.
    #[test]
    fn a_route_template_is_one_label_for_every_request() {
        let first = route_label(&String::from("/jobs/{id}"));
        for _ in 0..1_000 {
            assert!(std::ptr::eq(
                first,
                route_label(&String::from("/jobs/{id}"))
            ));
        }
        assert_eq!(first, "/jobs/{id}");
        assert!(!std::ptr::eq(first, route_label("/tvi")));
    }
}
