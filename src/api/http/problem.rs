//! The service's one error type and its mapping to HTTP: every error is
//! `application/problem+json` (RFC 9457) and names the offending fields as JSON pointers.

use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use utoipa::ToSchema;

use crate::domain::progress::ProgressSnapshot;

/// Media type of every error body (RFC 9457 §3).
pub(crate) const PROBLEM_JSON: &str = "application/problem+json";

/// One offending field.
#[derive(Clone, Debug, PartialEq, Serialize, ToSchema)]
pub struct FieldError {
    /// JSON pointer (RFC 6901) into the request body; `""` for the whole body.
    #[schema(example = "/vehicles/2/measurements/0/velocity_level/frequencies_hz/5")]
    pub pointer: String,
    /// What is wrong with it.
    #[schema(
        example = "11 Hz is not a one-third-octave band centre (nearest: 10 Hz, exact 10.0000 Hz; tolerance ±3 %)"
    )]
    pub detail: String,
}

impl FieldError {
    /// The pointer and detail are cut to [`MAX_POINTER_CHARS`] and [`MAX_DETAIL_CHARS`]: an error
    /// quotes at most a short excerpt of the input it is about (a 1 MB CSV label repeated in 300
    /// errors once made a 600 MB answer).
    pub fn new(pointer: impl Into<String>, detail: impl Into<String>) -> Self {
        Self {
            pointer: bounded(pointer.into(), MAX_POINTER_CHARS),
            detail: bounded(detail.into(), MAX_DETAIL_CHARS),
        }
    }
}

/// Longest `detail` of a problem or of one of its fields, in characters.
pub(crate) const MAX_DETAIL_CHARS: usize = 600;
/// Longest `pointer`, in characters (a CSV column name is part of its pointer).
pub(crate) const MAX_POINTER_CHARS: usize = 200;
/// Longest excerpt of the input an error message quotes, in characters.
pub(crate) const MAX_EXCERPT_CHARS: usize = 60;

/// The first `max_chars` characters of `text`, and how many bytes were left out.
pub(crate) fn excerpt(text: &str, max_chars: usize) -> String {
    match text.char_indices().nth(max_chars) {
        None => text.to_string(),
        Some((cut, _)) => format!("{}… ({} bytes more)", &text[..cut], text.len() - cut),
    }
}

fn bounded(text: String, max_chars: usize) -> String {
    if text.len() <= max_chars {
        text
    } else {
        excerpt(&text, max_chars)
    }
}

/// Most offending fields a problem lists: one answer must not grow with a hostile request (three
/// million bad frequencies once made a 356 MB problem).
pub(crate) const MAX_LISTED_ERRORS: usize = 100;

/// The offending fields of a request: the first [`MAX_LISTED_ERRORS`], and how many more.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FieldErrors {
    listed: Vec<FieldError>,
    omitted: usize,
}

impl FieldErrors {
    /// The same errors with their pointers rewritten (e.g. from JSON pointers into a body made
    /// from CSV to the CSV's lines).
    pub(crate) fn map_pointers(mut self, mut f: impl FnMut(&str) -> String) -> Self {
        for error in &mut self.listed {
            error.pointer = f(&error.pointer);
        }
        self
    }

    pub fn push(&mut self, error: FieldError) {
        self.push_with(|| error);
    }

    /// Makes the error only if it will be listed: past the cap an error is only counted, so a
    /// body of millions of bad rows costs no message per row.
    pub(crate) fn push_with(&mut self, make: impl FnOnce() -> FieldError) {
        if self.listed.len() < MAX_LISTED_ERRORS {
            self.listed.push(make());
        } else {
            self.omitted += 1;
        }
    }

