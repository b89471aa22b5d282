//! The connection layer under the router: accepts TCP connections up to a cap and serves each
//! with hyper (HTTP/1.1, and HTTP/2 with prior knowledge). A connection is closed when its
//! request head does not arrive in time, when it sits idle too long between requests, or when
//! its client stops reading an answer; on shutdown every connection without a request in flight
//! is closed at once and the others finish theirs.

use std::convert::Infallible;
use std::future::Future;
use std::pin::Pin;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::task::{Context, Poll};
use std::time::{Duration, Instant};

use axum::Router;
use axum::body::Body;
use hyper::body::Incoming;
use hyper_util::rt::{TokioExecutor, TokioIo};
use hyper_util::server::conn::auto;
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::{mpsc, watch};
use tower::ServiceExt;

/// What a connection may cost the service.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConnectionLimits {
    /// Open connections at most; one more is answered 503 and closed at once.
    pub max_connections: usize,
    /// From a connection's start, or from the first byte of a later request, until its head
    /// (request line and headers) is complete.
    pub header_read_timeout: Duration,
    /// Longest wait for the next request on a keep-alive connection.
    pub idle_timeout: Duration,
    /// Longest a write may wait for a client that does not read its answer.
    pub write_timeout: Duration,
}

/// Above this share of `max_connections` in use, idle keep-alive connections are closed at once
/// and silent ones after [`SILENT_UNDER_PRESSURE`].
const PRESSURE_SHARE: f64 = 0.75;

/// How long a connection that has sent nothing may stay while connections are scarce.
const SILENT_UNDER_PRESSURE: Duration = Duration::from_secs(1);

/// "No head started".
const NONE: u64 = u64::MAX;

/// What a connection is doing, shared by its IO, its requests and its task.
struct Activity {
    epoch: Instant,
    in_flight: AtomicUsize,
    /// Milliseconds since `epoch` of the last byte moved or response finished.
    last_activity_ms: AtomicU64,
    /// Milliseconds since `epoch` at which an unfinished request head began, or `NONE`.
    head_started_ms: AtomicU64,
    /// Whether the client has sent anything at all.
    spoke: std::sync::atomic::AtomicBool,
}

impl Activity {
    fn new() -> Self {
        // A new connection owes its first request head from the moment it is accepted.
        Self {
            epoch: Instant::now(),
            in_flight: AtomicUsize::new(0),
            last_activity_ms: AtomicU64::new(0),
            head_started_ms: AtomicU64::new(0),
            spoke: std::sync::atomic::AtomicBool::new(false),
        }
    }

    fn now_ms(&self) -> u64 {
        self.epoch.elapsed().as_millis() as u64
    }

    fn bytes_read(&self) {
        self.spoke.store(true, Ordering::Relaxed);
        let now = self.now_ms();
        self.last_activity_ms.store(now, Ordering::Relaxed);
        if self.in_flight.load(Ordering::Acquire) == 0 {
            let _ = self.head_started_ms.compare_exchange(
                NONE,
                now,
                Ordering::AcqRel,
                Ordering::Relaxed,
            );
        }
    }

    fn bytes_written(&self) {
        self.last_activity_ms
            .store(self.now_ms(), Ordering::Relaxed);
    }

    /// Why the connection should close now, if it should.
    fn expired(&self, limits: &ConnectionLimits, under_pressure: bool) -> Option<&'static str> {
        if self.in_flight.load(Ordering::Acquire) > 0 {
            return None;
        }
        let now = self.now_ms();
        let head = self.head_started_ms.load(Ordering::Acquire);
        if head != NONE {
            let waited = Duration::from_millis(now.saturating_sub(head));
            // While connections are scarce, one that has said nothing for a while goes first.
            if under_pressure
                && !self.spoke.load(Ordering::Relaxed)
                && waited > SILENT_UNDER_PRESSURE
            {
                return Some("silent while connections are scarce");
            }
            return (waited > limits.header_read_timeout).then_some("request head too slow");
        }
        let idle = Duration::from_millis(
            now.saturating_sub(self.last_activity_ms.load(Ordering::Relaxed)),
        );
        if under_pressure {
            return Some("idle while connections are scarce");
        }
        (idle > limits.idle_timeout).then_some("idle")
    }
}

