//! A job's answer, kept and given back: the response its request had, read whole.

use axum::body::Body;
use axum::http::{HeaderValue, header};
use axum::response::{IntoResponse, Response};

use crate::api::http::problem::ApiError;
use crate::api::jobs::dto::job_path;
use crate::machinery::jobs::{JobAnswer, MAX_JOB_ANSWER_BYTES};

/// The response of a job's request as it is kept: its status, its headers but those of the
/// transfer (the kept body is whole), and its body (at most [`MAX_JOB_ANSWER_BYTES`]: a larger
/// one is kept as a 507 problem).
pub async fn kept(response: Response) -> JobAnswer {
    let (mut parts, body) = response.into_parts();
    for transfer in [header::CONTENT_LENGTH, header::TRANSFER_ENCODING] {
        parts.headers.remove(transfer);
    }
    match axum::body::to_bytes(body, MAX_JOB_ANSWER_BYTES).await {
        Ok(bytes) => JobAnswer::new(parts.status, parts.headers, bytes),
        Err(error) => {
            let too_large = std::error::Error::source(&error)
                .is_some_and(|source| source.is::<http_body_util::LengthLimitError>());
            let error = if too_large {
                ApiError::JobAnswerTooLarge {
                    limit_bytes: MAX_JOB_ANSWER_BYTES,
                }
            } else {
                // A streamed answer that failed after its head (e.g. a panic in the middle).
                ApiError::Internal(format!("the job's answer was cut: {error}"))
            };
            let (parts, body) = error.into_response().into_parts();
            // A problem is small and whole: reading it cannot fail.
            let bytes = axum::body::to_bytes(body, MAX_JOB_ANSWER_BYTES)
                .await
                .unwrap_or_default();
            JobAnswer::new(parts.status, parts.headers, bytes)
        }
    }
}

/// `error` as a job's answer, as a request answers it.
pub async fn problem(error: ApiError) -> JobAnswer {
    kept(error.into_response()).await
}

/// The kept answer of job `id`, as its request would have had it, with its place
/// (`Content-Location`, RFC 9110 §8.7).
pub fn response(id: &str, answer: &JobAnswer) -> Response {
    let mut response = Response::new(Body::from(answer.body.clone()));
    *response.status_mut() = answer.status;
    *response.headers_mut() = answer.headers.clone();
    if let Ok(location) = HeaderValue::from_str(&format!("{}/result", job_path(id))) {
        response
            .headers_mut()
            .insert(header::CONTENT_LOCATION, location);
    }
    response
}
