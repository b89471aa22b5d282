//! A 405 that names the methods the resource allows, in its problem and in `Allow` (RFC 9110
//! §15.5.6).
//!
//! axum's router writes `Allow` itself, but only after every layer of the route has answered:
//! the method-not-allowed fallback cannot see it. This middleware wraps the whole router, so it
//! reads the header axum wrote and puts the methods into the problem's detail.

use axum::extract::Request;
use axum::http::{StatusCode, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

use crate::api::http::problem::ApiError;

/// Middleware around the whole router: a 405 gets a problem naming the request's method and the
/// allowed ones; its headers (`Allow`, the request id, CORS) stay as they were.
pub(crate) async fn name_allowed_methods(request: Request, next: Next) -> Response {
    // A `Method` clone copies a tag for the standard methods: no allocation on the way.
    let method = request.method().clone();
    let response = next.run(request).await;
    if response.status() != StatusCode::METHOD_NOT_ALLOWED {
        return response;
    }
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
