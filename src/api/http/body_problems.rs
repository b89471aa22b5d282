//! The problems every operation that takes a body and computes may answer besides its own, in
//! one place for the OpenAPI document: each operation's `responses(…)` names [`BodyProblems`]
//! after what is its own (the 422 it words for its body), and [`JsonBodyProblems`] for the 400
//! and 415 of a JSON-only body, unless it words them for a body of other media types too.

use utoipa::IntoResponses;

use crate::api::http::problem::Problem;

/// A JSON-only body that is not JSON, not of the shape (400), or of another media type (415).
#[derive(IntoResponses)]
#[allow(dead_code)] // Never built: it describes answers `ApiError` gives.
pub(crate) enum JsonBodyProblems {
    #[response(
        status = 400,
        description = "Malformed JSON, a wrong type or an unknown field",
        content_type = "application/problem+json"
    )]
    Malformed(Problem),
    #[response(
        status = 415,
        description = "Content type is not JSON",
        content_type = "application/problem+json"
    )]
    NotJson(Problem),
}

/// A body too slow (408) or too large (413), and the service too busy or the request past its
/// time (503).
#[derive(IntoResponses)]
#[allow(dead_code)] // Never built: it describes answers `ApiError` gives.
pub(crate) enum BodyProblems {
    #[response(
        status = 408,
        description = "The body did not arrive within the body-read timeout (default 10 s)",
        content_type = "application/problem+json"
    )]
    BodyTimeout(Problem),
    #[response(
        status = 413,
        description = "Body over the size limit (default 32 MiB)",
        content_type = "application/problem+json"
    )]
    BodyTooLarge(Problem),
    #[response(
        status = 503,
        description = "Workers busy and queue full, or the request timeout (default 30 s) passed; retry after `Retry-After` seconds",
        content_type = "application/problem+json",
        headers(("Retry-After" = u64, description = "Seconds to wait"))
    )]
    Unavailable(Problem),
}
