//! An answer written to the socket while a worker serialises it: the worker writes into a
//! [`ChunkWriter`], which holds the first [`WHOLE_UP_TO_BYTES`]; an answer that fits is sent whole
//! (with its length); a longer one becomes a streamed body of 1 MiB chunks, at most
//! [`CHUNKS_IN_FLIGHT`] ahead of the client, so that a 36 MB answer is never held whole in memory.
//! (Streaming every answer above 64 KiB cost 15–20 % more server CPU for a 3.6 MB answer than
//! sending it whole, BENCHMARKS.md: below 8 MiB, whole is cheaper and still bounded.)
//!
//! The answer's head (whole, streamed or failed) reaches the I/O side as soon as it is known;
//! a failure before the first chunk left is the caller's to answer as an error, one after it
//! ends the body early, which the client sees as a cut connection.

use std::io;
use std::pin::Pin;
use std::task::{Context, Poll};
use std::time::Duration;

use axum::body::Bytes;
use http_body::{Body, Frame, SizeHint};
use tokio::sync::{mpsc, oneshot};

/// The largest answer sent whole, and so the first chunk of a streamed one.
pub const WHOLE_UP_TO_BYTES: usize = 8 * 1024 * 1024;
/// Size of the chunks after the first.
pub(crate) const CHUNK_BYTES: usize = 1024 * 1024;
/// Chunks a worker may be ahead of the client before it waits.
pub(crate) const CHUNKS_IN_FLIGHT: usize = 4;

/// What the I/O side learns first.
#[derive(Debug)]
pub enum Head<E> {
    /// The job ended before filling a chunk: its whole answer, or its error.
    Whole(Result<Vec<u8>, E>),
    /// The answer is longer than a chunk and arrives through the body.
    Streamed(StreamedBody),
}

/// The sending side, for the worker: an [`io::Write`].
pub struct ChunkWriter<E> {
    head: Option<oneshot::Sender<Head<E>>>,
    buffer: Vec<u8>,
    chunks: Option<mpsc::Sender<Result<Bytes, io::Error>>>,
    /// How long a worker waits for the client to take a chunk before giving up on it.
    stall_limit: Duration,
}

/// A new writer and the receiver of its head.
pub fn channel<E>(stall_limit: Duration) -> (ChunkWriter<E>, oneshot::Receiver<Head<E>>) {
    let (head_tx, head_rx) = oneshot::channel();
    let writer = ChunkWriter {
        head: Some(head_tx),
        buffer: Vec::with_capacity(64 * 1024),
        chunks: None,
        stall_limit,
    };
    (writer, head_rx)
}

fn gone() -> io::Error {
    io::Error::new(
        io::ErrorKind::BrokenPipe,
        "the client no longer reads the answer",
    )
}

impl<E> ChunkWriter<E> {
    /// Sends the full buffer as a chunk, opening the stream with the first one.
    #[cold]
    fn send_chunk(&mut self) -> io::Result<()> {
        let chunk = Bytes::from(std::mem::replace(
            &mut self.buffer,
            Vec::with_capacity(CHUNK_BYTES),
        ));
        let sender = match &self.chunks {
            Some(sender) => sender,
            None => {
                let (sender, receiver) = mpsc::channel(CHUNKS_IN_FLIGHT);
                let head = self.head.take().expect("the head is sent once");
                head.send(Head::Streamed(StreamedBody { chunks: receiver }))
                    .map_err(|_| gone())?;
                self.chunks.insert(sender)
            }
        };
        send_within(sender, Ok(chunk), self.stall_limit)
    }

    /// Ends the answer with the job's result: sends the head if it was not sent yet, or the last
    /// chunk (or the failure, which cuts the body) if it was.
    pub fn finish(mut self, result: Result<(), E>) {
        match self.head.take() {
            Some(head) => {
                let _ = head.send(Head::Whole(
                    result.map(|()| std::mem::take(&mut self.buffer)),
                ));
            }
            None => {
                let sender = self.chunks.take().expect("a streamed answer has a sender");
                let last = match result {
                    Ok(()) if self.buffer.is_empty() => return,
                    Ok(()) => Ok(Bytes::from(std::mem::take(&mut self.buffer))),
                    Err(_) => Err(io::Error::other("the answer failed while being written")),
                };
                let _ = send_within(&sender, last, self.stall_limit);
            }
        }
    }
}

/// Sends a chunk from the worker's (blocking) thread, waiting at most `limit` for the client to
/// take the ones before it.
fn send_within(
    sender: &mpsc::Sender<Result<Bytes, io::Error>>,
    chunk: Result<Bytes, io::Error>,
    limit: Duration,
) -> io::Result<()> {
    match sender.try_send(chunk) {
        Ok(()) => Ok(()),
        Err(mpsc::error::TrySendError::Closed(_)) => Err(gone()),
        Err(mpsc::error::TrySendError::Full(chunk)) => {
            let sender = sender.clone();
            tokio::runtime::Handle::current()
                .block_on(async move { tokio::time::timeout(limit, sender.send(chunk)).await })
                .map_err(|_| io::Error::new(io::ErrorKind::TimedOut, "the client stalled"))?
                .map_err(|_| gone())
        }
    }
}

