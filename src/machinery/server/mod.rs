//! The connection layer under the router: accepts TCP connections up to a cap and serves each
//! with hyper (HTTP/1.1; HTTP/2 with prior knowledge only when configured, then bounded, see
//! [`http2`]). A connection is closed when its request head does not arrive in time, when it
//! sits idle too long between requests, when its client stops reading an answer, or when a
//! newcomer needs its place at the cap and it is doing nothing; on shutdown every connection
//! without a request in flight is closed at once and the others finish theirs.

mod activity;
mod http2;
mod monitored_stream;
mod registry;

use std::convert::Infallible;
use std::future::Future;
use std::pin::Pin;
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::Duration;

use axum::Router;
use axum::body::Body;
use hyper::body::Incoming;
use hyper_util::rt::TokioIo;
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::{mpsc, watch};
use tower::ServiceExt;

use activity::{Activity, CountedBody, InFlight};
use http2::{StreamExecutor, StreamSlots};
use monitored_stream::MonitoredStream;
use registry::{Registration, Registry};

pub use http2::MAX_CONCURRENT_STREAMS as HTTP2_MAX_CONCURRENT_STREAMS;

/// "No head started" / "not waiting": the unset value of a connection's millisecond stamps.
const NONE: u64 = u64::MAX;

/// What a connection may cost the service.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConnectionLimits {
    /// Open connections at most; at the cap a newcomer takes the place of one without a
    /// request in flight, and is answered 503 and closed when there is none. Also the number
    /// of HTTP/2 streams in flight over all connections.
    pub max_connections: usize,
    /// From a connection's start, or from the first byte of a later request, until its head
    /// (request line and headers) is complete.
    pub header_read_timeout: Duration,
    /// Longest wait for the next request on a keep-alive connection.
    pub idle_timeout: Duration,
    /// Longest a write may wait for a client that does not read its answer (on HTTP/2, for a
    /// stream's flow-control window).
    pub write_timeout: Duration,
    /// Whether HTTP/2 with prior knowledge is served; without, only HTTP/1.1.
    pub http2: bool,
}

/// Above this share of `max_connections` in use, idle keep-alive connections are closed at once
/// and those still waiting for a request head after a second.
const PRESSURE_SHARE: f64 = 0.75;

/// The body of the connection layer's 503s: the `overloaded` problem of `crate::api::http::problem`
/// (same type and title, as its test there checks), written here because the answer goes out
/// before any router runs.
pub(crate) fn overloaded_problem(detail: &str) -> String {
    serde_json::json!({
        "type": "/problems/overloaded",
        "title": "Service overloaded",
        "status": 503,
        "detail": detail,
        "errors": []
    })
    .to_string()
}

/// The answer to a connection over the cap, written once without waiting, then closed.
fn over_capacity() -> &'static [u8] {
    static ANSWER: std::sync::LazyLock<Vec<u8>> = std::sync::LazyLock::new(|| {
        let body = overloaded_problem(
            "the service has as many connections open as it allows (--max-connections), each \
             with a request in flight; retry later",
        );
        format!(
            "HTTP/1.1 503 Service Unavailable\r\ncontent-type: application/problem+json\r\n\
             retry-after: 1\r\nconnection: close\r\ncontent-length: {}\r\n\r\n{body}",
            body.len()
        )
        .into_bytes()
    });
    &ANSWER
}

/// How often a connection checks its deadlines.
fn check_period(limits: &ConnectionLimits) -> Duration {
    (limits.header_read_timeout.min(limits.idle_timeout) / 4)
        .clamp(Duration::from_millis(20), Duration::from_secs(1))
}

