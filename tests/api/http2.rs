//! HTTP/2: off unless configured; with `--http2`, a connection has at most 16 streams and a stream
//! whose client gives it no window is reset after the write timeout.

use std::time::{Duration, Instant};

use tvi_service::startup::configuration::ServeSettings;

use crate::helpers::{
    HTTP2_CANCEL, HTTP2_HEADERS, HTTP2_REFUSED_STREAM, HTTP2_RST_STREAM, Http2Next, StalledHttp2,
    spawn_app, spawn_app_with,
};

#[tokio::test]
async fn http2_prior_knowledge_is_refused_by_default() {
    let app = spawn_app().await;
    let address = app.address;
    let (frames, closed) = tokio::task::spawn_blocking(move || {
        let mut client = StalledHttp2::open(address, "/healthz", 1).unwrap();
        let deadline = Instant::now() + Duration::from_secs(5);
        let mut frames = Vec::new();
        loop {
            match client.next(deadline) {
                Http2Next::Frame(frame) => frames.push(frame.kind),
                Http2Next::Closed => return (frames, true),
                Http2Next::TimedOut => return (frames, false),
            }
        }
    })
    .await
    .unwrap();
    assert!(closed, "the connection is still open");
    assert!(frames.is_empty(), "HTTP/2 frames came back: {frames:?}");
}

#[tokio::test]
async fn with_http2_a_connection_has_16_streams_and_one_without_window_is_reset() {
    let app = spawn_app_with(ServeSettings {
        http2: true,
        write_timeout_seconds: 0.5,
        ..ServeSettings::default()
    })
    .await;
    let address = app.address;
    let (answered, refused, cancelled) = tokio::task::spawn_blocking(move || {
        // 20 requests at once: 16 are taken, 4 refused; the 16 answers' bodies never get window.
        let mut client = StalledHttp2::open(address, "/healthz", 20).unwrap();
        let deadline = Instant::now() + Duration::from_secs(10);
        let (mut answered, mut refused, mut cancelled) = (0, 0, 0);
        while refused + cancelled < 20 {
            let Http2Next::Frame(frame) = client.next(deadline) else {
                break;
            };
            let code = frame
                .payload
                .get(..4)
                .map(|c| u32::from_be_bytes(c.try_into().unwrap()));
            match (frame.kind, code) {
                (HTTP2_HEADERS, _) => answered += 1,
                (HTTP2_RST_STREAM, Some(HTTP2_REFUSED_STREAM)) => refused += 1,
                (HTTP2_RST_STREAM, Some(HTTP2_CANCEL)) => cancelled += 1,
                _ => {}
            }
        }
        (answered, refused, cancelled)
    })
    .await
    .unwrap();
    assert_eq!(
        (answered, refused, cancelled),
        (16, 4, 16),
        "(answer heads, streams refused, streams reset for want of window)"
    );
    assert_eq!(app.get("/healthz").await.status(), 200);
}

#[tokio::test]
async fn with_http2_a_client_that_reads_gets_a_long_answer_whole() {
    let app = spawn_app_with(ServeSettings {
        http2: true,
        write_timeout_seconds: 0.5,
        ..ServeSettings::default()
    })
    .await;
    let tcp = tokio::net::TcpStream::connect(app.address).await.unwrap();
    let (mut client, connection) = h2::client::handshake(tcp).await.unwrap();
    tokio::spawn(connection);
    let request = axum::http::Request::get(format!("http://{}/openapi.json", app.address))
        .body(())
        .unwrap();
    let (answer, _) = client.send_request(request, true).unwrap();
    let answer = answer.await.unwrap();
    assert_eq!(answer.status(), 200);
    let mut body = answer.into_body();
    let mut bytes = Vec::new();
    while let Some(chunk) = body.data().await {
        let chunk = chunk.unwrap();
        body.flow_control().release_capacity(chunk.len()).unwrap();
        bytes.extend(chunk);
    }
    // Far more than the 64 KiB initial window: it took many window updates.
    assert!(bytes.len() > 300_000, "{} bytes", bytes.len());
    let document: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
    assert!(document["paths"].is_object());
}
