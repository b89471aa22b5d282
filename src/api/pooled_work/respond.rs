//! Running a request's work on a worker and answering what it makes, whole or streamed as the
//! worker writes it.

use std::time::Duration;

use axum::body::Bytes;
use axum::extract::Request;
use axum::response::{IntoResponse, Response};

use serde::Serialize;
use serde::de::DeserializeOwned;

use super::receive::{ReceivedBody, receive_json};
use crate::api::http::body::{json_to_json, json_to_rendered};
use crate::api::http::negotiation::wants_csv;
use crate::api::http::problem::ApiError;
use crate::api::http::typed_answer::{CSV, answer_headers, typed_response};
use crate::api::state::AppState;
use crate::domain::progress;
use crate::machinery::streamed_answer::{self, ChunkWriter, Head};
use crate::machinery::worker_pool::{JobPanicked, panic_message};

/// Reads the JSON body ([`receive_json`]), then admits the request to the worker pool (503 when
/// its queue filled meanwhile) and runs `job` on the body on a worker.
pub(crate) async fn respond_json<F>(
    state: &AppState,
    request: Request,
    job: F,
) -> Result<Response, ApiError>
where
    F: FnOnce(Bytes) -> Result<Vec<u8>, ApiError> + Send + 'static,
{
    respond_typed(state, request, "application/json", job).await
}

/// [`respond_json`] for an operation whose answer is also a table: `compute` runs on the body's
/// `Req` on a worker, and its `Resp` is answered as JSON, or as the CSV table that `table` makes
/// of it when the client asks for one (`Accept: text/csv`).
pub(crate) async fn respond_json_or_csv<Req, Resp, C, T>(
    state: &AppState,
    request: Request,
    compute: C,
    table: T,
) -> Result<Response, ApiError>
where
    Req: DeserializeOwned,
    Resp: Serialize,
    C: FnOnce(&Req) -> Result<Resp, ApiError> + Send + 'static,
    T: FnOnce(&Resp) -> String + Send + 'static,
{
    if wants_csv(&request) {
        respond_typed(state, request, CSV, move |body| {
            json_to_rendered(&body, compute, table)
        })
        .await
    } else {
        respond_json(state, request, move |body| json_to_json(&body, compute)).await
    }
}

/// [`respond_json`] for an answer of another media type (a CSV table).
pub(crate) async fn respond_typed<F>(
    state: &AppState,
    request: Request,
    content_type: &'static str,
    job: F,
) -> Result<Response, ApiError>
where
    F: FnOnce(Bytes) -> Result<Vec<u8>, ApiError> + Send + 'static,
{
    let body = receive_json(state, request).await?;
    respond_received(state, body, content_type, job).await
}

/// Admits a body that has arrived to the worker pool (503 when its queue is full) and answers
/// what `job` makes of it, as `content_type`.
pub(crate) async fn respond_received<F>(
    state: &AppState,
    body: ReceivedBody,
    content_type: &'static str,
    job: F,
) -> Result<Response, ApiError>
where
    F: FnOnce(Bytes) -> Result<Vec<u8>, ApiError> + Send + 'static,
{
    let admission = body.admission(state).await?;
    let ReceivedBody {
        bytes,
        reservation,
        progress,
        ..
    } = body;
    let json = admission
        .run(move || {
            // The body's room is given back once the job no longer holds the body.
            let _reservation = reservation;
            progress::reporting_to(progress, || job(bytes))
        })
        .await
        .map_err(|JobPanicked(message)| ApiError::Internal(message))??;
    Ok(typed_response(content_type, json))
}

/// How long a worker writing a streamed answer waits for a client that takes no more of it (as
/// the server's default write timeout).
const CLIENT_STALL_LIMIT: Duration = Duration::from_secs(10);

/// Runs `job` on a worker for a body that has arrived; the job writes its JSON answer into the
/// writer it is given, and the answer goes to the client as it is written
/// ([`crate::machinery::streamed_answer`]). An error before the first 8 MiB is answered as a problem; a
/// panic is caught and answered as one too (or cuts a streamed body, never ends it cleanly).
pub(crate) async fn respond_streamed<F>(
    state: &AppState,
    body: ReceivedBody,
    content_type: &'static str,
    job: F,
) -> Result<Response, ApiError>
where
    F: FnOnce(Bytes, &mut ChunkWriter<ApiError>) -> Result<(), ApiError> + Send + 'static,
{
    let admission = body.admission(state).await?;
    let ReceivedBody {
        bytes,
        reservation,
        progress,
        ..
    } = body;
    let (writer, head) = streamed_answer::channel::<ApiError>(CLIENT_STALL_LIMIT);
    let worker = tokio::spawn(admission.run(move || {
        let _reservation = reservation;
        let mut writer = writer;
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            progress::reporting_to(progress, || job(bytes, &mut writer))
        }))
        .unwrap_or_else(|payload| Err(ApiError::Internal(panic_message(payload.as_ref()))));
        writer.finish(result);
    }));
    match head.await {
        Ok(Head::Whole(result)) => Ok(typed_response(content_type, result?)),
        Ok(Head::Streamed(body)) => {
            Ok((answer_headers(content_type), axum::body::Body::new(body)).into_response())
        }
        // The job ended without a head: it can only have panicked outside `job`.
        Err(_) => Err(match worker.await {
            Ok(Err(JobPanicked(message))) => ApiError::Internal(message),
            _ => ApiError::Internal("the worker ended without an answer".into()),
        }),
    }
}