impl<E> ChunkWriter<E> {
    /// Bytes the buffer may hold before it is sent.
    fn limit(&self) -> usize {
        if self.chunks.is_some() {
            CHUNK_BYTES
        } else {
            WHOLE_UP_TO_BYTES
        }
    }

    #[cold]
    fn write_all_across_chunks(&mut self, mut bytes: &[u8]) -> io::Result<()> {
        while !bytes.is_empty() {
            let taken = io::Write::write(self, bytes)?;
            bytes = &bytes[taken..];
        }
        Ok(())
    }
}

impl<E> io::Write for ChunkWriter<E> {
    fn write(&mut self, bytes: &[u8]) -> io::Result<usize> {
        let limit = self.limit();
        let taken = bytes.len().min(limit - self.buffer.len());
        self.buffer.extend_from_slice(&bytes[..taken]);
        if self.buffer.len() == limit {
            self.send_chunk()?;
        }
        Ok(taken)
    }

    // serde_json writes token by token through `write_all`: the common case, a token that fits,
    // must be an inlined copy (as `Vec<u8>`'s is), not a loop around `write` (measured: 12 % of a
    // 1,000-vehicle request's CPU before).
    #[inline]
    fn write_all(&mut self, bytes: &[u8]) -> io::Result<()> {
        if self.buffer.len() + bytes.len() < self.limit() {
            self.buffer.extend_from_slice(bytes);
            Ok(())
        } else {
            self.write_all_across_chunks(bytes)
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// The receiving side: an HTTP body of the chunks as they come.
#[derive(Debug)]
pub struct StreamedBody {
    chunks: mpsc::Receiver<Result<Bytes, io::Error>>,
}

impl Body for StreamedBody {
    type Data = Bytes;
    type Error = io::Error;

    fn poll_frame(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
    ) -> Poll<Option<Result<Frame<Bytes>, io::Error>>> {
        self.chunks
            .poll_recv(cx)
            .map(|chunk| chunk.map(|result| result.map(Frame::data)))
    }

    fn size_hint(&self) -> SizeHint {
        SizeHint::default()
    }
}

#[cfg(test)]
mod tests {
    use std::io::Write;

    use http_body_util::BodyExt;

    use super::*;

    async fn run_job(bytes: usize, fail: bool) -> Head<&'static str> {
        let (mut writer, head) = channel::<&'static str>(Duration::from_secs(5));
        tokio::task::spawn_blocking(move || {
            let data: Vec<u8> = (0..bytes).map(|i| (i % 251) as u8).collect();
            let result = writer.write_all(&data).map_err(|_| "io");
            writer.finish(result.and(if fail { Err("failed") } else { Ok(()) }));
        });
        head.await.expect("a head is always sent")
    }

    #[tokio::test]
    async fn a_short_answer_comes_whole_and_a_failure_as_the_error() {
        match run_job(1000, false).await {
            Head::Whole(Ok(bytes)) => assert_eq!(bytes.len(), 1000),
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            run_job(1000, true).await,
            Head::Whole(Err("failed"))
        ));
    }

    #[tokio::test]
    async fn a_long_answer_streams_every_byte_in_order() {
        let total = WHOLE_UP_TO_BYTES + 3 * CHUNK_BYTES + 123;
        let Head::Streamed(body) = run_job(total, false).await else {
            panic!("expected a stream");
        };
        let bytes = body.collect().await.unwrap().to_bytes();
        assert_eq!(bytes.len(), total);
        assert!(bytes.iter().enumerate().all(|(i, &b)| b == (i % 251) as u8));
    }

    #[tokio::test]
    async fn a_failure_after_the_first_chunk_cuts_the_body() {
        let Head::Streamed(body) = run_job(WHOLE_UP_TO_BYTES + CHUNK_BYTES, true).await else {
            panic!("expected a stream");
        };
        assert!(body.collect().await.is_err());
    }

    #[tokio::test]
    async fn a_client_that_goes_away_frees_the_worker() {
        let (mut writer, head) = channel::<&'static str>(Duration::from_secs(60));
        let job = tokio::task::spawn_blocking(move || {
            let result = writer.write_all(&vec![0u8; WHOLE_UP_TO_BYTES + 20 * CHUNK_BYTES]);
            writer.finish(Ok(()));
            result
        });
        let Head::Streamed(body) = head.await.unwrap() else {
            panic!("expected a stream");
        };
        drop(body);
        let result = tokio::time::timeout(Duration::from_secs(5), job).await;
        assert!(result.expect("the worker is not held").unwrap().is_err());
    }
}
