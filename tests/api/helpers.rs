use std::net::SocketAddr;
use std::sync::{Arc, OnceLock};

use serde_json::{Value, json};
use tvi_service::api::state::AppState;
use tvi_service::domain::profile::ProfileCatalogue;
use tvi_service::machinery::model_cache::ModelCache;
use tvi_service::startup::Application;
use tvi_service::startup::configuration::ServeSettings;

/// The built-in profiles, computed once for the whole test binary.
pub fn catalogue() -> Arc<ProfileCatalogue> {
    static CATALOG: OnceLock<Arc<ProfileCatalogue>> = OnceLock::new();
    CATALOG
        .get_or_init(|| Arc::new(ProfileCatalogue::built_in()))
        .clone()
}

pub struct TestApp {
    pub address: SocketAddr,
    pub client: reqwest::Client,
    pub state: AppState,
}

impl TestApp {
    pub fn url(&self, path: &str) -> String {
        format!("http://{}{}", self.address, path)
    }

    pub async fn post_tvi(&self, body: &Value) -> reqwest::Response {
        self.client
            .post(self.url("/tvi"))
            .json(body)
            .send()
            .await
            .expect("request sent")
    }

    pub async fn post(&self, path: &str, body: &Value) -> reqwest::Response {
        self.client
            .post(self.url(path))
            .json(body)
            .send()
            .await
            .expect("request sent")
    }

    pub async fn get(&self, path: &str) -> reqwest::Response {
        self.client
            .get(self.url(path))
            .send()
            .await
            .expect("request sent")
    }
}

/// The service with a request timeout no model computation of a test comes near (ground
/// identifications take seconds, more on a loaded machine): a test must not depend on how fast
/// the machine is.
pub async fn patient_app() -> TestApp {
    spawn_app_with(ServeSettings {
        request_timeout_seconds: 600.0,
        ..ServeSettings::default()
    })
    .await
}

/// Starts the service on a random port with default settings.
pub async fn spawn_app() -> TestApp {
    spawn_app_with(ServeSettings::default()).await
}

pub async fn spawn_app_with(settings: ServeSettings) -> TestApp {
    let settings = ServeSettings {
        listen: "127.0.0.1:0".parse().unwrap(),
        ..settings
    };
    let application = Application::build_with_catalogue(&settings, catalogue())
        .await
        .expect("binds port 0");
    serve(application)
}

/// Runs a bound application in the background for the rest of the test.
fn serve(application: Application) -> TestApp {
    let address = application.local_addr().unwrap();
    let state = application.state().clone();
    tokio::spawn(application.run_until(std::future::pending()));
    TestApp {
        address,
        client: reqwest::Client::new(),
        state,
    }
}

/// Starts the service with a model cache shared by every app of the test binary, so that the
/// nominal site's rail receptance (seconds) is computed once for all vehicle-model tests.
pub async fn spawn_app_sharing_models() -> TestApp {
    spawn_app_sharing_models_with(ServeSettings::default()).await
}

/// As [`spawn_app_sharing_models`] with other settings (a longer timeout for studies that
/// compute several sites while other tests load the machine).
pub async fn spawn_app_sharing_models_with(settings: ServeSettings) -> TestApp {
    static MODELS: OnceLock<Arc<ModelCache>> = OnceLock::new();
    let models = MODELS
        .get_or_init(|| Arc::new(ModelCache::default()))
        .clone();
    let settings = ServeSettings {
        listen: "127.0.0.1:0".parse().unwrap(),
        ..settings
    };
    let application = Application::build_with_shared_cache(&settings, catalogue(), models)
        .await
        .expect("binds port 0");
    serve(application)
}

/// All 26 band labels from 1 to 315 Hz.
pub const LABELS_HZ: [f64; 26] = [
    1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0,
    50.0, 63.0, 80.0, 100.0, 125.0, 160.0, 200.0, 250.0, 315.0,
];

/// A spectrum with the same level in the first `bands` bands.
pub fn flat(level_db: f64, bands: usize) -> Value {
    json!({"frequencies_hz": &LABELS_HZ[..bands], "levels_db": vec![level_db; bands]})
}

