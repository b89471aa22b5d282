//! The headers of a whole answer by its media type.

use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};

/// The media type of a CSV answer.
pub const CSV: &str = "text/csv; charset=utf-8";

/// A whole answer of this media type.
pub(crate) fn typed_response(content_type: &'static str, body: Vec<u8>) -> Response {
    (answer_headers(content_type), body).into_response()
}

/// The headers of an answer of this media type: the type, `nosniff`, and for an HTML report
/// its Content-Security-Policy (no script, nothing fetched) as a header, which a browser
/// enforces before it reads the document.
pub(crate) fn answer_headers(content_type: &'static str) -> axum::http::HeaderMap {
    let mut headers = axum::http::HeaderMap::new();
    headers.insert(header::CONTENT_TYPE, HeaderValue::from_static(content_type));
    headers.insert(
        header::X_CONTENT_TYPE_OPTIONS,
        HeaderValue::from_static("nosniff"),
    );
    if content_type.starts_with("text/html") {
        headers.insert(
            header::CONTENT_SECURITY_POLICY,
            HeaderValue::from_static(crate::api::http::html_report::POLICY),
        );
    }
    headers
}
