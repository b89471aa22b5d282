//! `GET /`: a page for engineers who do not program (no build step, no CDN: its three files are
//! in the binary). It calls `POST /tvi` and `GET /profiles` like any client; it is not an API
//! operation, so it is not in the OpenAPI document.

use axum::Router;
use axum::http::header;
use axum::response::IntoResponse;
use axum::routing::get;

use crate::api::state::AppState;

const INDEX_HTML: &str = include_str!("page_assets/index.html");
const PAGE_JS: &str = include_str!("page_assets/page.js");
const PAGE_CSS: &str = include_str!("page_assets/page.css");
/// The page's icon, also at `/favicon.ico` where browsers look for one unasked (an SVG: every
/// current browser draws one whatever the path's extension, as its type says).
const FAVICON_SVG: &str = include_str!("page_assets/favicon.svg");

/// Only this origin's own script, styles and API; figures arrive as blob images.
const CONTENT_SECURITY_POLICY: &str = "default-src 'none'; script-src 'self'; style-src 'self'; \
     img-src 'self' blob:; connect-src 'self'; base-uri 'none'; form-action 'none'; \
     frame-ancestors 'none'";

fn asset(content_type: &'static str, body: &'static str) -> impl IntoResponse {
    (
        [
            (header::CONTENT_TYPE, content_type),
            (header::CONTENT_SECURITY_POLICY, CONTENT_SECURITY_POLICY),
            (header::X_CONTENT_TYPE_OPTIONS, "nosniff"),
            (header::CACHE_CONTROL, "no-cache"),
        ],
        body,
    )
}

pub fn router() -> Router<AppState> {
    Router::new()
        .route(
            "/",
            get(|| async { asset("text/html; charset=utf-8", INDEX_HTML) }),
        )
        .route(
            "/assets/page.js",
            get(|| async { asset("text/javascript; charset=utf-8", PAGE_JS) }),
        )
        .route(
            "/assets/page.css",
            get(|| async { asset("text/css; charset=utf-8", PAGE_CSS) }),
        )
        .route(
            "/assets/favicon.svg",
            get(|| async { asset("image/svg+xml", FAVICON_SVG) }),
        )
        .route(
            "/favicon.ico",
            get(|| async { asset("image/svg+xml", FAVICON_SVG) }),
        )
}
