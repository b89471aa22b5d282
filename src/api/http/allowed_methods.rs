//! A 405 that names the methods the resource allows, in its problem and in `Allow` (RFC 9110
//! §15.5.6).
//!
//! axum's router writes `Allow` itself, but only after every layer of the route has answered:
//! the method-not-allowed fallback cannot see it. This layer wraps the whole router, so it
//! reads the header axum wrote and puts the methods into the problem's detail. A tower layer of
//! its own rather than `from_fn`: it runs on every request, and `from_fn` boxes a future and
//! clones a service for each.

use std::future::Future;
use std::pin::Pin;
use std::task::{Context, Poll, ready};

use axum::http::{Method, Request, StatusCode, header};
use axum::response::{IntoResponse, Response};
use tower::{Layer, Service};

use crate::api::http::problem::ApiError;

/// The layer around the whole router: a 405 gets a problem naming the request's method and the
/// allowed ones; its headers (`Allow`, the request id, CORS) stay as they were.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct NameAllowedMethods;

impl<S> Layer<S> for NameAllowedMethods {
    type Service = WithAllowedMethods<S>;

    fn layer(&self, inner: S) -> Self::Service {
        WithAllowedMethods { inner }
    }
}

/// The service of [`NameAllowedMethods`].
#[derive(Clone, Debug)]
pub(crate) struct WithAllowedMethods<S> {
    inner: S,
}

impl<S, B> Service<Request<B>> for WithAllowedMethods<S>
where
    S: Service<Request<B>, Response = Response>,
{
    type Response = Response;
    type Error = S::Error;
    type Future = AnswerNamingMethods<S::Future>;

    fn poll_ready(&mut self, cx: &mut Context<'_>) -> Poll<Result<(), Self::Error>> {
        self.inner.poll_ready(cx)
    }

    fn call(&mut self, request: Request<B>) -> Self::Future {
        // A `Method` clone copies a tag for the standard methods: no allocation on the way.
        let method = request.method().clone();
        AnswerNamingMethods {
            inner: self.inner.call(request),
            method,
        }
    }
}

pin_project_lite::pin_project! {
    /// The answer of [`WithAllowedMethods`].
    pub(crate) struct AnswerNamingMethods<F> {
        #[pin]
        inner: F,
        method: Method,
    }
}

impl<F, E> Future for AnswerNamingMethods<F>
where
    F: Future<Output = Result<Response, E>>,
{
    type Output = F::Output;

    fn poll(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<Self::Output> {
        let this = self.project();
        let response = ready!(this.inner.poll(cx))?;
        Poll::Ready(Ok(if response.status() == StatusCode::METHOD_NOT_ALLOWED {
            naming_allowed_methods(response, this.method)
        } else {
            response
        }))
    }
}

/// The 405 `response` with a problem naming `method` and the methods of its `Allow` header.
fn naming_allowed_methods(response: Response, method: &Method) -> Response {
    let allowed: Vec<String> = response
        .headers()
        .get(header::ALLOW)
        .and_then(|v| v.to_str().ok())
        .unwrap_or("")
        .split(',')
        .map(str::trim)
        .filter(|m| !m.is_empty())
        .map(String::from)
        .collect();
    let (mut parts, _) = response.into_parts();
    let (_, body) = ApiError::MethodNotAllowed {
        method: Some(method.to_string()),
        allowed,
    }
    .into_response()
    .into_parts();
    // The length was the old body's.
    parts.headers.remove(header::CONTENT_LENGTH);
    Response::from_parts(parts, body)
}
