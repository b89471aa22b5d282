//! Service processes whose model work the test holds: a real `tvi-service` process
//! started with `TVI_TEST_HOLD_MODEL_WORK`, a file that, while it exists, keeps every model
//! computation waiting at its start (`domain::progress::held_for_tests`, in every build). A
//! test that needs a computation to be running when it stops, kills, times out or crowds a
//! process creates the file, does what it tests, and removes it: nothing here depends on how
//! long a computation takes.

use std::io::{BufRead, BufReader};
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use serde_json::{Value, json};

/// The file whose existence holds model work, in a directory of the test's own.
pub struct Hold {
    _dir: tempfile::TempDir,
    path: PathBuf,
}

impl Hold {
    /// A hold, held from the start.
    pub fn new() -> Self {
        let dir = tempfile::Builder::new()
            .prefix("tvi-hold-")
            .tempdir()
            .unwrap();
        let path = dir.path().join("hold");
        std::fs::write(&path, b"held").unwrap();
        Hold { _dir: dir, path }
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Lets every held computation go on (and every later one run at once).
    pub fn release(&self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// A service process (killed when dropped) with its log lines.
pub struct Service {
    child: Child,
    pub address: SocketAddr,
    pub log: Arc<Mutex<Vec<String>>>,
    pub client: reqwest::Client,
}

impl Service {
    /// `tvi-service serve` on port 0 with `args`, its model work held by `hold`, once it is
    /// ready.
    pub fn start(hold: &Hold, args: &[&str]) -> Service {
        let mut child = Command::new(env!("CARGO_BIN_EXE_tvi-service"))
            .args([
                "serve",
                "--listen",
                "127.0.0.1:0",
                "--warm-vehicle-model",
                "false",
            ])
            .args(args)
            .env("RUST_LOG", "info")
            .env("TVI_TEST_HOLD_MODEL_WORK", hold.path())
            .env("XDG_CACHE_HOME", hold.path().with_file_name("xdg-cache"))
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut reader = BufReader::new(child.stderr.take().unwrap());
        let (mut address, mut ready) = (None, false);
        let log = Arc::new(Mutex::new(Vec::new()));
        while address.is_none() || !ready {
            let mut line = String::new();
            assert!(
                reader.read_line(&mut line).unwrap() > 0,
                "the service exited before serving: {:?}",
                log.lock().unwrap()
            );
            if let Ok(entry) = serde_json::from_str::<Value>(&line) {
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
            log.lock().unwrap().push(line);
        }
        let lines = log.clone();
        std::thread::spawn(move || {
            for line in reader.lines().map_while(Result::ok) {
                lines.lock().unwrap().push(line);
            }
        });
        Service {
            child,
            address: address.unwrap(),
            log,
            client: reqwest::Client::new(),
        }
    }

    pub fn url(&self, path: &str) -> String {
        format!("http://{}{path}", self.address)
    }

    /// `POST path` with `body` as a job (`Prefer: respond-async`, plus `prefer` when given)
    /// with the API key `key` (none: no header).
    pub async fn submit(
        &self,
        path: &str,
        body: &Value,
        key: Option<&str>,
        prefer: &str,
    ) -> reqwest::Response {
        let mut request = self
            .client
            .post(self.url(path))
            .header("prefer", format!("respond-async{prefer}"))
            .json(body);
        if let Some(key) = key {
            request = request.bearer_auth(key);
        }
        request.send().await.unwrap()
    }

    /// `GET path` with the API key `key`.
    pub async fn get(&self, path: &str, key: Option<&str>) -> reqwest::Response {
        let mut request = self.client.get(self.url(path));
        if let Some(key) = key {
            request = request.bearer_auth(key);
        }
        request.send().await.unwrap()
    }

    /// The status of job `id` (200 expected).
    pub async fn job(&self, id: &str, key: Option<&str>) -> Value {
        let response = self.get(&format!("/jobs/{id}"), key).await;
        assert_eq!(response.status(), 200, "job {id}");
        response.json().await.unwrap()
    }

    /// Polls job `id` until `state` says what `until` wants, for at most `within`.
    pub async fn job_until(
        &self,
        id: &str,
        key: Option<&str>,
        within: Duration,
        until: impl Fn(&str) -> bool,
    ) -> Value {
        let started = Instant::now();
        loop {
            let status = self.job(id, key).await;
            if until(status["state"].as_str().unwrap()) {
                return status;
            }
            assert!(started.elapsed() < within, "job {id} still {status}");
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }

    /// Polls job `id` until its model is at its held start: running, its frequencies planned
    /// (a job is running as soon as a worker has it, before its model is admitted and plans).
    pub async fn job_until_planned(&self, id: &str, key: Option<&str>) -> Value {
        let started = Instant::now();
        loop {
            let status = self.job(id, key).await;
            if status["state"] == "running"
                && status["progress"]["frequencies_planned"].as_u64() > Some(0)
            {
                return status;
            }
            assert!(
                started.elapsed() < Duration::from_secs(30),
                "job {id} still {status}"
            );
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }

    /// Sends SIGTERM.
    pub fn terminate(&self) {
        let status = Command::new("kill")
            .args(["-TERM", &self.child.id().to_string()])
            .status()
            .unwrap();
        assert!(status.success());
    }

    /// Waits for the process to exit, for at most `within`.
    pub fn wait_exit(&mut self, within: Duration) -> ExitStatus {
        let started = Instant::now();
        loop {
            if let Some(status) = self.child.try_wait().unwrap() {
                return status;
            }
            assert!(started.elapsed() < within, "the service is still running");
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// The log lines (JSON) whose message is `message`.
    pub fn logged(&self, message: &str) -> Vec<Value> {
        self.log
            .lock()
            .unwrap()
            .iter()
            .filter_map(|line| serde_json::from_str::<Value>(line).ok())
            .filter(|entry| entry["fields"]["message"] == message)
            .collect()
    }
}

impl Drop for Service {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// A small site of the track–ground model, one of many (`n` sets the distance), cheap once the
/// hold lets it go.
pub fn small_site(n: u32) -> Value {
    json!({"distances_m": [8 + n], "bands_hz": [10, 20]})
}

/// The job id of a 202.
pub async fn accepted_id(response: reqwest::Response) -> String {
    assert_eq!(response.status(), 202);
    let status: Value = response.json().await.unwrap();
    status["id"].as_str().unwrap().to_string()
}