    /// Listed and omitted together.
    pub fn len(&self) -> usize {
        self.listed.len() + self.omitted
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn listed(&self) -> &[FieldError] {
        &self.listed
    }

    pub fn omitted(&self) -> usize {
        self.omitted
    }
}

impl From<Vec<FieldError>> for FieldErrors {
    fn from(errors: Vec<FieldError>) -> Self {
        let mut collected = FieldErrors::default();
        errors.into_iter().for_each(|e| collected.push(e));
        collected
    }
}

/// Everything that can go wrong with a request.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ApiError {
    #[error("the body is not valid JSON: {detail}")]
    MalformedJson { detail: String, pointer: String },
    #[error("the body is not a valid CSV table or WAV file: {detail}")]
    MalformedBody { detail: String, pointer: String },
    #[error("a field has the wrong type or an unknown name: {detail}")]
    WrongType { detail: String, pointer: String },
    #[error("the body must be {accepted}")]
    UnsupportedMediaType {
        found: Option<String>,
        accepted: &'static str,
    },
    #[error(
        "the body exceeds the limit of {limit_bytes} bytes, the service's setting --max-body-bytes (environment variable TVI_MAX_BODY_BYTES)"
    )]
    PayloadTooLarge { limit_bytes: usize },
    #[error("the request is well-formed but cannot be computed")]
    Invalid(FieldErrors),
    #[error("all workers are busy and the queue is full")]
    Overloaded { retry_after_seconds: u64 },
    /// Overloaded with model work: admitted, this request would run into its timeout.
    #[error("{detail}")]
    Busy {
        detail: String,
        retry_after_seconds: u64,
    },
    #[error("the request took longer than the limit of {limit_seconds} s")]
    Timeout {
        limit_seconds: f64,
        /// What becomes of its work.
        work: TimedOutWork,
        /// The request ran as a job (its limit is the job time limit).
        job: bool,
    },
    #[error("the request body did not arrive within {limit_seconds} s")]
    SlowBody { limit_seconds: f64 },
    #[error("this endpoint needs `Authorization: Bearer <API key>`")]
    Unauthorized,
    #[error("the API key is not one this service accepts")]
    Forbidden,
    #[error("the service is starting: its weighting profiles are still being computed")]
    NotReady,
    #[error("no resource at {path}")]
    NotFound { path: String },
    /// A resource named by an id that is not one of `known`.
    #[error("no {what} at {path}; the known ids are {}", known.join(", "))]
    UnknownId {
        path: String,
        what: &'static str,
        known: Vec<String>,
    },
    /// Every job held is unfinished (`--max-jobs`), or the key's share is (`--max-jobs-per-key`:
    /// `per_key`).
    #[error("{}", too_many_jobs(*full))]
    TooManyJobs {
        full: crate::machinery::jobs::JobsFull,
        retry_after_seconds: u64,
    },
    /// The service is stopping (SIGTERM): it finishes the jobs it runs and takes no new one.
    #[error(
        "the service is stopping: it finishes the jobs it runs and takes no new one; submit \
         again after Retry-After seconds (to another replica, or to this one once restarted)"
    )]
    Stopping { retry_after_seconds: u64 },
    #[error(
        "no job at /jobs/{id}: it was never submitted, was submitted with another API key, was \
         cancelled, or ended more than {retention_seconds} s ago (--job-retention-seconds)"
    )]
    UnknownJob { id: String, retention_seconds: f64 },
    #[error("job {id} has not finished yet; GET /jobs/{id} reports its progress")]
    JobUnfinished { id: String },
    #[error(
        "the answer of this job is over the {limit_bytes} bytes jobs keep (64 MiB for one, \
         --job-memory-mib for all together); ask for it synchronously (large answers are \
         streamed) or for less"
    )]
    JobAnswerTooLarge { limit_bytes: usize },
    /// The answer is held by the replica that ran the job only (the shared server cannot hold
    /// it); given by the other replicas.
    #[error(
        "the answer of this job ({bytes} bytes) is larger than the shared server keeps (a \
         sixteenth of its maxmemory): only the replica that ran it holds it; ask again (a \
         retry may reach that replica), or ask for it synchronously"
    )]
    JobAnswerNotShared { bytes: usize },
    /// The shared server of jobs (`--cache-url`) cannot say whether the job exists.
    #[error(
        "the server the replicas share jobs in does not answer, or lost its records so lately \
         that this job may still be published again by the replica running it; retry after \
         Retry-After seconds"
    )]
    JobStoreUnavailable { retry_after_seconds: u64 },
    /// A job whose replica stopped and that no other replica could run again.
    #[error(
        "the replica computing this job stopped, and it cannot be run again here: {reason}; submit it again"
    )]
    JobLost { reason: String },
    /// `method` is not one of `allowed` (both unknown to the router's fallback: see
    /// `allowed_methods`, which fills them in).
    #[error("{}", method_not_allowed(method.as_deref(), allowed))]
    MethodNotAllowed {
        method: Option<String>,
        allowed: Vec<String>,
    },
    /// The `Accept` header admits none of the media types the operation answers in.
    #[error("this operation answers {}; the Accept header admits none of them", offered.join(", "))]
    NotAcceptable { offered: Vec<String> },
    #[error("internal error: {0}")]
    Internal(String),
}

