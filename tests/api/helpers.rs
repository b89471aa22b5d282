use std::net::SocketAddr;
use std::sync::{Arc, OnceLock};

use serde_json::{Value, json};
use tvi_service::configuration::ServeSettings;
use tvi_service::domain::profile::ProfileCatalog;
use tvi_service::model_cache::ModelCache;
use tvi_service::startup::Application;
use tvi_service::state::AppState;

/// The built-in profiles, computed once for the whole test binary.
pub fn catalog() -> Arc<ProfileCatalog> {
    static CATALOG: OnceLock<Arc<ProfileCatalog>> = OnceLock::new();
    CATALOG
        .get_or_init(|| Arc::new(ProfileCatalog::built_in()))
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

/// Starts the service on a random port with default settings.
pub async fn spawn_app() -> TestApp {
    spawn_app_with(ServeSettings::default()).await
}

pub async fn spawn_app_with(settings: ServeSettings) -> TestApp {
    let settings = ServeSettings {
        listen: "127.0.0.1:0".parse().unwrap(),
        ..settings
    };
    let application = Application::build_with_catalog(&settings, catalog())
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
    let application = Application::build_with_shared_cache(&settings, catalog(), models)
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

/// The rows of the README's section `heading` (up to the next heading) whose first cell starts
/// with `prefix`.
pub fn readme_rows(heading: &str, prefix: &str) -> Vec<&'static str> {
    include_str!("../../README.md")
        .split(heading)
        .nth(1)
        .unwrap_or_else(|| panic!("the README has {heading}"))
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
