//! The JSON body extractor: content type, size limit and deserialisation, each failure an
//! [`ApiError`] that points at the offending field.

use axum::body::Bytes;
use axum::extract::{FromRequest, Request};
use axum::http::{StatusCode, header};
use serde::de::DeserializeOwned;

use std::pin::Pin;

use http_body::Body as _;

use crate::api::http::problem::{ApiError, MAX_EXCERPT_CHARS, escape_pointer_token, excerpt};
use crate::api::http::serde_wording::reworded;
use crate::machinery::upload_buffer::Reservation;

/// A JSON request body within the size limit, not yet parsed (parsing is CPU work for the
/// worker pool), or a problem+json rejection.
pub struct JsonBytes(pub Bytes);

/// The media types a route takes as its body, with their names for a 415.
#[derive(Clone, Copy)]
pub(crate) struct BodyTypes {
    pub names: &'static str,
    pub accepts: fn(&str) -> bool,
}

pub(crate) const JSON_BODY: BodyTypes = BodyTypes {
    names: "application/json",
    accepts: is_json,
};

pub(crate) const JSON_OR_CSV_BODY: BodyTypes = BodyTypes {
    names: "application/json or text/csv",
    accepts: |media| is_json(media) || is_csv(media),
};

pub(crate) const JSON_CSV_OR_WAV_BODY: BodyTypes = BodyTypes {
    names: "application/json, text/csv or audio/wav",
    accepts: is_json_csv_or_wav,
};

/// Whether a `Content-Type` value is JSON (`application/json` or `application/*+json`).
pub(crate) fn is_json(content_type: &str) -> bool {
    let essence = media_type(content_type);
    essence == "application/json"
        || (essence.starts_with("application/") && essence.ends_with("+json"))
}

/// Whether a `Content-Type` value is CSV (`text/csv`).
pub(crate) fn is_csv(content_type: &str) -> bool {
    media_type(content_type) == "text/csv"
}

/// Whether a `Content-Type` value is WAV (`audio/wav`, or the older `audio/wave`,
/// `audio/x-wav`).
pub(crate) fn is_wav(content_type: &str) -> bool {
    matches!(
        media_type(content_type).as_str(),
        "audio/wav" | "audio/wave" | "audio/x-wav" | "audio/vnd.wave"
    )
}

/// Whether a `Content-Type` value is JSON, CSV or WAV.
pub(crate) fn is_json_csv_or_wav(content_type: &str) -> bool {
    is_json(content_type) || is_csv(content_type) || is_wav(content_type)
}

/// The essence of a media type (RFC 9110 §8.3.1): type/subtype without parameters, lower case.
pub fn media_type(content_type: &str) -> String {
    content_type
        .split(';')
        .next()
        .unwrap_or("")
        .trim()
        .to_ascii_lowercase()
}

/// Whether the request's body is CSV.
pub(crate) fn has_csv_body(request: &Request) -> bool {
    request
        .headers()
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .is_some_and(is_csv)
}

impl<S: Send + Sync> FromRequest<S> for JsonBytes {
    type Rejection = ApiError;

    async fn from_request(request: Request, state: &S) -> Result<Self, ApiError> {
        read_body(request, state, JSON_BODY).await.map(JsonBytes)
    }
}

/// 415 unless the request's content type is one of `accepted`.
pub(crate) fn check_media_type(request: &Request, accepted: BodyTypes) -> Result<(), ApiError> {
    let content_type = request
        .headers()
        .get(header::CONTENT_TYPE)
        .map(|v| v.to_str().unwrap_or("(not visible ASCII)").to_string());
    if content_type.as_deref().is_some_and(accepted.accepts) {
        Ok(())
    } else {
        Err(ApiError::UnsupportedMediaType {
            found: content_type,
            accepted: accepted.names,
        })
    }
}

fn body_limit(request: &Request) -> usize {
    request
        .extensions()
        .get::<BodyLimit>()
        .map_or(usize::MAX, |limit| limit.0)
}

/// The body, when its content type is one of `accepted` (415 otherwise).
pub(crate) async fn read_body<S: Send + Sync>(
    request: Request,
    state: &S,
    accepted: BodyTypes,
) -> Result<Bytes, ApiError> {
    check_media_type(&request, accepted)?;
    let limit_bytes = body_limit(&request);
    Bytes::from_request(request, state)
        .await
        .map_err(|rejection| {
            if rejection.status() == StatusCode::PAYLOAD_TOO_LARGE {
                ApiError::PayloadTooLarge { limit_bytes }
            } else {
                ApiError::MalformedJson {
                    detail: rejection.body_text(),
                    pointer: String::new(),
                }
            }
        })
}