fn too_many_jobs(full: crate::machinery::jobs::JobsFull) -> String {
    use crate::machinery::jobs::JobsFull;
    match full {
        JobsFull::Key { per_key } => format!(
            "your key holds {per_key} unfinished jobs, its share (--max-jobs-per-key); retry \
             after Retry-After seconds, once one has finished, or cancel one (DELETE /jobs/{{id}})"
        ),
        JobsFull::Service { max_jobs } => format!(
            "{max_jobs} jobs are held and none of them has finished (--max-jobs); retry after \
             Retry-After seconds, or cancel one of yours (DELETE /jobs/{{id}})"
        ),
        JobsFull::Memory { limit_bytes } => format!(
            "the jobs hold their {} MiB of bodies and answers already (--job-memory-mib); retry \
             after Retry-After seconds, fetch or cancel finished jobs (DELETE /jobs/{{id}}), or \
             send this request synchronously",
            limit_bytes >> 20
        ),
        JobsFull::Stopping => "the service is stopping and takes no new job".into(),
    }
}

/// What becomes of the work of a request that ran out of time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TimedOutWork {
    /// Its own computations stopped at the deadline, `done_frequencies` of the
    /// `planned_frequencies` of the model computations it had started (none: no model work).
    Stopped {
        done_frequencies: u64,
        planned_frequencies: u64,
    },
    /// It waited for a computation another request (or the start-up's warm-up) runs, which goes
    /// on: a retry once that has ended, in about `retry_after_seconds` when known, is answered
    /// from the cache.
    SharedGoesOn { retry_after_seconds: Option<u64> },
}

impl TimedOutWork {
    /// What a request whose computations counted into `progress` leaves behind.
    pub(crate) fn from_progress(
        progress: Option<ProgressSnapshot>,
        shared_retry_after: Option<u64>,
    ) -> Self {
        match progress {
            Some(p) if p.waits_for_shared => TimedOutWork::SharedGoesOn {
                retry_after_seconds: shared_retry_after,
            },
            Some(p) => TimedOutWork::Stopped {
                done_frequencies: p.done_frequencies,
                planned_frequencies: p.planned_frequencies,
            },
            None => TimedOutWork::Stopped {
                done_frequencies: 0,
                planned_frequencies: 0,
            },
        }
    }

    fn goes_on(self) -> bool {
        matches!(self, TimedOutWork::SharedGoesOn { .. })
    }

