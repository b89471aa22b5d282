//! HTTP/2, only with `--http2`: the builder's bounds, a global budget of streams in flight, and a
//! watchdog per stream that resets a stream whose answer waits for the client's flow-control
//! window longer than the write timeout (a window that stays 0 otherwise holds the stream, its
//! answer and the shutdown forever: hyper sends nothing and so no write ever times out).

use std::future::Future;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use axum::body::Body;
use axum::http::{HeaderValue, StatusCode, header};
use hyper_util::server::conn::auto;
use tokio::sync::watch;

use super::{ConnectionLimits, NONE};

/// Streams a connection may have open at once (SETTINGS_MAX_CONCURRENT_STREAMS); h2 refuses
/// more with RST_STREAM(REFUSED_STREAM).
pub const MAX_CONCURRENT_STREAMS: u32 = 16;

/// Streams a client may open and reset before the service took them, per connection.
const MAX_PENDING_ACCEPT_RESET_STREAMS: usize = 16;

/// Bytes of answer h2 may queue per stream beyond what the window lets out.
const MAX_SEND_BUF_BYTES: usize = 256 * 1024;

/// Request header block at most (SETTINGS_MAX_HEADER_LIST_SIZE), as HTTP/1.1's default buffer.
const MAX_HEADER_LIST_BYTES: u32 = 64 * 1024;

/// While shutting down, how long a stream may wait for window before it is reset.
const SHUTDOWN_STALL: Duration = Duration::from_secs(1);

tokio::task_local! {
    /// The watchdog of the HTTP/2 stream whose task is running; unset for HTTP/1.1.
    static STREAM_WATCH: Arc<StreamWatch>;
}

/// The current task's stream watchdog, when it serves an HTTP/2 stream.
pub(super) fn current_stream() -> Option<Arc<StreamWatch>> {
    STREAM_WATCH.try_with(Arc::clone).ok()
}

/// The connection builder: HTTP/1.1 only unless `limits.http2`, then bounded HTTP/2 as well.
pub(super) fn connection_builder(
    limits: &ConnectionLimits,
    executor: StreamExecutor,
) -> auto::Builder<StreamExecutor> {
    let mut builder = auto::Builder::new(executor);
    builder.http1().keep_alive(true);
    if !limits.http2 {
        // An HTTP/2 preface is then a parse error: the connection closes at once.
        return builder.http1_only();
    }
    builder
        .http2()
        .max_concurrent_streams(MAX_CONCURRENT_STREAMS)
        .max_pending_accept_reset_streams(MAX_PENDING_ACCEPT_RESET_STREAMS)
        .max_send_buf_size(MAX_SEND_BUF_BYTES)
        .max_header_list_size(MAX_HEADER_LIST_BYTES);
    builder
}

/// When an HTTP/2 stream's answer began waiting for the client, shared by its body and its
/// watchdog.
pub(super) struct StreamWatch {
    epoch: Instant,
    /// Milliseconds since `epoch` since which a frame waits for window, or `NONE`.
    waiting_since_ms: AtomicU64,
}

impl StreamWatch {
    fn new() -> Self {
        Self {
            epoch: Instant::now(),
            waiting_since_ms: AtomicU64::new(NONE),
        }
    }

    /// A frame was handed to hyper, which sends it once the window allows.
    pub(super) fn waiting(&self) {
        let now = self.epoch.elapsed().as_millis() as u64;
        self.waiting_since_ms.store(now, Ordering::Release);
    }

    /// hyper asked for the next frame: the previous one left.
    pub(super) fn taken(&self) {
        self.waiting_since_ms.store(NONE, Ordering::Release);
    }

    fn waited(&self) -> Option<Duration> {
        let since = self.waiting_since_ms.load(Ordering::Acquire);
        (since != NONE).then(|| {
            Duration::from_millis((self.epoch.elapsed().as_millis() as u64).saturating_sub(since))
        })
    }
}

