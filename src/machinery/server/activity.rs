//! What a connection is doing, shared by its IO, its requests and its task: when its pending
//! request head began, when it last moved a byte, how many requests it has in flight, and
//! whether the registry chose it to make room for a newcomer.

use std::pin::Pin;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::task::{Context, Poll};
use std::time::{Duration, Instant};

use axum::body::Body;
use tokio::sync::Notify;

use super::http2::{StreamSlot, StreamWatch};
use super::{ConnectionLimits, NONE};

/// How long a connection that waits for a request head (silent or part-sent) may stay while
/// connections are scarce.
const HEAD_WAIT_UNDER_PRESSURE: Duration = Duration::from_secs(1);

/// While draining for shutdown, how long a connection with nothing in flight may go without
/// writing a byte before it is taken to be stuck (an HTTP/2 answer queued behind a closed window).
const DRAIN_STALL: Duration = Duration::from_secs(1);

/// Why a connection without a request in flight is not doing anything, in the order in which
/// connections are closed for a newcomer when the cap is reached.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(super) enum Unproductive {
    /// It sent part of a request head (a one-byte client, or a slow one).
    HeadIncomplete,
    /// It finished its requests and waits on keep-alive.
    Idle,
    /// It has sent nothing yet: possibly a genuine client whose head is on its way, so last.
    Silent,
}

pub(super) struct Activity {
    epoch: Instant,
    pub(super) in_flight: AtomicUsize,
    /// Milliseconds since `epoch` of the last byte moved or response finished.
    last_activity_ms: AtomicU64,
    /// Milliseconds since `epoch` at which an unfinished request head began, or `NONE`.
    head_started_ms: AtomicU64,
    /// Whether the client has sent anything at all.
    spoke: AtomicBool,
    /// Set (under the registry's lock) once the connection was chosen to make room.
    pub(super) evicted: AtomicBool,
    /// Wakes the connection's task when it is evicted.
    pub(super) eviction: Notify,
}

impl Activity {
    pub(super) fn new() -> Self {
        // A new connection owes its first request head from the moment it is accepted.
        Self {
            epoch: Instant::now(),
            in_flight: AtomicUsize::new(0),
            last_activity_ms: AtomicU64::new(0),
            head_started_ms: AtomicU64::new(0),
            spoke: AtomicBool::new(false),
            evicted: AtomicBool::new(false),
            eviction: Notify::new(),
        }
    }

    fn now_ms(&self) -> u64 {
        self.epoch.elapsed().as_millis() as u64
    }

    fn since(&self, then_ms: u64) -> Duration {
        Duration::from_millis(self.now_ms().saturating_sub(then_ms))
    }

    pub(super) fn bytes_read(&self) {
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

    pub(super) fn bytes_written(&self) {
        self.last_activity_ms
            .store(self.now_ms(), Ordering::Relaxed);
    }

    /// What the connection waits for and since how long; `None` while a request is in flight.
    pub(super) fn unproductive(&self) -> Option<(Unproductive, Duration)> {
        if self.in_flight.load(Ordering::Acquire) > 0 {
            return None;
        }
        let head = self.head_started_ms.load(Ordering::Acquire);
        if head != NONE {
            let kind = if self.spoke.load(Ordering::Relaxed) {
                Unproductive::HeadIncomplete
            } else {
                Unproductive::Silent
            };
            return Some((kind, self.since(head)));
        }
        let idle = self.since(self.last_activity_ms.load(Ordering::Relaxed));
        Some((Unproductive::Idle, idle))
    }

    /// Why the connection should close now, if it should.
    pub(super) fn expired(
        &self,
        limits: &ConnectionLimits,
        under_pressure: bool,
    ) -> Option<&'static str> {
        let (kind, waited) = self.unproductive()?;
        match kind {
            Unproductive::Idle if under_pressure => Some("idle while connections are scarce"),
            Unproductive::Idle => (waited > limits.idle_timeout).then_some("idle"),
            // While connections are scarce, one that has not sent its head for a while goes first.
            _ if under_pressure && waited > HEAD_WAIT_UNDER_PRESSURE => {
                Some("no request head while connections are scarce")
            }
            _ => (waited > limits.header_read_timeout).then_some("request head too slow"),
        }
    }

    /// While draining: nothing in flight and nothing written for a while, so whatever is still
    /// queued for the client will not leave before the grace runs out.
    pub(super) fn stuck_while_draining(&self) -> bool {
        self.in_flight.load(Ordering::Acquire) == 0
            && self.since(self.last_activity_ms.load(Ordering::Relaxed)) > DRAIN_STALL
    }
}

/// Counts a request from its complete head until its response body is dropped.
pub(super) struct InFlight(Arc<Activity>);

impl InFlight {
    pub(super) fn start(activity: &Arc<Activity>) -> Self {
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

/// A response body that keeps its request counted as in flight until it is sent or dropped,
/// and, on HTTP/2, tells its stream's watchdog when it waits for the client's window.
pub(super) struct CountedBody {
    inner: Body,
    _in_flight: InFlight,
    stream: Option<Arc<StreamWatch>>,
    _slot: Option<StreamSlot>,
}

impl CountedBody {
    pub(super) fn new(
        inner: Body,
        in_flight: InFlight,
        stream: Option<Arc<StreamWatch>>,
        slot: Option<StreamSlot>,
    ) -> Self {
        if let Some(stream) = &stream {
            // Until hyper takes the first frame, the answer waits for the client.
            stream.waiting();
        }
        Self {
            inner,
            _in_flight: in_flight,
            stream,
            _slot: slot,
        }
    }
}

impl http_body::Body for CountedBody {
    type Data = axum::body::Bytes;
    type Error = axum::Error;

    fn poll_frame(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
    ) -> Poll<Option<Result<http_body::Frame<Self::Data>, Self::Error>>> {
        let this = &mut *self;
        if let Some(stream) = &this.stream {
            stream.taken();
        }
        let frame = Pin::new(&mut this.inner).poll_frame(cx);
        if let (Some(stream), Poll::Ready(Some(Ok(_)))) = (&this.stream, &frame) {
            // hyper asks for the next frame only once the stream has window for this one.
            stream.waiting();
        }
        frame
    }

    fn is_end_stream(&self) -> bool {
        self.inner.is_end_stream()
    }

    fn size_hint(&self) -> http_body::SizeHint {
        self.inner.size_hint()
    }
}