    /// The timeout's detail: what happened to the work, what a retry can expect.
    fn detail(self, limit_seconds: f64, job: bool) -> String {
        let what = if job { "job" } else { "request" };
        let outcome = match self {
            TimedOutWork::SharedGoesOn {
                retry_after_seconds,
            } => format!(
                "it was waiting for a model computation that another request (or the start-up's \
                 warm-up) runs; that computation goes on, and a retry once it has ended{} is \
                 answered from the cache",
                retry_after_seconds.map_or(String::new(), |s| format!(" (in about {s} s)"))
            ),
            TimedOutWork::Stopped {
                done_frequencies,
                planned_frequencies,
            } if planned_frequencies > 0 => format!(
                "its model computation stopped there ({done_frequencies} of \
                 {planned_frequencies} frequencies done) and is not kept (model results it \
                 finished before are cached), so a retry takes about as long"
            ),
            TimedOutWork::Stopped { .. } => "its work stopped there; nothing of it goes on".into(),
        };
        let advice = if job {
            "; ask for less, or a service with a longer --job-time-limit-seconds"
        } else {
            "; send it with `Prefer: respond-async` to run it as a job, which has a longer time \
             limit and reports its progress"
        };
        format!("the {what} took longer than the limit of {limit_seconds} s: {outcome}{advice}")
    }
}

/// The problem details document (RFC 9457 §3.1) with the service's `errors` extension.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize, ToSchema)]
#[schema(example = json!(crate::api::examples::answers::problem()))]
pub struct Problem {
    /// URI reference naming the problem type; `GET` it for a description.
    #[serde(rename = "type")]
    #[schema(example = "/problems/invalid-input")]
    pub problem_type: String,
    #[schema(example = "Invalid input")]
    pub title: String,
    #[schema(example = 422)]
    pub status: u16,
    pub detail: String,
    /// The offending fields (empty when the problem concerns the whole request): at most the
    /// first 100.
    pub errors: Vec<ProblemField>,
    /// How many more offending fields there are than `errors` lists.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub errors_omitted: usize,
    /// Of a timeout: whether work the request waited for goes on (then a retry after
    /// `Retry-After` seconds may be answered from the cache) or stopped with it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub work_goes_on: Option<bool>,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

/// A field of [`Problem::errors`].
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize, ToSchema)]
pub struct ProblemField {
    pub pointer: String,
    pub detail: String,
}