/// Serves `router` on `listener` until `shutdown` completes; then stops accepting, closes every
/// connection without a request in flight, and waits for the others at most the grace
/// `shutdown` ended with (forever with none). `Ok(true)` when every connection finished.
pub async fn serve(
    listener: TcpListener,
    router: Router,
    limits: ConnectionLimits,
    shutdown: impl Future<Output = Option<Duration>> + Send + 'static,
) -> std::io::Result<bool> {
    let (stop, stopping) = watch::channel(false);
    let (grace_tx, grace_rx) = tokio::sync::oneshot::channel();
    tokio::spawn(async move {
        // Sent when this task ends in any way (a drain that panicked included): the server
        // stops, with no grace beyond what was spent.
        struct StopOnDrop(watch::Sender<bool>);
        impl Drop for StopOnDrop {
            fn drop(&mut self) {
                let _ = self.0.send(true);
            }
        }
        let _stop = StopOnDrop(stop);
        let grace = shutdown.await;
        let _ = grace_tx.send(grace);
    });
    // Every connection task holds a sender; all dropped means all connections are closed.
    let (open_tx, mut all_closed) = mpsc::channel::<()>(1);
    let registry = Arc::new(Registry::default());
    let streams = StreamSlots::new(limits.max_connections);
    let mut accept_stopping = stopping.clone();
    loop {
        let accepted = tokio::select! {
            accepted = listener.accept() => accepted,
            _ = accept_stopping.wait_for(|stopped| *stopped) => break,
        };
        let stream = match accepted {
            Ok((stream, _)) => stream,
            Err(error) => {
                // Out of file descriptors or a connection reset before accept: wait a little
                // rather than spin.
                tracing::warn!(%error, "accept failed");
                tokio::time::sleep(Duration::from_millis(50)).await;
                continue;
            }
        };
        let Some(registration) = registry.admit(limits.max_connections) else {
            let _ = stream.try_write(over_capacity());
            continue;
        };
        let connection = Connection {
            registration,
            _closed: open_tx.clone(),
            limits,
            streams: streams.clone(),
        };
        tokio::spawn(connection.run(stream, router.clone(), stopping.clone()));
    }
    drop(listener);
    drop(open_tx);
    // No grace said (the drain panicked): none left.
    match grace_rx.await.unwrap_or(Some(Duration::ZERO)) {
        None => {
            all_closed.recv().await;
            Ok(true)
        }
        Some(grace) => Ok(tokio::time::timeout(grace, all_closed.recv()).await.is_ok()),
    }
}

/// One accepted connection's share of the server.
struct Connection {
    registration: Registration,
    _closed: mpsc::Sender<()>,
    limits: ConnectionLimits,
    streams: Arc<StreamSlots>,
}

impl Connection {
    async fn run(self, stream: TcpStream, router: Router, mut stopping: watch::Receiver<bool>) {
        let _ = stream.set_nodelay(true);
        let activity = self.registration.activity.clone();
        let io = MonitoredStream::new(stream, activity.clone(), self.limits.write_timeout);
        let service = RequestService {
            router,
            activity: activity.clone(),
            streams: self.streams.clone(),
        };
        let executor = StreamExecutor {
            write_timeout: self.limits.write_timeout,
            stopping: stopping.clone(),
        };
        let builder = http2::connection_builder(&self.limits, executor);
        let connection = builder.serve_connection(TokioIo::new(io), service);
        tokio::pin!(connection);
        let mut ticks = tokio::time::interval(check_period(&self.limits));
        let pressure = (PRESSURE_SHARE * self.limits.max_connections as f64).ceil() as usize;
        let mut draining = false;
        loop {
            tokio::select! {
                result = connection.as_mut() => {
                    if let Err(error) = result {
                        tracing::debug!(%error, "connection ended with an error");
                    }
                    break;
                }
                _ = stopping.wait_for(|stopped| *stopped), if !draining => {
                    if activity.in_flight.load(Ordering::Acquire) == 0 {
                        break;
                    }
                    // Finish the requests in flight, then close.
                    connection.as_mut().graceful_shutdown();
                    draining = true;
                }
                () = activity.eviction.notified() => {
                    tracing::debug!("closing connection: a newcomer needs its place");
                    break;
                }
                _ = ticks.tick() => {
                    if draining && activity.stuck_while_draining() {
                        tracing::debug!("closing connection: its answer is not leaving");
                        break;
                    }
                    let under_pressure = self.registration.open_connections() > pressure;
                    if let Some(reason) = activity.expired(&self.limits, under_pressure) {
                        tracing::debug!(reason, "closing connection");
                        break;
                    }
                }
            }
        }
    }
}

/// The router behind a connection, counting each request as in flight until its answer is
/// sent, and giving each HTTP/2 stream a place in the streams budget or a 503.
#[derive(Clone)]
struct RequestService {
    router: Router,
    activity: Arc<Activity>,
    streams: Arc<StreamSlots>,
}

impl hyper::service::Service<hyper::Request<Incoming>> for RequestService {
    type Response = hyper::Response<CountedBody>;
    type Error = Infallible;
    type Future = Pin<Box<dyn Future<Output = Result<Self::Response, Infallible>> + Send>>;

    fn call(&self, request: hyper::Request<Incoming>) -> Self::Future {
        let in_flight = InFlight::start(&self.activity);
        let slot =
            (request.version() == hyper::Version::HTTP_2).then(|| self.streams.try_acquire());
        let router = self.router.clone();
        Box::pin(async move {
            // Read inside the stream's own task, where hyper's executor set it.
            let stream = http2::current_stream();
            let response = match slot {
                Some(None) => http2::streams_exhausted(),
                _ => router
                    .oneshot(request.map(Body::new))
                    .await
                    .unwrap_or_else(|never: Infallible| match never {}),
            };
            Ok(response.map(|inner| CountedBody::new(inner, in_flight, stream, slot.flatten())))
        })
    }
}