/// Counts a request from its complete head until its response body is dropped.
struct InFlight(Arc<Activity>);

impl InFlight {
    fn start(activity: &Arc<Activity>) -> Self {
        activity.in_flight.fetch_add(1, Ordering::AcqRel);
        activity.head_started_ms.store(NONE, Ordering::Release);
        Self(activity.clone())
    }
}

impl Drop for InFlight {
    fn drop(&mut self) {
        self.0.bytes_written();
        self.0.in_flight.fetch_sub(1, Ordering::AcqRel);
    }
}

/// A response body that keeps its request counted as in flight until it is sent or dropped.
struct CountedBody {
    inner: Body,
    _in_flight: InFlight,
}

impl http_body::Body for CountedBody {
    type Data = axum::body::Bytes;
    type Error = axum::Error;

    fn poll_frame(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
    ) -> Poll<Option<Result<http_body::Frame<Self::Data>, Self::Error>>> {
        Pin::new(&mut self.inner).poll_frame(cx)
    }

    fn is_end_stream(&self) -> bool {
        self.inner.is_end_stream()
    }

    fn size_hint(&self) -> http_body::SizeHint {
        self.inner.size_hint()
    }
}

/// The TCP stream, reporting activity and failing a write that waits longer than its timeout.
struct MonitoredStream {
    inner: TcpStream,
    activity: Arc<Activity>,
    write_timeout: Duration,
    write_deadline: Option<Pin<Box<tokio::time::Sleep>>>,
}

impl MonitoredStream {
    /// Once a write has been pending for the timeout, an error that closes the connection.
    fn poll_write_timeout(&mut self, cx: &mut Context<'_>) -> Poll<std::io::Result<usize>> {
        let timeout = self.write_timeout;
        let deadline = self
            .write_deadline
            .get_or_insert_with(|| Box::pin(tokio::time::sleep(timeout)));
        match deadline.as_mut().poll(cx) {
            Poll::Ready(()) => Poll::Ready(Err(std::io::Error::new(
                std::io::ErrorKind::TimedOut,
                "the client did not read its answer in time",
            ))),
            Poll::Pending => Poll::Pending,
        }
    }

    fn written(
        &mut self,
        result: Poll<std::io::Result<usize>>,
        cx: &mut Context<'_>,
    ) -> Poll<std::io::Result<usize>> {
        match result {
            Poll::Ready(result) => {
                self.write_deadline = None;
                if matches!(result, Ok(n) if n > 0) {
                    self.activity.bytes_written();
                }
                Poll::Ready(result)
            }
            Poll::Pending => self.poll_write_timeout(cx),
        }
    }
}

impl AsyncRead for MonitoredStream {
    fn poll_read(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &mut ReadBuf<'_>,
    ) -> Poll<std::io::Result<()>> {
        let before = buf.filled().len();
        let result = Pin::new(&mut self.inner).poll_read(cx, buf);
        if matches!(result, Poll::Ready(Ok(()))) && buf.filled().len() > before {
            self.activity.bytes_read();
        }
        result
    }
}

impl AsyncWrite for MonitoredStream {
    fn poll_write(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &[u8],
    ) -> Poll<std::io::Result<usize>> {
        let result = Pin::new(&mut self.inner).poll_write(cx, buf);
        self.written(result, cx)
    }