/// The problem types of the service, with their documentation.
pub(crate) const PROBLEM_TYPES: [(&str, &str, &str); 22] = [
    (
        "malformed-json",
        "Malformed JSON",
        "The body is not syntactically valid JSON.",
    ),
    (
        "malformed-body",
        "Malformed body",
        "A `text/csv` body is not a CSV table, or an `audio/wav` body not a WAV file of a format the service reads; `errors` points at the line (`/csv/line/{n}`) or at `/wav`.",
    ),
    (
        "wrong-type",
        "Wrong type",
        "A field has the wrong JSON type, an unknown enumeration value, or is not a field of the schema; `errors` points at it.",
    ),
    (
        "unsupported-media-type",
        "Unsupported media type",
        "Send the body with `Content-Type: application/json`.",
    ),
    (
        "payload-too-large",
        "Payload too large",
        "The body exceeds the configured limit (`--max-body-bytes` or `TVI_MAX_BODY_BYTES`, default 32 MiB).",
    ),
    (
        "invalid-input",
        "Invalid input",
        "The body is well-formed JSON of the right shape but its values cannot be computed; every offending field is listed in `errors`.",
    ),
    (
        "overloaded",
        "Service overloaded",
        "All workers are busy and the queue is full, or the model work admitted before the request would not leave it time to finish within the request timeout; retry after the number of seconds in `Retry-After`.",
    ),
    (
        "timeout",
        "Request timeout",
        "The request took longer than the configured limit (`--request-timeout-seconds`, default 30 s); retry after `Retry-After` seconds, or split the request.",
    ),
    (
        "not-ready",
        "Not ready",
        "The service has started but is still computing its weighting profiles; retry after `Retry-After` seconds (`GET /readyz` says when it is ready).",
    ),
    (
        "slow-body",
        "Request body too slow",
        "The body did not arrive within `--body-read-timeout-seconds` (default 10 s) of the request's headers.",
    ),
    (
        "unauthorized",
        "Unauthorized",
        "The service requires an API key: send `Authorization: Bearer <key>`.",
    ),
    (
        "forbidden",
        "Forbidden",
        "The API key sent is not one the service accepts.",
    ),
    (
        "not-found",
        "Not found",
        "There is no resource at this path.",
    ),
    (
        "too-many-jobs",
        "Too many jobs",
        "Every job the service holds (`--max-jobs`, default 16) is unfinished, or your key holds its share of unfinished jobs (`--max-jobs-per-key`, default 4); retry after `Retry-After` seconds, or cancel one (`DELETE /jobs/{id}`).",
    ),
    (
        "stopping",
        "Service stopping",
        "The service received SIGTERM: it finishes the jobs it runs within its shutdown grace and takes no new one; submit again after `Retry-After` seconds, to another replica or to this one once restarted. A job it could not finish is answered with this problem until it exits.",
    ),
    (
        "job-store-unavailable",
        "Job store unavailable",
        "With replicas sharing a Valkey/Redis server (`--cache-url`): the server does not answer, or it lost its records (restarted empty, flushed) so lately that the job may still be published again by the replica running it; retry after `Retry-After` seconds. A job is answered 404 only when the server can say it has none.",
    ),
    (
        "job-unfinished",
        "Job not finished",
        "The job has no answer yet; `GET /jobs/{id}` reports its state and progress, and names its `result` once it has ended.",
    ),
    (
        "job-answer-too-large",
        "Job answer too large",
        "A job keeps answers up to 64 MiB (and the jobs' answers together within `--job-memory-mib`); ask for a larger one synchronously, where it is streamed. With replicas sharing a server (`--cache-url`), an answer larger than a sixteenth of its `maxmemory` is held by the replica that ran the job only; the others answer this problem.",
    ),
    (
        "job-lost",
        "Job lost with its replica",
        "The replica computing the job stopped, and no other could run it again (`detail` says why: it was run twice already, its request was too large to keep, or its API key is no longer accepted); submit it again.",
    ),
    (
        "method-not-allowed",
        "Method not allowed",
        "The resource does not support this HTTP method; `detail` and the `Allow` header name the methods it does.",
    ),
    (
        "not-acceptable",
        "Not acceptable",
        "The `Accept` header admits none of the media types the operation answers in (`detail` names them); send one of them, or `*/*`.",
    ),
    (
        "internal",
        "Internal error",
        "A bug in the service; the request id identifies it in the logs.",
    ),
];

impl ApiError {
    /// The pointers of a refusal's field errors, in their order; panics for any other error
    /// (the unit tests of the parse layers read where a parse found what).
    #[cfg(test)]
    pub(crate) fn field_pointers(&self) -> Vec<String> {
        let ApiError::Invalid(errors) = self else {
            panic!("not a field error: {self:?}")
        };
        errors.listed.iter().map(|e| e.pointer.clone()).collect()
    }

    /// The same error with its pointers rewritten by `f`.
    pub(crate) fn map_pointers(self, mut f: impl FnMut(&str) -> String) -> Self {
        match self {
            ApiError::Invalid(errors) => ApiError::Invalid(errors.map_pointers(f)),
            ApiError::WrongType { detail, pointer } => ApiError::WrongType {
                detail,
                pointer: f(&pointer),
            },
            ApiError::MalformedJson { detail, pointer } => ApiError::MalformedJson {
                detail,
                pointer: f(&pointer),
            },
            ApiError::MalformedBody { detail, pointer } => ApiError::MalformedBody {
                detail,
                pointer: f(&pointer),
            },
            other => other,
        }
    }

    /// 422 for these fields (the first [`MAX_LISTED_ERRORS`] listed).
    pub fn invalid(errors: Vec<FieldError>) -> Self {
        ApiError::Invalid(errors.into())
    }

