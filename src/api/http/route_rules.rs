//! One rule for every operation, read from the OpenAPI document itself: a query parameter the
//! operation does not declare is a 400 at `/query/{name}`, and an `Accept` that admits none of
//! the media types its success answer comes in is a 406 naming them (RFC 9110 §12.5.1). GET and
//! POST routes alike; routes outside the document (the page, Swagger UI) are left alone.

use std::collections::HashMap;
use std::sync::Arc;

use axum::extract::{MatchedPath, Request};
use axum::http::{Method, header};
use axum::response::{IntoResponse, Response};
use utoipa::openapi::OpenApi;
use utoipa::openapi::path::{Operation, ParameterIn};

use crate::api::http::body::media_type;
use crate::api::http::problem::ApiError;

/// What one operation takes and answers.
#[derive(Clone, Debug, Default, PartialEq)]
struct OperationRules {
    query_parameters: Vec<String>,
    /// Media types of its 2xx answers, without parameters (`text/csv`, not `…; charset=utf-8`).
    media_types: Vec<String>,
}

/// The rules of every documented operation, by path template and method (looked up by the
/// matched path without allocating).
#[derive(Clone, Debug, Default)]
pub(crate) struct RouteRules {
    operations: Arc<HashMap<String, Vec<(Method, OperationRules)>>>,
}

fn rules_of(operation: &Operation) -> OperationRules {
    let query_parameters = operation
        .parameters
        .iter()
        .flatten()
        .filter_map(|p| match p {
            utoipa::openapi::RefOr::T(p) if p.parameter_in == ParameterIn::Query => {
                Some(p.name.clone())
            }
            _ => None,
        })
        .collect();
    let mut media_types: Vec<String> = operation
        .responses
        .responses
        .iter()
        .filter(|(status, _)| status.starts_with('2'))
        .flat_map(|(_, response)| match response {
            utoipa::openapi::RefOr::T(response) => {
                response.content.keys().map(|k| media_type(k)).collect()
            }
            utoipa::openapi::RefOr::Ref(_) => Vec::new(),
        })
        .collect();
    media_types.sort();
    media_types.dedup();
    OperationRules {
        query_parameters,
        media_types,
    }
}

impl RouteRules {
    pub(crate) fn from_document(document: &OpenApi) -> Self {
        let mut operations: HashMap<String, Vec<(Method, OperationRules)>> = HashMap::new();
        for (path, item) in &document.paths.paths {
            let methods = [
                (Method::GET, &item.get),
                (Method::POST, &item.post),
                (Method::PUT, &item.put),
                (Method::DELETE, &item.delete),
                (Method::PATCH, &item.patch),
            ];
            for (method, operation) in methods {
                if let Some(operation) = operation {
                    operations
                        .entry(path.clone())
                        .or_default()
                        .push((method, rules_of(operation)));
                }
            }
        }
        Self {
            operations: Arc::new(operations),
        }
    }

    fn operation(&self, method: &Method, path: &str) -> Option<&OperationRules> {
        // HEAD is answered as GET.
        let method = if method == Method::HEAD {
            &Method::GET
        } else {
            method
        };
        self.operations
            .get(path)?
            .iter()
            .find(|(m, _)| m == method)
            .map(|(_, rules)| rules)
    }
}

/// The first query parameter `rules` does not declare, if any; a query that cannot be decoded
/// is left to the operation's own parsing.
fn unknown_query_parameter(rules: &OperationRules, query: Option<&str>) -> Option<String> {
    let pairs: Vec<(String, String)> = serde_urlencoded::from_str(query?).ok()?;
    pairs
        .into_iter()
        .map(|(name, _)| name)
        .find(|name| !rules.query_parameters.contains(name))
}

/// Whether a media range of `Accept` (an essence, lower case) admits `media_type` (likewise).
fn admits(range: &str, media_type: &str) -> bool {
    let (kind, _) = media_type.split_once('/').unwrap_or((media_type, ""));
    range == "*/*" || range == media_type || range.strip_suffix("/*") == Some(kind)
}

