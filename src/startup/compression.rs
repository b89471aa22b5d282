//! Compression of large answers (gzip, br or zstd, as the client's `Accept-Encoding` asks), and
//! none of its cost for a client that asks for none: tower-http's layer wraps every answer's
//! body and boxes it again even when it sends it as it is, about 2 µs, a thirtieth of a small
//! `POST /tvi` through the router (`benches/request_path.rs`, BENCHMARKS.md). A request without
//! `Accept-Encoding` skips it, and its answer gets the one header the layer would have added,
//! `Vary: Accept-Encoding` on an answer large enough to be compressed for another client.

use std::future::Future;
use std::pin::Pin;
use std::task::{Context, Poll, ready};

use axum::body::Body;
use axum::http::{HeaderValue, Request, Response, header};
use tower::{Layer, Service};
use tower_http::compression::predicate::{Predicate, SizeAbove};
use tower_http::compression::{CompressionLayer, ResponseFuture};

/// Answers at most this long are sent uncompressed: below, compressing costs more server CPU
/// than it saves (0.43 against 0.25 ms for the README's 13 KB answer, BENCHMARKS.md).
pub(crate) const COMPRESS_ABOVE_BYTES: u64 = 32 * 1024;

fn predicate() -> SizeAbove {
    SizeAbove::new(COMPRESS_ABOVE_BYTES)
}

/// The layer: tower-http's compression for requests that name encodings they accept.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct CompressLargeAnswers;

impl<S> Layer<S> for CompressLargeAnswers {
    type Service = CompressWhenAsked<S>;

    fn layer(&self, inner: S) -> Self::Service {
        CompressWhenAsked { inner }
    }
}

/// The service of [`CompressLargeAnswers`].
#[derive(Clone)]
pub(crate) struct CompressWhenAsked<S> {
    inner: S,
}

impl<S, B> Service<Request<B>> for CompressWhenAsked<S>
where
    S: Service<Request<B>, Response = Response<Body>> + Clone,
{
    type Response = Response<Body>;
    type Error = S::Error;
    type Future = Answer<S::Future>;

    fn poll_ready(&mut self, cx: &mut Context<'_>) -> Poll<Result<(), Self::Error>> {
        self.inner.poll_ready(cx)
    }

    fn call(&mut self, request: Request<B>) -> Self::Future {
        if !request.headers().contains_key(header::ACCEPT_ENCODING) {
            return Answer::AsItIs {
                inner: self.inner.call(request),
            };
        }
        // The service made ready goes to the compression; a clone takes its place.
        let clone = self.inner.clone();
        let ready = std::mem::replace(&mut self.inner, clone);
        let mut compressed = CompressionLayer::new()
            .gzip(true)
            .br(true)
            .zstd(true)
            .compress_when(predicate())
            .layer(ready);
        Answer::Compressed {
            inner: compressed.call(request),
        }
    }
}

pin_project_lite::pin_project! {
    /// The answer of [`CompressWhenAsked`].
    #[project = AnswerProjection]
    pub(crate) enum Answer<F> {
        Compressed { #[pin] inner: ResponseFuture<F, SizeAbove> },
        AsItIs { #[pin] inner: F },
    }
}

impl<F, E> Future for Answer<F>
where
    F: Future<Output = Result<Response<Body>, E>>,
{
    type Output = Result<Response<Body>, E>;

    fn poll(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<Self::Output> {
        match self.project() {
            AnswerProjection::Compressed { inner } => {
                Poll::Ready(ready!(inner.poll(cx)).map(|response| response.map(Body::new)))
            }
            AnswerProjection::AsItIs { inner } => {
                Poll::Ready(ready!(inner.poll(cx)).map(with_vary_as_compression_gives))
            }
        }
    }
}

/// The `Vary: Accept-Encoding` that tower-http's layer adds to an answer it would compress for
/// a client that accepts an encoding (the same conditions), so that a cache does not hand this
/// identity answer to such a client, nor a compressed one to this client.
fn with_vary_as_compression_gives(mut response: Response<Body>) -> Response<Body> {
    let headers = response.headers();
    let would_compress = !headers.contains_key(header::CONTENT_ENCODING)
        && !headers.contains_key(header::CONTENT_RANGE)
        && predicate().should_compress(&response);
    let varies = response
        .headers()
        .get_all(header::VARY)
        .iter()
        .any(|value| {
            let name = header::ACCEPT_ENCODING.as_str().as_bytes();
            value
                .as_bytes()
                .windows(name.len())
                .any(|part| part.eq_ignore_ascii_case(name))
        });
    if would_compress && !varies {
        response
            .headers_mut()
            .append(header::VARY, HeaderValue::from_static("accept-encoding"));
    }
    response
}