    pub fn status(&self) -> StatusCode {
        match self {
            ApiError::MalformedJson { .. }
            | ApiError::MalformedBody { .. }
            | ApiError::WrongType { .. } => StatusCode::BAD_REQUEST,
            ApiError::UnsupportedMediaType { .. } => StatusCode::UNSUPPORTED_MEDIA_TYPE,
            ApiError::PayloadTooLarge { .. } => StatusCode::PAYLOAD_TOO_LARGE,
            ApiError::Invalid(_) => StatusCode::UNPROCESSABLE_ENTITY,
            ApiError::Overloaded { .. }
            | ApiError::Busy { .. }
            | ApiError::Timeout { .. }
            | ApiError::NotReady => StatusCode::SERVICE_UNAVAILABLE,
            ApiError::SlowBody { .. } => StatusCode::REQUEST_TIMEOUT,
            ApiError::Unauthorized => StatusCode::UNAUTHORIZED,
            ApiError::Forbidden => StatusCode::FORBIDDEN,
            ApiError::NotFound { .. }
            | ApiError::UnknownId { .. }
            | ApiError::UnknownJob { .. } => StatusCode::NOT_FOUND,
            ApiError::TooManyJobs { .. } | ApiError::Stopping { .. } => {
                StatusCode::SERVICE_UNAVAILABLE
            }
            ApiError::JobUnfinished { .. } => StatusCode::CONFLICT,
            ApiError::JobAnswerTooLarge { .. } | ApiError::JobAnswerNotShared { .. } => {
                StatusCode::INSUFFICIENT_STORAGE
            }
            ApiError::JobLost { .. } | ApiError::JobStoreUnavailable { .. } => {
                StatusCode::SERVICE_UNAVAILABLE
            }
            ApiError::MethodNotAllowed { .. } => StatusCode::METHOD_NOT_ALLOWED,
            ApiError::NotAcceptable { .. } => StatusCode::NOT_ACCEPTABLE,
            ApiError::Internal(_) => StatusCode::INTERNAL_SERVER_ERROR,
        }
    }