/// A vehicle with a flat force density over 1–250 Hz.
pub fn vehicle(id: &str, level_db: f64) -> Value {
    json!({"id": id, "force_density": flat(level_db, 25)})
}

/// `examples/{name}.json`.
pub fn example(name: &str) -> Value {
    let path = format!("{}/examples/{name}.json", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The README's example request.
pub fn example_request() -> Value {
    serde_json::from_str(include_str!("../../examples/tvi-request.json")).unwrap()
}

/// Asserts a problem+json response with `status` and returns its body.
pub async fn problem(response: reqwest::Response, status: u16) -> Value {
    assert_eq!(response.status().as_u16(), status);
    assert_eq!(
        response.headers()["content-type"].to_str().unwrap(),
        "application/problem+json"
    );
    let body: Value = response.json().await.unwrap();
    for field in ["type", "title", "status", "detail", "errors"] {
        assert!(body.get(field).is_some(), "{field} missing from {body}");
    }
    assert_eq!(body["status"], status);
    body
}

/// The pointers of a problem's errors.
pub fn pointers(problem: &Value) -> Vec<String> {
    problem["errors"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["pointer"].as_str().unwrap().to_string())
        .collect()
}

/// Fields the OpenAPI document declares nullable: a null anywhere else is a bug.
const NULLABLE: [&str; 5] = [
    "vibration_std_db",
    "noise_std_db",
    "vibration_ci95_db",
    "noise_ci95_db",
    "std_db",
];

/// Asserts that a response holds no null except in documented nullable fields.
pub fn assert_no_stray_nulls(value: &Value) {
    fn walk(value: &Value, key: &str, path: &str) {
        match value {
            Value::Null => assert!(
                NULLABLE.contains(&key) || path.starts_with("/ranking_neighbours_distinguishable/"),
                "null at {path}"
            ),
            Value::Array(items) => {
                for (i, item) in items.iter().enumerate() {
                    walk(item, key, &format!("{path}/{i}"));
                }
            }
            Value::Object(map) => {
                for (k, v) in map {
                    walk(v, k, &format!("{path}/{k}"));
                }
            }
            _ => {}
        }
    }
    walk(value, "", "");
}

/// The README and the pages under `docs/` it hands its detail to, by path from the repository
/// root: what the drift tests read the examples and tables they pin from.
pub const DOCS: [(&str, &str); 4] = [
    ("README.md", include_str!("../../README.md")),
    ("docs/api.md", include_str!("../../docs/api.md")),
    (
        "docs/operations.md",
        include_str!("../../docs/operations.md"),
    ),
    (
        "docs/validation.md",
        include_str!("../../docs/validation.md"),
    ),
];

/// The text of `file`, one of [`DOCS`].
pub fn doc(file: &str) -> &'static str {
    DOCS.iter()
        .find(|(path, _)| *path == file)
        .unwrap_or_else(|| panic!("{file} is not among the pinned documents"))
        .1
}

/// The rows of `file`'s section `heading` (up to the next heading) whose first cell starts with
/// `prefix`.
pub fn doc_rows(file: &str, heading: &str, prefix: &str) -> Vec<&'static str> {
    doc(file)
        .split(heading)
        .nth(1)
        .unwrap_or_else(|| panic!("{file} has {heading}"))
        .lines()
        .take_while(|l| !l.starts_with('#'))
        .filter(|l| l.starts_with(prefix))
        .collect()
}

/// Asserts that each row's bold cells (this service's figures, `−` for minus) are `computed(n)`
/// for the row's index, to the table's 0.1 dB rounding.
pub fn assert_bold_cells(rows: &[&str], computed: impl Fn(usize) -> Vec<f64>) {
    for (n, row) in rows.iter().enumerate() {
        let bold: Vec<f64> = row
            .split("**")
            .skip(1)
            .step_by(2)
            .map(|cell| cell.replace('−', "-").parse().unwrap())
            .collect();
        let expected = computed(n);
        assert_eq!(bold.len(), expected.len(), "{row}");
        for (shown, got) in bold.iter().zip(&expected) {
            assert!((shown - got).abs() <= 0.051, "{row}: {got}");
        }
    }
}