/// Runs hyper's HTTP/2 stream tasks, each under a watchdog that drops the task (h2 then resets
/// the stream with CANCEL and frees what it queued) once its answer has waited for window for
/// the write timeout, or for [`SHUTDOWN_STALL`] while shutting down.
#[derive(Clone)]
pub(super) struct StreamExecutor {
    pub(super) write_timeout: Duration,
    pub(super) stopping: watch::Receiver<bool>,
}

impl<F> hyper::rt::Executor<F> for StreamExecutor
where
    F: Future<Output = ()> + Send + 'static,
{
    fn execute(&self, stream_task: F) {
        let watch = Arc::new(StreamWatch::new());
        let executor = self.clone();
        tokio::spawn(async move {
            tokio::select! {
                () = STREAM_WATCH.scope(watch.clone(), stream_task) => {}
                () = executor.until_stalled(&watch) => {
                    tracing::debug!("resetting an HTTP/2 stream: its client gave it no window");
                }
            }
        });
    }
}

impl StreamExecutor {
    async fn until_stalled(&self, watch: &StreamWatch) {
        let mut stopping = self.stopping.clone();
        let mut signal_open = true;
        loop {
            let shutting_down = *stopping.borrow_and_update();
            let limit = if shutting_down {
                self.write_timeout.min(SHUTDOWN_STALL)
            } else {
                self.write_timeout
            };
            let wait = match watch.waited() {
                Some(waited) if waited >= limit => return,
                Some(waited) => limit - waited,
                None => limit,
            };
            tokio::select! {
                () = tokio::time::sleep(wait) => {}
                changed = stopping.changed(), if signal_open && !shutting_down => {
                    signal_open = changed.is_ok();
                }
            }
        }
    }
}

/// HTTP/2 streams in flight over all connections, at most as many as connections are allowed:
/// without it, 16 streams a connection would multiply the connection cap by 16.
pub(super) struct StreamSlots {
    in_use: AtomicUsize,
    max: usize,
}

/// One stream's place in [`StreamSlots`], given back on drop.
pub(super) struct StreamSlot(Arc<StreamSlots>);

impl StreamSlots {
    pub(super) fn new(max: usize) -> Arc<Self> {
        Arc::new(Self {
            in_use: AtomicUsize::new(0),
            max,
        })
    }

    pub(super) fn try_acquire(self: &Arc<Self>) -> Option<StreamSlot> {
        let taken = self
            .in_use
            .fetch_update(Ordering::AcqRel, Ordering::Acquire, |n| {
                (n < self.max).then_some(n + 1)
            });
        taken.ok().map(|_| StreamSlot(self.clone()))
    }
}

impl Drop for StreamSlot {
    fn drop(&mut self) {
        self.0.in_use.fetch_sub(1, Ordering::AcqRel);
    }
}

/// The answer to an HTTP/2 stream over the budget of [`StreamSlots`].
pub(super) fn streams_exhausted() -> axum::response::Response {
    let body = super::overloaded_problem(
        "the service has as many HTTP/2 streams in flight as it allows (--max-connections); \
         retry later",
    );
    let mut response = axum::response::Response::new(Body::from(body));
    *response.status_mut() = StatusCode::SERVICE_UNAVAILABLE;
    let headers = response.headers_mut();
    headers.insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("application/problem+json"),
    );
    headers.insert(header::RETRY_AFTER, HeaderValue::from_static("1"));
    response
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stream_slots_stop_at_their_maximum_and_come_back_on_drop() {
        let slots = StreamSlots::new(2);
        let first = slots.try_acquire().expect("one");
        let _second = slots.try_acquire().expect("two");
        assert!(slots.try_acquire().is_none());
        drop(first);
        assert!(slots.try_acquire().is_some());
    }

    #[test]
    fn a_stream_waits_from_a_frame_handed_over_until_the_next_is_asked_for() {
        let watch = StreamWatch::new();
        assert_eq!(watch.waited(), None);
        watch.waiting();
        assert!(watch.waited().is_some());
        watch.taken();
        assert_eq!(watch.waited(), None);
    }
}