    fn slug(&self) -> &'static str {
        match self {
            ApiError::MalformedJson { .. } => "malformed-json",
            ApiError::MalformedBody { .. } => "malformed-body",
            ApiError::WrongType { .. } => "wrong-type",
            ApiError::UnsupportedMediaType { .. } => "unsupported-media-type",
            ApiError::PayloadTooLarge { .. } => "payload-too-large",
            ApiError::Invalid(_) => "invalid-input",
            ApiError::Overloaded { .. } | ApiError::Busy { .. } => "overloaded",
            ApiError::Timeout { .. } => "timeout",
            ApiError::NotReady => "not-ready",
            ApiError::SlowBody { .. } => "slow-body",
            ApiError::Unauthorized => "unauthorized",
            ApiError::Forbidden => "forbidden",
            ApiError::NotFound { .. }
            | ApiError::UnknownId { .. }
            | ApiError::UnknownJob { .. } => "not-found",
            ApiError::TooManyJobs { .. } => "too-many-jobs",
            ApiError::Stopping { .. } => "stopping",
            ApiError::JobUnfinished { .. } => "job-unfinished",
            ApiError::JobAnswerTooLarge { .. } | ApiError::JobAnswerNotShared { .. } => {
                "job-answer-too-large"
            }
            ApiError::JobLost { .. } => "job-lost",
            ApiError::JobStoreUnavailable { .. } => "job-store-unavailable",
            ApiError::MethodNotAllowed { .. } => "method-not-allowed",
            ApiError::NotAcceptable { .. } => "not-acceptable",
            ApiError::Internal(_) => "internal",
        }
    }

    /// The problem document for this error.
    pub fn problem(&self) -> Problem {
        let slug = self.slug();
        let title = PROBLEM_TYPES
            .iter()
            .find(|(s, _, _)| *s == slug)
            .map_or("Error", |(_, title, _)| title);
        let errors = match self {
            ApiError::MalformedJson { detail, pointer }
            | ApiError::MalformedBody { detail, pointer }
            | ApiError::WrongType { detail, pointer } => {
                vec![ProblemField {
                    pointer: excerpt(pointer, MAX_POINTER_CHARS),
                    detail: excerpt(detail, MAX_DETAIL_CHARS),
                }]
            }
            ApiError::Invalid(fields) => fields
                .listed()
                .iter()
                .map(|f| ProblemField {
                    pointer: f.pointer.clone(),
                    detail: f.detail.clone(),
                })
                .collect(),
            _ => Vec::new(),
        };
        let detail = match self {
            ApiError::Invalid(fields) if fields.len() == 1 => fields.listed()[0].detail.clone(),
            ApiError::Invalid(fields) if fields.omitted() > 0 => format!(
                "{} fields cannot be computed; errors lists the first {MAX_LISTED_ERRORS}",
                fields.len()
            ),
            ApiError::Invalid(fields) => {
                format!("{} fields cannot be computed; see errors", fields.len())
            }
            ApiError::UnsupportedMediaType {
                found: Some(found),
                accepted,
            } => {
                format!("the body must be {accepted}, not {found}")
            }
            ApiError::Timeout {
                limit_seconds,
                work,
                job,
            } => work.detail(*limit_seconds, *job),
            other => other.to_string(),
        };
        let detail = bounded(detail, MAX_DETAIL_CHARS);
        Problem {
            problem_type: format!("/problems/{slug}"),
            title: title.to_string(),
            status: self.status().as_u16(),
            detail,
            errors,
            errors_omitted: match self {
                ApiError::Invalid(fields) => fields.omitted(),
                _ => 0,
            },
            work_goes_on: match self {
                ApiError::Timeout { work, .. } => Some(work.goes_on()),
                _ => None,
            },
        }
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        if let ApiError::Internal(message) = &self {
            tracing::error!(%message, "internal error");
        }
        let status = self.status();
        let body = serde_json::to_vec(&self.problem()).expect("problem serialises");
        let mut response = (status, body).into_response();
        let headers = response.headers_mut();
        headers.insert(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON));
        let retry_after = match self {
            ApiError::Overloaded {
                retry_after_seconds,
            }
            | ApiError::Busy {
                retry_after_seconds,
                ..
            }
            | ApiError::TooManyJobs {
                retry_after_seconds,
                ..
            }
            | ApiError::Stopping {
                retry_after_seconds,
            }
            | ApiError::JobStoreUnavailable {
                retry_after_seconds,
            } => Some(retry_after_seconds),
            ApiError::JobUnfinished { .. } => Some(1),
            ApiError::Timeout {
                work:
                    TimedOutWork::SharedGoesOn {
                        retry_after_seconds: Some(seconds),
                    },
                ..
            } => Some(seconds),
            ApiError::Timeout { .. } | ApiError::NotReady => Some(1),
            _ => None,
        };
        if let Some(seconds) = retry_after {
            headers.insert(header::RETRY_AFTER, HeaderValue::from(seconds));
        }
        response
    }
}

fn method_not_allowed(method: Option<&str>, allowed: &[String]) -> String {
    let method = method.unwrap_or("this method");
    match allowed {
        [] => format!("{method} is not allowed for this resource"),
        [one] => format!("{method} is not allowed for this resource; it allows {one}"),
        many => format!(
            "{method} is not allowed for this resource; it allows {}",
            many.join(", ")
        ),
    }
}

/// A path parameter axum could not decode (e.g. invalid UTF-8): no resource has that name.
pub(crate) fn path_rejection(rejection: axum::extract::rejection::PathRejection) -> ApiError {
    ApiError::NotFound {
        path: format!("(undecodable path: {})", rejection.body_text()),
    }
}

