//! Query strings read into an operation's options: a parameter whose value does not parse is a
//! 400 at `/query/{name}` that says what the parameter takes (the allowed values of an
//! enumeration), as a body field's error does.

use axum::extract::Request;
use serde::de::DeserializeOwned;
use serde_path_to_error::Segment;

use crate::api::http::problem::{ApiError, escape_pointer_token};
use crate::api::http::serde_wording::reworded;

/// The request's query string as `T`.
pub fn query<T: DeserializeOwned>(request: &Request) -> Result<T, ApiError> {
    parse_query(request.uri().query().unwrap_or(""))
}

/// A query string (without the `?`) as `T`.
pub(crate) fn parse_query<T: DeserializeOwned>(query: &str) -> Result<T, ApiError> {
    let deserializer =
        serde_urlencoded::Deserializer::new(form_urlencoded::parse(query.as_bytes()));
    serde_path_to_error::deserialize(deserializer).map_err(|error| {
        let pointer = match error.path().iter().next() {
            Some(Segment::Map { key }) => format!("/query/{}", escape_pointer_token(key)),
            _ => String::new(),
        };
        let reason = reworded(&error.into_inner().to_string(), None);
        let detail = if pointer.is_empty() {
            format!("query string: {reason}")
        } else {
            reason
        };
        ApiError::WrongType { detail, pointer }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Options {
        detail: Option<Level>,
        calibration: Option<f64>,
    }

    #[derive(Debug, serde::Deserialize)]
    #[serde(rename_all = "lowercase")]
    enum Level {
        Summary,
        Full,
    }

    fn refusal(query: &str) -> (String, String) {
        match parse_query::<Options>(query).unwrap_err() {
            ApiError::WrongType { detail, pointer } => (pointer, detail),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_bad_value_points_at_its_parameter_and_says_what_it_takes() {
        let (pointer, detail) = refusal("calibration=2&detail=sumary");
        assert_eq!(pointer, "/query/detail");
        assert!(
            detail.contains("`sumary`") && detail.contains("expected `summary` or `full`"),
            "{detail}"
        );
        let (pointer, _) = refusal("calibration=loud");
        assert_eq!(pointer, "/query/calibration");
        assert!(parse_query::<Options>("detail=full&calibration=0.5").is_ok());
        assert!(parse_query::<Options>("").is_ok());
    }
}
