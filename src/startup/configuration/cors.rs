//! Browsers' cross-origin access (CORS, `--cors-allow-origins`): which origins may call the API,
//! with which methods, and which headers they send and read.

use axum::http::{HeaderName, HeaderValue, Method, header};
use tower_http::cors::{AllowOrigin, CorsLayer};

use super::invalid;

/// CORS for the comma-separated origins `allow_origins` (`*` for any); `Ok(None)` (no CORS
/// headers) without any, an error for an origin that is not a valid header value or a `*` among
/// others.
pub(super) fn cors_layer(allow_origins: Option<&str>) -> std::io::Result<Option<CorsLayer>> {
    let Some(list) = allow_origins else {
        return Ok(None);
    };
    let origins: Vec<&str> = list
        .split(',')
        .map(str::trim)
        .filter(|o| !o.is_empty())
        .collect();
    if origins.is_empty() {
        return Ok(None);
    }
    let allow = if origins == ["*"] {
        AllowOrigin::any()
    } else {
        let values = origins
            .iter()
            .map(|o| {
                if *o == "*" {
                    return Err(invalid(format!(
                        "CORS origin \"*\" cannot be combined with others: {list}"
                    )));
                }
                HeaderValue::from_str(o)
                    .map_err(|_| invalid(format!("{o} is not a valid CORS origin")))
            })
            .collect::<std::io::Result<Vec<_>>>()?;
        AllowOrigin::list(values)
    };
    Ok(Some(
        CorsLayer::new()
            .allow_origin(allow)
            .allow_methods([Method::GET, Method::POST, Method::DELETE])
            .allow_headers([
                header::CONTENT_TYPE,
                header::AUTHORIZATION,
                HeaderName::from_static("x-request-id"),
                HeaderName::from_static("prefer"),
            ])
            .expose_headers([
                HeaderName::from_static("x-request-id"),
                header::RETRY_AFTER,
                header::LOCATION,
                header::CONTENT_LOCATION,
                HeaderName::from_static("preference-applied"),
            ]),
    ))
}

#[cfg(test)]
mod tests {
    use std::convert::Infallible;

    use axum::http::{Request, Response};
    use tower::{Layer, ServiceExt};

    use super::*;

    /// The answer of a service behind `layer` to a preflight from `origin`.
    async fn preflight(layer: &CorsLayer, origin: &str) -> Response<String> {
        let service = layer.layer(tower::service_fn(|_: Request<String>| async {
            Ok::<_, Infallible>(Response::new(String::new()))
        }));
        let request = Request::builder()
            .method(Method::OPTIONS)
            .uri("/tvi")
            .header(header::ORIGIN, origin)
            .header(header::ACCESS_CONTROL_REQUEST_METHOD, "POST")
            .header(header::ACCESS_CONTROL_REQUEST_HEADERS, "authorization")
            .body(String::new())
            .unwrap();
        service.oneshot(request).await.unwrap()
    }

    fn allowed_origin(response: &Response<String>) -> Option<&str> {
        response
            .headers()
            .get(header::ACCESS_CONTROL_ALLOW_ORIGIN)
            .map(|v| v.to_str().unwrap())
    }

    #[tokio::test]
    async fn listed_origins_are_allowed_and_others_are_not() {
        // A browser may call the API from a listed origin (spaces around commas ignored), with
        // the bearer key; another origin gets no Access-Control-Allow-Origin, so its browser
        // refuses it the answer.
        let layer = cors_layer(Some(" https://a.example , https://b.example,"))
            .unwrap()
            .expect("a layer");
        let listed = preflight(&layer, "https://b.example").await;
        assert_eq!(allowed_origin(&listed), Some("https://b.example"));
        let headers = listed.headers()[header::ACCESS_CONTROL_ALLOW_HEADERS]
            .to_str()
            .unwrap();
        assert!(headers.contains("authorization"), "{headers}");
        let methods = listed.headers()[header::ACCESS_CONTROL_ALLOW_METHODS]
            .to_str()
            .unwrap();
        assert!(
            methods.contains("POST") && methods.contains("DELETE"),
            "{methods}"
        );
        let other = preflight(&layer, "https://c.example").await;
        assert_eq!(allowed_origin(&other), None);
        // `*` alone allows any origin.
        let any = cors_layer(Some("*")).unwrap().expect("a layer");
        assert_eq!(
            allowed_origin(&preflight(&any, "https://c.example").await),
            Some("*")
        );
    }

    #[test]
    fn no_origins_are_no_cors_and_a_bad_one_is_an_error() {
        // Absent or empty (commas and spaces only): no CORS headers at all. An origin that is
        // not a header value, or `*` among named origins, is refused with what is wrong.
        assert!(cors_layer(None).unwrap().is_none());
        assert!(cors_layer(Some(" , ,")).unwrap().is_none());
        let error = cors_layer(Some("https://a.example,https://b\nexample")).expect_err("refused");
        assert_eq!(error.kind(), std::io::ErrorKind::InvalidInput);
        assert_eq!(
            error.to_string(),
            "https://b\nexample is not a valid CORS origin"
        );
        let error = cors_layer(Some("https://a.example,*")).expect_err("refused");
        assert_eq!(
            error.to_string(),
            "CORS origin \"*\" cannot be combined with others: https://a.example,*"
        );
        // The settings' layer is the one of their --cors-allow-origins.
        let settings = crate::startup::configuration::ServeSettings {
            cors_allow_origins: Some("https://a.example".into()),
            ..Default::default()
        };
        assert!(settings.cors_layer().unwrap().is_some());
        assert!(
            crate::startup::configuration::ServeSettings::default()
                .cors_layer()
                .unwrap()
                .is_none()
        );
    }
}