/// The body, read frame by frame: room in the upload buffer is taken for the bytes as they
/// arrive (503 once it is full), more than the body limit is a 413 as soon as it arrives.
/// Nothing is reserved for a declared length before its bytes come.
pub(crate) async fn read_body_reserving(
    request: Request,
    reservation: &mut Reservation,
    overloaded: impl Fn() -> ApiError,
) -> Result<Bytes, ApiError> {
    let limit_bytes = body_limit(&request);
    let mut body = request.into_body();
    let mut received: Vec<u8> = Vec::new();
    while let Some(frame) = std::future::poll_fn(|cx| Pin::new(&mut body).poll_frame(cx)).await {
        let frame = frame.map_err(|error| ApiError::MalformedJson {
            detail: format!("reading the body: {error}"),
            pointer: String::new(),
        })?;
        let Ok(data) = frame.into_data() else {
            continue; // trailers
        };
        let total = received.len().saturating_add(data.len());
        if total > limit_bytes {
            return Err(ApiError::PayloadTooLarge { limit_bytes });
        }
        if !reservation.try_grow(total) {
            return Err(overloaded());
        }
        if received.is_empty() && data.len() == total {
            // A body in one frame is kept as it came, without a copy.
            received = Vec::from(data);
        } else {
            received.extend_from_slice(&data);
        }
    }
    Ok(Bytes::from(received))
}

/// The configured body limit, made visible to the extractor for its message.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BodyLimit(pub usize);

/// Parses a request body as `Req`, runs `compute` on it and serialises its answer: the shape of
/// every computing endpoint's CPU work.
pub(crate) fn json_to_json<Req: DeserializeOwned, Resp: serde::Serialize>(
    body: &[u8],
    compute: impl FnOnce(&Req) -> Result<Resp, ApiError>,
) -> Result<Vec<u8>, ApiError> {
    let request: Req = parse_json(body)?;
    let response = compute(&request)?;
    serde_json::to_vec(&response)
        .map_err(|e| ApiError::Internal(format!("serialising the response: {e}")))
}

/// [`json_to_json`] with the answer written by `render` (e.g. as a CSV table).
pub(crate) fn json_to_rendered<Req: DeserializeOwned, Resp>(
    body: &[u8],
    compute: impl FnOnce(&Req) -> Result<Resp, ApiError>,
    render: impl FnOnce(&Resp) -> String,
) -> Result<Vec<u8>, ApiError> {
    let request: Req = parse_json(body)?;
    Ok(render(&compute(&request)?).into_bytes())
}

/// Deserialises JSON, mapping a failure to the JSON pointer of the field it happened at; an
/// array where the schema has an object is a type error.
///
/// Valid bodies are parsed once without tracking the path (tracking costs about a fifth of the
/// parse); only a body that fails is parsed again, with tracking, to find the failure's pointer.
pub(crate) fn parse_json<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, ApiError> {
    parse_json_of(bytes, JSON_BODY)
}

/// [`parse_json`] for a route whose bodies may be of the media types `accepted`: a CSV table
/// sent as JSON is told apart from broken JSON, and told to come as `text/csv` where the
/// route takes that.
pub(crate) fn parse_json_of<T: DeserializeOwned>(
    bytes: &[u8],
    accepted: BodyTypes,
) -> Result<T, ApiError> {
    let mut deserializer = serde_json::Deserializer::from_slice(bytes);
    let parsed = T::deserialize(crate::api::http::strict_json::Strict(&mut deserializer))
        .and_then(|value| deserializer.end().map(|()| value));
    match parsed {
        Ok(value) => Ok(value),
        Err(_) => Err(parse_json_tracked::<T>(bytes)
            .err()
            .map(|error| csv_sent_as_json(error, bytes, accepted))
            .unwrap_or_else(|| ApiError::Internal("a body failed once and parsed twice".into()))),
    }
}

/// [`parse_json`] with the path of the first failure tracked.
fn parse_json_tracked<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, ApiError> {
    let mut deserializer = serde_json::Deserializer::from_slice(bytes);
    // Structs only from objects (`strict_json`), with the pointer of the first failure.
    let result: Result<T, _> =
        serde_path_to_error::deserialize(crate::api::http::strict_json::Strict(&mut deserializer));
    let value = result.map_err(|error| {
        let pointer = pointer_of(error.path());
        let inner = error.into_inner();
        let at = byte_offset(bytes, inner.line(), inner.column()).map(|offset| &bytes[offset..]);
        let detail = reworded(&inner.to_string(), at);
        match inner.classify() {
            serde_json::error::Category::Data => ApiError::WrongType { detail, pointer },
            _ => ApiError::MalformedJson { detail, pointer },
        }
    })?;
    deserializer
        .end()
        .map_err(|error| ApiError::MalformedJson {
            detail: error.to_string(),
            pointer: String::new(),
        })?;
    Ok(value)
}