    fn poll_write_vectored(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        bufs: &[std::io::IoSlice<'_>],
    ) -> Poll<std::io::Result<usize>> {
        let result = Pin::new(&mut self.inner).poll_write_vectored(cx, bufs);
        self.written(result, cx)
    }

    fn is_write_vectored(&self) -> bool {
        self.inner.is_write_vectored()
    }

    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<std::io::Result<()>> {
        Pin::new(&mut self.inner).poll_flush(cx)
    }

    fn poll_shutdown(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<std::io::Result<()>> {
        Pin::new(&mut self.inner).poll_shutdown(cx)
    }
}

/// The answer to a connection over the cap, written once without waiting, then closed.
fn over_capacity() -> &'static [u8] {
    static ANSWER: std::sync::LazyLock<Vec<u8>> = std::sync::LazyLock::new(|| {
        let body = serde_json::json!({
            "type": "/problems/overloaded",
            "title": "Overloaded",
            "status": 503,
            "detail": "the service has as many connections open as it allows (--max-connections); retry later",
            "errors": []
        })
        .to_string();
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
/// connection without a request in flight, and waits for the others at most `grace` (forever
/// without). `Ok(true)` when every connection finished.
pub async fn serve(
    listener: TcpListener,
    router: Router,
    limits: ConnectionLimits,
    shutdown: impl Future<Output = ()> + Send + 'static,
    grace: Option<Duration>,
) -> std::io::Result<bool> {
    let (stop, stopping) = watch::channel(false);
    tokio::spawn(async move {
        shutdown.await;
        let _ = stop.send(true);
    });
    // Every connection task holds a sender; all dropped means all connections are closed.
    let (open_tx, mut all_closed) = mpsc::channel::<()>(1);
    let open = Arc::new(AtomicUsize::new(0));
    let mut builder = auto::Builder::new(TokioExecutor::new());
    builder.http1().keep_alive(true);
    let builder = Arc::new(builder);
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
        if open.load(Ordering::Acquire) >= limits.max_connections {
            let _ = stream.try_write(over_capacity());
            continue;
        }
        open.fetch_add(1, Ordering::AcqRel);
        let connection = Connection {
            open: open.clone(),
            _closed: open_tx.clone(),
            limits,
        };
        tokio::spawn(connection.run(stream, router.clone(), builder.clone(), stopping.clone()));
    }
    drop(listener);
    drop(open_tx);
    match grace {
        None => {
            all_closed.recv().await;
            Ok(true)
        }
        Some(grace) => Ok(tokio::time::timeout(grace, all_closed.recv()).await.is_ok()),
    }
}

/// One accepted connection's share of the server.
struct Connection {
    open: Arc<AtomicUsize>,
    _closed: mpsc::Sender<()>,
    limits: ConnectionLimits,
}

impl Connection {
    async fn run(
        self,
        stream: TcpStream,
        router: Router,
        builder: Arc<auto::Builder<TokioExecutor>>,
        mut stopping: watch::Receiver<bool>,
    ) {
        let _ = stream.set_nodelay(true);
        let activity = Arc::new(Activity::new());
        let io = MonitoredStream {
            inner: stream,
            activity: activity.clone(),
            write_timeout: self.limits.write_timeout,
            write_deadline: None,
        };
        let requests = activity.clone();
        let service = hyper::service::service_fn(move |request: hyper::Request<Incoming>| {
            let in_flight = InFlight::start(&requests);
            let router = router.clone();
            async move {
                let response = router
                    .oneshot(request.map(Body::new))
                    .await
                    .unwrap_or_else(|never: Infallible| match never {});
                Ok::<_, Infallible>(response.map(|inner| CountedBody {
                    inner,
                    _in_flight: in_flight,
                }))
            }
        });
        let connection = builder.serve_connection_with_upgrades(TokioIo::new(io), service);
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
                    // Finish the request in flight, then close.
                    connection.as_mut().graceful_shutdown();
                    draining = true;
                }
                _ = ticks.tick() => {
                    let under_pressure = self.open.load(Ordering::Acquire) > pressure;
                    if let Some(reason) = activity.expired(&self.limits, under_pressure) {
                        tracing::debug!(reason, "closing connection");
                        break;
                    }
                }
            }
        }
        self.open.fetch_sub(1, Ordering::AcqRel);
    }
}