/// Escapes a JSON pointer reference token (RFC 6901 §3).
pub(crate) fn escape_pointer_token(token: &str) -> String {
    token.replace('~', "~0").replace('/', "~1")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The connection layer's 503s are the service's `overloaded` problem, not a look-alike.
    #[test]
    fn the_connection_layers_problem_is_the_services_overloaded_type() {
        let problem: serde_json::Value =
            serde_json::from_str(&crate::machinery::server::overloaded_problem("x")).unwrap();
        let (_, title, _) = PROBLEM_TYPES
            .iter()
            .find(|(slug, _, _)| *slug == "overloaded")
            .unwrap();
        assert_eq!(problem["type"], "/problems/overloaded");
        assert_eq!(problem["title"], *title);
        assert_eq!(problem["status"], 503);
    }

    #[test]
    fn every_error_has_a_documented_problem_type_and_matching_status() {
        let errors = [
            ApiError::MalformedJson {
                detail: "x".into(),
                pointer: "".into(),
            },
            ApiError::WrongType {
                detail: "x".into(),
                pointer: "/a".into(),
            },
            ApiError::UnsupportedMediaType {
                found: None,
                accepted: "application/json",
            },
            ApiError::PayloadTooLarge { limit_bytes: 1 },
            ApiError::invalid(vec![FieldError::new("/a", "b")]),
            ApiError::Overloaded {
                retry_after_seconds: 1,
            },
            ApiError::Timeout {
                limit_seconds: 1.0,
                work: TimedOutWork::from_progress(None, None),
                job: false,
            },
            ApiError::NotReady,
            ApiError::SlowBody { limit_seconds: 1.0 },
            ApiError::Unauthorized,
            ApiError::Forbidden,
            ApiError::NotFound { path: "/x".into() },
            ApiError::UnknownId {
                path: "/x/y".into(),
                what: "thing",
                known: vec!["a".into()],
            },
            ApiError::MethodNotAllowed {
                method: None,
                allowed: Vec::new(),
            },
            ApiError::TooManyJobs {
                full: crate::machinery::jobs::JobsFull::Service { max_jobs: 1 },
                retry_after_seconds: 1,
            },
            ApiError::TooManyJobs {
                full: crate::machinery::jobs::JobsFull::Key { per_key: 1 },
                retry_after_seconds: 1,
            },
            ApiError::TooManyJobs {
                full: crate::machinery::jobs::JobsFull::Memory {
                    limit_bytes: 1 << 20,
                },
                retry_after_seconds: 1,
            },
            ApiError::Stopping {
                retry_after_seconds: 1,
            },
            ApiError::JobStoreUnavailable {
                retry_after_seconds: 1,
            },
            ApiError::UnknownJob {
                id: "x".into(),
                retention_seconds: 1.0,
            },
            ApiError::JobUnfinished { id: "x".into() },
            ApiError::JobAnswerTooLarge { limit_bytes: 1 },
            ApiError::JobAnswerNotShared { bytes: 2 },
            ApiError::JobLost { reason: "x".into() },
            ApiError::Internal("x".into()),
        ];
        for error in errors {
            let problem = error.problem();
            assert_eq!(problem.status, error.status().as_u16());
            assert_ne!(problem.title, "Error", "{error:?}");
        }
    }

    #[test]
    fn an_error_quotes_a_short_excerpt_of_its_input() {
        let label = "é".repeat(1_000_000);
        let error = FieldError::new(format!("/csv/line/1/{label}"), format!("{label:?} is bad"));
        assert!(
            error.pointer.chars().count() < MAX_POINTER_CHARS + 30,
            "{}",
            error.pointer.len()
        );
        assert!(error.detail.chars().count() < MAX_DETAIL_CHARS + 30);
        assert!(
            error.detail.ends_with("bytes more)"),
            "{}",
            &error.detail[error.detail.len() - 40..]
        );
        // Short texts are kept whole; a cut falls between characters.
        assert_eq!(excerpt("10 Hz", 60), "10 Hz");
        assert_eq!(excerpt("ééé", 2), "éé… (2 bytes more)");
        // The same for a malformed body's detail, however it was made.
        let problem = ApiError::MalformedBody {
            detail: "x".repeat(5_000_000),
            pointer: "/csv".into(),
        }
        .problem();
        assert!(serde_json::to_vec(&problem).unwrap().len() < 3 * MAX_DETAIL_CHARS);
    }

    #[test]
    fn pointer_tokens_are_escaped() {
        assert_eq!(escape_pointer_token("a/b~c"), "a~1b~0c");
    }
}