/// A body that failed as a whole (nothing parsed, or a first value of the wrong type) and whose
/// first line is a CSV header is most likely CSV with the wrong `Content-Type`: say so, instead
/// of "expected value at line 1 column 1".
fn csv_sent_as_json(error: ApiError, body: &[u8], accepted: BodyTypes) -> ApiError {
    let whole_body = matches!(
        &error,
        ApiError::MalformedJson { pointer, .. } | ApiError::WrongType { pointer, .. } if pointer.is_empty()
    );
    let Some(header) = whole_body.then(|| csv_header(body)).flatten() else {
        return error;
    };
    let header = excerpt(header, MAX_EXCERPT_CHARS);
    let detail = if (accepted.accepts)("text/csv") {
        format!(
            "the body looks like CSV (its first line is {header:?}), not JSON: send it with \
             Content-Type: text/csv"
        )
    } else {
        format!(
            "the body must be JSON ({}); it looks like CSV (its first line is {header:?})",
            accepted.names
        )
    };
    ApiError::MalformedJson {
        detail,
        pointer: String::new(),
    }
}

/// The first line of `body` if it reads as a CSV header or row: text of two or more
/// comma-separated cells that does not open a JSON value.
fn csv_header(body: &[u8]) -> Option<&str> {
    let body = body.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(body);
    let line = body.split(|&b| b == b'\n').next()?;
    let line = std::str::from_utf8(line).ok()?.trim();
    let opens_json = line.starts_with(['{', '[', '"']);
    let cells = line
        .split(',')
        .filter(|cell| !cell.trim().is_empty())
        .count();
    (!opens_json && cells >= 2 && !line.chars().any(char::is_control)).then_some(line)
}

/// The offset of serde_json's 1-based line and column (the column of the byte it stopped at).
fn byte_offset(bytes: &[u8], line: usize, column: usize) -> Option<usize> {
    let start = if line <= 1 {
        0
    } else {
        let mut newlines = bytes.iter().enumerate().filter(|(_, b)| **b == b'\n');
        newlines.nth(line - 2)?.0 + 1
    };
    let offset = start + column.saturating_sub(1);
    (offset < bytes.len()).then_some(offset)
}

fn pointer_of(path: &serde_path_to_error::Path) -> String {
    use serde_path_to_error::Segment;
    path.iter()
        .filter_map(|segment| match segment {
            Segment::Seq { index } => Some(format!("/{index}")),
            Segment::Map { key } => Some(format!("/{}", escape_pointer_token(key))),
            Segment::Enum { variant } => Some(format!("/{}", escape_pointer_token(variant))),
            Segment::Unknown => None,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(serde::Deserialize, Debug)]
    #[allow(dead_code)]
    struct Outer {
        items: Vec<Inner>,
    }
    #[derive(serde::Deserialize, Debug)]
    #[allow(dead_code)]
    struct Inner {
        value: f64,
    }

    #[test]
    fn wrong_types_point_at_the_field() {
        let err = parse_json::<Outer>(br#"{"items": [{"value": 1}, {"value": "x"}]}"#).unwrap_err();
        assert!(
            matches!(err, ApiError::WrongType { ref pointer, .. } if pointer == "/items/1/value"),
            "{err:?}"
        );
    }

    #[test]
    fn syntax_errors_and_trailing_garbage_are_malformed() {
        assert!(matches!(
            parse_json::<Outer>(b"{\"items\": ["),
            Err(ApiError::MalformedJson { .. })
        ));
        assert!(matches!(
            parse_json::<Outer>(b"{\"items\": []} x"),
            Err(ApiError::MalformedJson { .. })
        ));
    }

    #[test]
    fn a_csv_table_sent_as_json_is_recognised() {
        let csv = b"vehicle_id,source,measurement,frequency_hz,level_db\nT1,force_density,,10,60\n";
        let detail = |accepted| match parse_json_of::<Outer>(csv, accepted).unwrap_err() {
            ApiError::MalformedJson { detail, pointer } if pointer.is_empty() => detail,
            other => panic!("{other:?}"),
        };
        assert!(detail(JSON_OR_CSV_BODY).contains("send it with Content-Type: text/csv"));
        let json_only = detail(JSON_BODY);
        assert!(json_only.contains("must be JSON") && json_only.contains("looks like CSV"));
        assert!(json_only.contains("vehicle_id,source"), "{json_only}");
        // Broken JSON stays broken JSON.
        let broken = parse_json_of::<Outer>(b"{\"items\": [1, 2", JSON_OR_CSV_BODY).unwrap_err();
        assert!(!format!("{broken:?}").contains("CSV"), "{broken:?}");
    }

    #[test]
    fn json_media_types_are_recognised() {
        assert!(is_json("application/json"));
        assert!(is_json("Application/JSON; charset=utf-8"));
        assert!(is_json("application/vnd.tvi+json"));
        assert!(!is_json("text/plain"));
        assert!(!is_json("application/jsonx"));
    }
}
