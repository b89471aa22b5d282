//! SIGTERM stops accepting, closes connections without a request at once, finishes the request
//! in flight, and exits 0.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::process::{Command, Stdio};
use std::time::Duration;

use crate::helpers::example_request;

/// Starts the release binary on port 0 with `args` and waits until it is ready; its log is
/// drained in the background.
fn start_server(args: &[&str]) -> (std::process::Child, SocketAddr) {
    let mut server = Command::new(env!("CARGO_BIN_EXE_tvi-service"))
        .args(["--listen", "127.0.0.1:0", "--no-persistent-cache"])
        .args(args)
        .env("RUST_LOG", "info")
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The JSON log line "serving" names the bound address; "ready" says the profiles are computed.
    let mut log = BufReader::new(server.stderr.take().unwrap());
    let (mut address, mut ready): (Option<SocketAddr>, bool) = (None, false);
    while address.is_none() || !ready {
        let mut line = String::new();
        assert!(
            log.read_line(&mut line).unwrap() > 0,
            "server exited before serving"
        );
        let Ok(entry) = serde_json::from_str::<serde_json::Value>(&line) else {
            continue;
        };
        match entry["fields"]["message"].as_str() {
            Some("serving") => {
                address = entry["fields"]["address"]
                    .as_str()
                    .and_then(|a| a.parse().ok())
            }
            Some("ready") => ready = true,
            _ => {}
        }
    }
    let address = address.unwrap();
    std::thread::spawn(move || std::io::copy(&mut log, &mut std::io::sink()));
    (server, address)
}

fn terminate(server: &std::process::Child) {
    let killed = Command::new("kill")
        .args(["-TERM", &server.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
}

#[test]
#[cfg(unix)]
fn sigterm_finishes_the_request_in_flight_then_exits_zero() {
    let (mut server, address) = start_server(&[]);

    // Headers and half the body, then SIGTERM, then the rest: the request was accepted before
    // the signal and must be answered in full.
    let body = serde_json::to_vec(&example_request()).unwrap();
    let (first, rest) = body.split_at(body.len() / 2);
    let mut stream = TcpStream::connect(address).unwrap();
    write!(
        stream,
        "POST /tvi HTTP/1.1\r\nHost: test\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
        body.len()
    )
    .unwrap();
    stream.write_all(first).unwrap();
    std::thread::sleep(Duration::from_millis(300));
    terminate(&server);
    std::thread::sleep(Duration::from_millis(300));
    stream.write_all(rest).unwrap();
    let mut response = String::new();
    stream.read_to_string(&mut response).unwrap();
    assert!(response.starts_with("HTTP/1.1 200"), "{response}");
    assert!(response.contains("\"ranking\""));

    let status = server.wait().unwrap();
    assert!(status.success(), "{status}");
    assert!(
        TcpStream::connect(address).is_err(),
        "still accepting after shutdown"
    );
}

#[test]
#[cfg(unix)]
fn sigterm_closes_connections_without_a_request_at_once() {
    // Finding 4 of the hardening review: one half-sent request head made SIGTERM wait the whole
    // grace period and exit 1 although no request was running.
    let (mut server, address) = start_server(&["--shutdown-grace-seconds", "20"]);
    let mut half_sent = TcpStream::connect(address).unwrap();
    half_sent
        .write_all(b"POST /tvi HTTP/1.1\r\nHost: test\r\nContent-Type: applic")
        .unwrap();
    let mut idle = TcpStream::connect(address).unwrap();
    idle.write_all(b"GET /healthz HTTP/1.1\r\nHost: test\r\n\r\n")
        .unwrap();
    let mut answer = [0u8; 12];
    idle.read_exact(&mut answer).unwrap();
    assert_eq!(&answer, b"HTTP/1.1 200");
    let _silent = TcpStream::connect(address).unwrap();
    std::thread::sleep(Duration::from_millis(100));
    terminate(&server);
    // Exit status 0: every connection was closed before the grace period ran out.
    let status = server.wait().unwrap();
    assert!(status.success(), "{status}");
}

#[test]
#[cfg(unix)]
fn sigterm_resets_an_http2_stream_without_window_and_exits_zero() {
    // One stream that never got window held SIGTERM for the whole grace and exit status 1.
    let (mut server, address) = start_server(&["--http2", "--shutdown-grace-seconds", "20"]);
    let mut client = crate::helpers::StalledHttp2::open(address, "/openapi.json", 1).unwrap();
    let deadline = std::time::Instant::now() + Duration::from_secs(10);
    loop {
        match client.next(deadline) {
            crate::helpers::Http2Next::Frame(frame)
                if frame.kind == crate::helpers::HTTP2_HEADERS =>
            {
                break;
            }
            crate::helpers::Http2Next::Frame(_) => {}
            _ => panic!("no answer head"),
        }
    }
    let signalled = std::time::Instant::now();
    terminate(&server);
    let status = loop {
        if let Some(status) = server.try_wait().unwrap() {
            break status;
        }
        assert!(
            signalled.elapsed() < Duration::from_secs(15),
            "still running"
        );
        std::thread::sleep(Duration::from_millis(50));
    };
    assert!(status.success(), "{status}");
}

/// A SIGTERM that comes as soon as the service says it serves drains it (exit status 0): the
/// handlers are installed before that line. They were installed when the server's shutdown task
/// first ran, so a signal in between killed the process (signal 15), as a loaded machine showed
/// in `sigterm_resets_an_http2_stream_without_window_and_exits_zero`.
#[test]
#[cfg(unix)]
fn a_sigterm_right_after_serving_is_drained() {
    for _ in 0..10 {
        let mut server = Command::new(env!("CARGO_BIN_EXE_tvi-service"))
            .args(["--listen", "127.0.0.1:0", "--no-persistent-cache"])
            .env("RUST_LOG", "info")
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut log = BufReader::new(server.stderr.take().unwrap());
        loop {
            let mut line = String::new();
            assert!(
                log.read_line(&mut line).unwrap() > 0,
                "exited before serving"
            );
            if line.contains("\"serving\"") {
                break;
            }
        }
        // The signal straight from this thread: no `kill` process to start in between.
        // SAFETY: kill(2) with a child's pid and SIGTERM has no memory effects here.
        assert_eq!(unsafe { libc::kill(server.id() as i32, libc::SIGTERM) }, 0);
        let status = server.wait().unwrap();
        assert!(status.success(), "{status}");
    }
}