/// A hand-written HTTP/2 client with prior knowledge that never opens any stream's
/// flow-control window (SETTINGS_INITIAL_WINDOW_SIZE = 0), blocking: from async tests, use it
/// inside `spawn_blocking`.
pub struct StalledHttp2 {
    stream: std::net::TcpStream,
    buffer: Vec<u8>,
}

/// One frame from the server.
#[derive(Debug)]
pub struct Http2Frame {
    pub kind: u8,
    pub payload: Vec<u8>,
}

pub const HTTP2_HEADERS: u8 = 0x1;
pub const HTTP2_RST_STREAM: u8 = 0x3;
pub const HTTP2_SETTINGS: u8 = 0x4;
pub const HTTP2_REFUSED_STREAM: u32 = 0x7;
pub const HTTP2_CANCEL: u32 = 0x8;

pub enum Http2Next {
    Frame(Http2Frame),
    Closed,
    TimedOut,
}

fn http2_frame(kind: u8, flags: u8, stream_id: u32, payload: &[u8]) -> Vec<u8> {
    let mut frame = (payload.len() as u32).to_be_bytes()[1..].to_vec();
    frame.extend([kind, flags]);
    frame.extend(stream_id.to_be_bytes());
    frame.extend(payload);
    frame
}

impl StalledHttp2 {
    /// Connects and sends the preface, its SETTINGS and `streams` requests `GET path`.
    pub fn open(address: SocketAddr, path: &str, streams: u32) -> std::io::Result<Self> {
        use std::io::Write;
        let mut stream = std::net::TcpStream::connect(address)?;
        let authority = address.to_string();
        // :method GET and :scheme http indexed, :path and :authority literal without indexing.
        let mut block = vec![0x82, 0x86, 0x04, path.len() as u8];
        block.extend(path.as_bytes());
        block.extend([0x01, authority.len() as u8]);
        block.extend(authority.as_bytes());
        let mut data = b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n".to_vec();
        data.extend(http2_frame(HTTP2_SETTINGS, 0, 0, &[0, 4, 0, 0, 0, 0]));
        for i in 0..streams {
            // END_STREAM | END_HEADERS
            data.extend(http2_frame(HTTP2_HEADERS, 0x5, 1 + 2 * i, &block));
        }
        stream.write_all(&data)?;
        Ok(Self {
            stream,
            buffer: Vec::new(),
        })
    }

    /// The next frame before `deadline`; the server's SETTINGS are acknowledged on the way.
    pub fn next(&mut self, deadline: std::time::Instant) -> Http2Next {
        use std::io::{Read, Write};
        loop {
            if self.buffer.len() >= 9 {
                let length = u32::from_be_bytes([0, self.buffer[0], self.buffer[1], self.buffer[2]])
                    as usize;
                if self.buffer.len() >= 9 + length {
                    let frame: Vec<u8> = self.buffer.drain(..9 + length).collect();
                    let (kind, flags) = (frame[3], frame[4]);
                    if kind == HTTP2_SETTINGS && flags & 0x1 == 0 {
                        let _ = self
                            .stream
                            .write_all(&http2_frame(HTTP2_SETTINGS, 0x1, 0, &[]));
                    }
                    return Http2Next::Frame(Http2Frame {
                        kind,
                        payload: frame[9..].to_vec(),
                    });
                }
            }
            let left = deadline.saturating_duration_since(std::time::Instant::now());
            if left.is_zero() {
                return Http2Next::TimedOut;
            }
            self.stream.set_read_timeout(Some(left)).unwrap();
            let mut chunk = [0u8; 16384];
            match self.stream.read(&mut chunk) {
                Ok(0) => return Http2Next::Closed,
                Ok(n) => self.buffer.extend(&chunk[..n]),
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) =>
                {
                    return Http2Next::TimedOut;
                }
                Err(_) => return Http2Next::Closed,
            }
        }
    }
}

/// A free loopback port (bound, then released for a child process).
pub fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}