/// The media ranges of an `Accept` value in their order, each with its weight (RFC 9110
/// §12.5.1; 1 when not given); a range whose weight does not parse is left out.
pub(crate) fn media_ranges(accept: &str) -> Vec<(String, f64)> {
    accept
        .split(',')
        .filter_map(|range| {
            let mut parts = range.split(';');
            let media = media_type(parts.next()?);
            let weight = parts
                .map(str::trim)
                .find_map(|p| p.strip_prefix("q=").or(p.strip_prefix("Q=")))
                .map_or(Some(1.0), |q| q.trim().parse::<f64>().ok())?;
            (!media.is_empty()).then_some((media, weight))
        })
        .collect()
}

/// Whether an `Accept` value admits one of `offered`: ranges with `q=0` admit nothing. A value
/// without a usable range admits everything: it is the client's loss, not a reason to refuse.
fn acceptable(accept: &str, offered: &[String]) -> bool {
    let ranges = media_ranges(accept);
    ranges.is_empty()
        || offered.iter().any(|media_type| {
            ranges
                .iter()
                .any(|(range, q)| *q > 0.0 && admits(range, media_type))
        })
}

impl RouteRules {
    /// Nothing, or the refusal of a request its operation does not allow: an unknown query
    /// parameter (400), an `Accept` that none of its answers' media types meets (406).
    pub fn check(&self, request: &Request) -> Result<(), Response> {
        let rules = self;
        let operation = request
            .extensions()
            .get::<MatchedPath>()
            .and_then(|path| rules.operation(request.method(), path.as_str()));
        let Some(operation) = operation else {
            return Ok(());
        };
        if let Some(name) = unknown_query_parameter(operation, request.uri().query()) {
            let known = if operation.query_parameters.is_empty() {
                "this operation takes none".to_string()
            } else {
                format!(
                    "this operation takes {}",
                    operation.query_parameters.join(", ")
                )
            };
            return Err(ApiError::WrongType {
                detail: format!("unknown query parameter; {known}"),
                pointer: format!(
                    "/query/{}",
                    crate::api::http::problem::escape_pointer_token(&name)
                ),
            }
            .into_response());
        }
        let accept = request
            .headers()
            .get(header::ACCEPT)
            .and_then(|v| v.to_str().ok());
        if let Some(accept) = accept
            && !operation.media_types.is_empty()
            && !acceptable(accept, &operation.media_types)
        {
            return Err(ApiError::NotAcceptable {
                offered: operation.media_types.clone(),
            }
            .into_response());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn offered(types: &[&str]) -> Vec<String> {
        types.iter().map(|t| t.to_string()).collect()
    }

    #[test]
    fn accept_admits_by_exact_type_wildcards_and_weight() {
        let json = offered(&["application/json"]);
        assert!(acceptable("application/json", &json));
        assert!(acceptable("text/html, */*;q=0.8", &json));
        assert!(acceptable("application/*", &json));
        assert!(acceptable("Application/JSON; charset=utf-8", &json));
        assert!(!acceptable("image/svg+xml", &json));
        assert!(!acceptable("application/json;q=0, text/csv", &json));
        assert!(acceptable(
            "text/csv, image/svg+xml",
            &offered(&["application/json", "text/csv"])
        ));
        // Nothing usable in it: no reason to refuse.
        assert!(acceptable("", &json));
        assert!(acceptable("text/csv;q=x", &json));
    }

    #[test]
    fn media_ranges_keep_their_order_and_weights() {
        assert_eq!(
            media_ranges("Text/CSV;q=0.5, application/json ,*/*;Q=0, bad;q=x"),
            vec![
                ("text/csv".to_string(), 0.5),
                ("application/json".to_string(), 1.0),
                ("*/*".to_string(), 0.0)
            ]
        );
    }

    #[test]
    fn query_parameters_are_checked_by_name() {
        let rules = OperationRules {
            query_parameters: vec!["detail".into()],
            media_types: vec![],
        };
        assert_eq!(unknown_query_parameter(&rules, Some("detail=full")), None);
        assert_eq!(unknown_query_parameter(&rules, None), None);
        assert_eq!(
            unknown_query_parameter(&rules, Some("detail=full&fo%6F=1")),
            Some("foo".into())
        );
    }
}
