#![allow(dead_code)] // each bench uses part of it
//! The release binary under test, started on a loopback port, shared by the load and server-CPU
//! benches: built with the `bench-echo` feature into its own target directory (so that
//! `cargo bench` does not overwrite it with a build without the feature).

use std::process::{Child, Command, Stdio};
use std::time::Duration;

pub fn binary() -> String {
    std::env::var("TVI_LOAD_BINARY").unwrap_or_else(|_| "target/load/release/tvi-service".into())
}

pub struct Server {
    pub child: Child,
    pub url: String,
}

impl Server {
    /// Starts the binary on `127.0.0.1:port` with `args`, its persistent model cache off, and
    /// waits until `/readyz` answers 200.
    pub async fn start(port: u16, args: &[&str]) -> Server {
        // Benches measure computing, not the disk, and never write the user's cache.
        let args: Vec<&str> = ["--no-persistent-cache"]
            .iter()
            .chain(args)
            .copied()
            .collect();
        Self::start_binary(&binary(), port, &args).await
    }

    /// Starts `binary` (any build of the service) on `127.0.0.1:port` with `args` alone and
    /// waits until `/readyz` answers 200.
    pub async fn start_binary(binary: &str, port: u16, args: &[&str]) -> Server {
        let listen = format!("127.0.0.1:{port}");
        let mut child = Command::new(binary)
            .args(["--listen", &listen])
            .args(args)
            .env("RUST_LOG", "warn")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect(
                "build first: cargo build --release --features bench-echo --target-dir target/load",
            );
        let url = format!("http://{listen}");
        let client = reqwest::Client::new();
        for _ in 0..400 {
            if let Ok(r) = client.get(format!("{url}/readyz")).send().await
                && r.status() == 200
            {
                return Server { child, url };
            }
            tokio::time::sleep(Duration::from_millis(25)).await;
        }
        let _ = child.kill();
        let _ = child.wait();
        panic!("server did not become ready");
    }

    fn proc_file(&self, name: &str) -> String {
        std::fs::read_to_string(format!("/proc/{}/{name}", self.child.id())).unwrap_or_default()
    }

    /// Peak resident set size so far, in MiB (VmHWM).
    pub fn peak_rss_mib(&self) -> f64 {
        self.proc_file("status")
            .lines()
            .find(|l| l.starts_with("VmHWM:"))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|kb| kb.parse::<f64>().ok())
            .map_or(f64::NAN, |kb| kb / 1024.0)
    }

    /// The server's own CPU time so far (user + system, all its threads, those ended included),
    /// in seconds, from `/proc/PID/stat` (clock ticks of `getconf CLK_TCK`).
    pub fn cpu_seconds(&self) -> f64 {
        let stat = self.proc_file("stat");
        // Fields after the command name, which is in parentheses and may hold spaces.
        let after = &stat[stat.rfind(')').map_or(0, |i| i + 2)..];
        let fields: Vec<&str> = after.split_whitespace().collect();
        let ticks = |i: usize| {
            fields
                .get(i)
                .and_then(|f| f.parse::<f64>().ok())
                .unwrap_or(0.0)
        };
        // utime and stime are fields 14 and 15 of the whole line, 12 and 13 after the name.
        (ticks(11) + ticks(12)) / clock_ticks_per_second()
    }

    pub fn terminate(&self) {
        Command::new("kill")
            .args(["-TERM", &self.child.id().to_string()])
            .status()
            .unwrap();
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn clock_ticks_per_second() -> f64 {
    static TICKS: std::sync::OnceLock<f64> = std::sync::OnceLock::new();
    *TICKS.get_or_init(|| {
        Command::new("getconf")
            .arg("CLK_TCK")
            .output()
            .ok()
            .and_then(|o| String::from_utf8_lossy(&o.stdout).trim().parse().ok())
            .unwrap_or(100.0)
    })
}

/// A `POST /tvi` body of `vehicles` copies of the README example's second vehicle (one
/// measurement each), with ids `V0`, `V1`, …
pub fn many_vehicles_request(vehicles: usize) -> Vec<u8> {
    let example: serde_json::Value =
        serde_json::from_str(include_str!("../../examples/tvi-request.json")).unwrap();
    let template = example["vehicles"][1].clone();
    let vehicles: Vec<serde_json::Value> = (0..vehicles)
        .map(|i| {
            let mut v = template.clone();
            v["id"] = format!("V{i}").into();
            v
        })
        .collect();
    serde_json::to_vec(&serde_json::json!({"vehicles": vehicles})).unwrap()
}
