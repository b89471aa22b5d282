//! `GET /`, the page for engineers, driven end to end in a real browser: headless Chromium
//! through ChromeDriver (W3C WebDriver, spoken here with reqwest), uploading
//! `examples/tvi-request.csv` and reading the ranking table and the profile list, without API keys
//! and with them, failing on any error in the page's console. Skipped, saying so, where no
//! Chromium and ChromeDriver are installed, unless `TVI_REQUIRE_BROWSER` is set (`.ci/run` sets
//! it once it has installed them).

use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::{Value, json};

use tvi_service::startup::configuration::ServeSettings;

use crate::helpers::{spawn_app, spawn_app_with};

pub(crate) const CHROMIUM: &str = "/usr/bin/chromium";
const CHROMEDRIVER: &str = "/usr/bin/chromedriver";
/// W3C WebDriver's key of an element reference.
const ELEMENT: &str = "element-6066-11e4-a52e-4f735466cecf";

pub(crate) struct Driver {
    process: Child,
    url: String,
    client: reqwest::Client,
}

impl Drop for Driver {
    fn drop(&mut self) {
        let _ = self.process.kill();
        let _ = self.process.wait();
    }
}

impl Driver {
    pub(crate) async fn start() -> Driver {
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port();
        let process = Command::new(CHROMEDRIVER)
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("chromedriver starts");
        let driver = Driver {
            process,
            url: format!("http://127.0.0.1:{port}"),
            client: reqwest::Client::new(),
        };
        let started = Instant::now();
        while started.elapsed() < Duration::from_secs(20) {
            if let Ok(response) = driver
                .client
                .get(format!("{}/status", driver.url))
                .send()
                .await
                && response.status() == 200
            {
                return driver;
            }
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
        panic!("chromedriver did not start");
    }

    pub(crate) async fn call(
        &self,
        method: reqwest::Method,
        path: &str,
        body: Option<Value>,
    ) -> Value {
        let mut request = self.client.request(method, format!("{}{path}", self.url));
        if let Some(body) = body {
            request = request.json(&body);
        }
        let answer: Value = request.send().await.unwrap().json().await.unwrap();
        answer["value"].clone()
    }

    pub(crate) async fn session(&self) -> String {
        // The flags a root, offline, display-less machine needs (env/machines/rust.md).
        let capabilities = json!({"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:chromeOptions": {"binary": CHROMIUM, "args": [
                "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--disable-quic", "--no-first-run", "--disable-background-networking",
                "--disable-component-update", "--disable-sync"]}
        }}});
        let value = self
            .call(reqwest::Method::POST, "/session", Some(capabilities))
            .await;
        value["sessionId"]
            .as_str()
            .unwrap_or_else(|| panic!("no session: {value}"))
            .to_string()
    }
}

pub(crate) fn installed() -> bool {
    std::path::Path::new(CHROMIUM).exists() && std::path::Path::new(CHROMEDRIVER).exists()
}

/// Records what would reach the console as an error: uncaught exceptions, rejected promises and
/// `console.error` calls, from before the page's own script runs.
pub(crate) const ERROR_HOOK: &str = "window.__pageErrors = [];\
    addEventListener('error', e => __pageErrors.push(String(e.message)));\
    addEventListener('unhandledrejection', e => __pageErrors.push(String(e.reason)));\
    const consoleError = console.error;\
    console.error = (...args) => { __pageErrors.push(args.join(' ')); consoleError(...args); };";

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_engineer_uploads_the_example_csv_and_sees_the_ranking() {
    upload_the_example_csv_and_read_the_ranking(None).await;
}

/// With API keys on, the page and its assets load without a key; once the key is typed in, the
/// profile list fills and Compute answers.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn with_api_keys_on_the_page_loads_lists_profiles_and_computes() {
    upload_the_example_csv_and_read_the_ranking(Some("page-key")).await;
}

async fn upload_the_example_csv_and_read_the_ranking(api_key: Option<&str>) {
    if !installed() {
        assert!(
            std::env::var_os("TVI_REQUIRE_BROWSER").is_none(),
            "TVI_REQUIRE_BROWSER is set but {CHROMIUM} or {CHROMEDRIVER} is missing"
        );
        eprintln!(
            "SKIPPED: no browser here ({CHROMIUM} and {CHROMEDRIVER}; apt-get install chromium chromium-driver)"
        );
        return;
    }
    let app = match api_key {
        Some(key) => {
            spawn_app_with(ServeSettings {
                api_keys: Some(key.into()),
                ..ServeSettings::default()
            })
            .await
        }
        None => spawn_app().await,
    };
    let driver = Driver::start().await;
    let session = driver.session().await;
    let at = |path: &str| format!("/session/{session}{path}");
    let post = reqwest::Method::POST;
    driver
        .call(
            post.clone(),
            &at("/goog/cdp/execute"),
            Some(json!({"cmd": "Page.addScriptToEvaluateOnNewDocument", "params": {"source": ERROR_HOOK}})),
        )
        .await;
    driver
        .call(
            post.clone(),
            &at("/url"),
            Some(json!({"url": app.url("/")})),
        )
        .await;
    let find = |selector: &'static str| {
        let driver = &driver;
        async move {
            let found = driver
                .call(
                    reqwest::Method::POST,
                    &at("/element"),
                    Some(json!({"using": "css selector", "value": selector})),
                )
                .await;
            found[ELEMENT]
                .as_str()
                .unwrap_or_else(|| panic!("{selector}: {found}"))
                .to_string()
        }
    };
    // The profile list fills from GET /profiles: one option per profile after the default.
    if let Some(key) = api_key {
        // Typed in, then Tab: the field's change event, as when a user moves on.
        let field = find("#key").await;
        driver
            .call(
                post.clone(),
                &at(&format!("/element/{field}/value")),
                Some(json!({"text": format!("{key}\u{E004}")})),
            )
            .await;
    }
    let mut profiles = app.client.get(app.url("/profiles"));
    if let Some(key) = api_key {
        profiles = profiles.bearer_auth(key);
    }
    let listed: Value = profiles.send().await.unwrap().json().await.unwrap();
    let expected: Vec<String> = listed["profiles"]
        .as_array()
        .expect("a list of profiles")
        .iter()
        .map(|p| p["id"].as_str().expect("an id").to_string())
        .collect();
    let started = Instant::now();
    let options = loop {
        let script = json!({"script": "return [...document.querySelectorAll('#profile option')].map(o => o.value).filter(v => v)", "args": []});
        let options = driver
            .call(post.clone(), &at("/execute/sync"), Some(script))
            .await;
        let options: Vec<String> = serde_json::from_value(options).unwrap_or_default();
        if options.len() == expected.len() || started.elapsed() > Duration::from_secs(20) {
            break options;
        }
        tokio::time::sleep(Duration::from_millis(200)).await;
    };
    assert_eq!(options, expected, "the page's profile list");
    let file = find("#file").await;
    // Without keys, the table as Excel's "Unicode text" saves it: UTF-16 with its byte-order
    // mark, tabs between cells, decimal commas. With keys, the example file itself.
    let european = std::env::temp_dir().join(format!("tvi-european-{}.txt", std::process::id()));
    let csv = match api_key {
        None => {
            let utf16: Vec<u8> = [0xFF, 0xFE]
                .into_iter()
                .chain(
                    crate::csv_bodies::european(b'\t')
                        .encode_utf16()
                        .flat_map(u16::to_le_bytes),
                )
                .collect();
            std::fs::write(&european, utf16).unwrap();
            european.display().to_string()
        }
        Some(_) => format!("{}/examples/tvi-request.csv", env!("CARGO_MANIFEST_DIR")),
    };
    driver
        .call(
            post.clone(),
            &at(&format!("/element/{file}/value")),
            Some(json!({"text": csv})),
        )
        .await;
    let compute = find("#compute").await;
    driver
        .call(
            post.clone(),
            &at(&format!("/element/{compute}/click")),
            Some(json!({})),
        )
        .await;
    // The table fills once the answer has come: wait for it, then read the vehicle column.
    let started = Instant::now();
    let vehicles = loop {
        let script = json!({"script": "return [...document.querySelectorAll('#ranking tbody tr')].map(r => r.cells[1].textContent)", "args": []});
        let rows = driver
            .call(post.clone(), &at("/execute/sync"), Some(script))
            .await;
        let rows: Vec<String> = serde_json::from_value(rows).unwrap_or_default();
        if rows.len() == 6 || started.elapsed() > Duration::from_secs(20) {
            break rows;
        }
        tokio::time::sleep(Duration::from_millis(200)).await;
    };
    let _ = std::fs::remove_file(&european);
    // The README's ranking by TVI_1: T4 quietest, then T1 (the reference), T2, T5, T3, T6.
    assert_eq!(vehicles, ["T4", "T1", "T2", "T5", "T3", "T6"]);
    let figure = json!({"script": "return document.getElementById('figure').src", "args": []});
    let started = Instant::now();
    loop {
        let src = driver
            .call(post.clone(), &at("/execute/sync"), Some(figure.clone()))
            .await;
        if src.as_str().is_some_and(|s| s.starts_with("blob:")) {
            break;
        }
        assert!(
            started.elapsed() < Duration::from_secs(20),
            "no figure: {src}"
        );
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
    // The report, the table and the figure are offered for download: each link holds its
    // answer (fetched with the key typed in) and says its size.
    let downloads = json!({"script": "return ['report', 'csv', 'figure'].map(k => { const a = document.getElementById('download-' + k); \
        return [a.hidden, a.getAttribute('href') || '', a.getAttribute('download'), a.textContent]; })", "args": []});
    let started = Instant::now();
    let links = loop {
        let links = driver
            .call(post.clone(), &at("/execute/sync"), Some(downloads.clone()))
            .await;
        let ready = links.as_array().is_some_and(|l| {
            l.iter()
                .all(|a| a[1].as_str().is_some_and(|h| h.starts_with("blob:")))
        });
        if ready || started.elapsed() > Duration::from_secs(20) {
            break links;
        }
        tokio::time::sleep(Duration::from_millis(200)).await;
    };
    for (link, file) in
        links
            .as_array()
            .unwrap()
            .iter()
            .zip(["tvi-report.html", "tvi.csv", "tvi-figure.svg"])
    {
        assert_eq!(link[0], false, "{links}");
        assert!(link[1].as_str().unwrap().starts_with("blob:"), "{links}");
        assert_eq!(link[2], file, "{links}");
        assert!(link[3].as_str().unwrap().ends_with(" kB"), "{links}");
    }
    // Nothing went wrong in the page's script on the way.
    let errors = driver
        .call(
            post.clone(),
            &at("/execute/sync"),
            Some(json!({"script": "return window.__pageErrors", "args": []})),
        )
        .await;
    assert_eq!(errors, json!([]), "errors in the page's console");
    driver
        .call(
            reqwest::Method::DELETE,
            &format!("/session/{session}"),
            None,
        )
        .await;
}

#[tokio::test]
async fn the_page_and_its_assets_are_served_with_a_strict_policy() {
    let app = spawn_app().await;
    for (path, kind) in [
        ("/", "text/html"),
        ("/assets/page.js", "text/javascript"),
        ("/assets/page.css", "text/css"),
        // Browsers ask for it unasked: an icon, not a 404 in the log.
        ("/favicon.ico", "image/svg+xml"),
        ("/assets/favicon.svg", "image/svg+xml"),
    ] {
        let response = app.get(path).await;
        assert_eq!(response.status(), 200, "{path}");
        let headers = response.headers();
        assert!(
            headers["content-type"].to_str().unwrap().starts_with(kind),
            "{path}"
        );
        let policy = headers["content-security-policy"].to_str().unwrap();
        assert!(policy.contains("script-src 'self'"), "{path}: {policy}");
    }
    let page = app.get("/").await.text().await.unwrap();
    assert!(
        page.contains("href=\"docs\""),
        "the page links to the API documentation"
    );
}

/// A page open in a browser session, with what a test does to it.
struct BrowserPage {
    driver: Driver,
    session: String,
}

impl BrowserPage {
    /// A new session, with the error hook installed, on `url`.
    async fn open(url: String) -> Self {
        let driver = Driver::start().await;
        let session = driver.session().await;
        let page = BrowserPage { driver, session };
        page.command(
            "/goog/cdp/execute",
            json!({"cmd": "Page.addScriptToEvaluateOnNewDocument", "params": {"source": ERROR_HOOK}}),
        )
        .await;
        page.command("/url", json!({"url": url})).await;
        page
    }

    async fn command(&self, path: &str, body: Value) -> Value {
        self.driver
            .call(
                reqwest::Method::POST,
                &format!("/session/{}{path}", self.session),
                Some(body),
            )
            .await
    }

    /// What `script` returns (with `args`).
    async fn run(&self, script: &str, args: Value) -> Value {
        self.command("/execute/sync", json!({"script": script, "args": args}))
            .await
    }

    async fn click(&self, selector: &str) {
        let found = self
            .command(
                "/element",
                json!({"using": "css selector", "value": selector}),
            )
            .await;
        let element = found[ELEMENT].as_str().expect("the element exists");
        self.command(&format!("/element/{element}/click"), json!({}))
            .await;
    }

    /// Fails on anything that reached the console as an error.
    async fn assert_no_console_error(&self) {
        let errors = self.run("return window.__pageErrors", json!([])).await;
        assert_eq!(errors, json!([]), "errors in the page's console");
    }

    async fn close(self) {
        self.driver
            .call(
                reqwest::Method::DELETE,
                &format!("/session/{}", self.session),
                None,
            )
            .await;
    }
}

/// A computation with the track–ground model (a site of its own) runs as a job: the page shows
/// its progress while it runs, then the ranking.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_model_request_runs_as_a_job_and_the_page_shows_its_progress() {
    run_a_model_request_as_a_job(None).await;
}

/// The same with API keys on: the page's looks at the job carry the key typed in.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn with_api_keys_a_model_request_runs_as_a_job_and_the_page_shows_its_progress() {
    run_a_model_request_as_a_job(Some("job-key")).await;
}

async fn run_a_model_request_as_a_job(api_key: Option<&str>) {
    if !installed() {
        assert!(std::env::var_os("TVI_REQUIRE_BROWSER").is_none());
        eprintln!("SKIPPED: no browser here");
        return;
    }
    // One worker: the site's model takes a few seconds, longer than the page's wait of one.
    let app = spawn_app_with(ServeSettings {
        workers: Some(1),
        api_keys: api_key.map(String::from),
        ..ServeSettings::default()
    })
    .await;
    let page = BrowserPage::open(app.url("/")).await;
    if let Some(key) = api_key {
        page.run(
            "document.getElementById('key').value = arguments[0]",
            json!([key]),
        )
        .await;
    }
    let mut body: Value = serde_json::from_str(
        &std::fs::read_to_string(format!(
            "{}/examples/tvi-site.json",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap(),
    )
    .unwrap();
    // Three soft layers: a site whose model takes seconds on one worker (the example's own half-space
    // takes well under the page's one-second wait since the model's speed-ups).
    let layer = |s_wave_m_s: f64| {
        json!({"thickness_m": 2.0, "s_wave_m_s": s_wave_m_s, "p_wave_m_s": 2.0 * s_wave_m_s,
               "density_kg_m3": 1800, "damping_ratio": 0.03})
    };
    body["site"]["ground"] = json!({
        "layers": [layer(100.0), layer(150.0), layer(200.0)],
        "halfspace": {"s_wave_m_s": 300, "p_wave_m_s": 600, "density_kg_m3": 2000, "damping_ratio": 0.02}
    });
    page.run(
        "document.getElementById('body').value = arguments[0]",
        json!([body.to_string()]),
    )
    .await;
    page.click("#compute").await;
    let started = Instant::now();
    let mut progress_seen = Vec::new();
    let vehicles = loop {
        let seen = page
            .run(
                "const job = document.getElementById('job');\
                 return {job: job.hidden ? null : document.getElementById('job-status').textContent,\
                         rows: [...document.querySelectorAll('#ranking tbody tr')].map(r => r.cells[1].textContent)}",
                json!([]),
            )
            .await;
        if let Some(text) = seen["job"].as_str() {
            progress_seen.push(text.to_string());
        }
        let rows: Vec<String> = serde_json::from_value(seen["rows"].clone()).unwrap_or_default();
        if !rows.is_empty() {
            break rows;
        }
        assert!(
            started.elapsed() < Duration::from_secs(90),
            "no ranking; progress seen: {progress_seen:?}"
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    };
    assert_eq!(vehicles, ["T1", "T3"]);
    // The job's progress was on the page while it ran: frequencies computed of those planned.
    assert!(
        progress_seen.iter().any(|text| {
            let counts: Vec<u64> = text
                .split_whitespace()
                .filter_map(|word| word.parse().ok())
                .collect();
            text.starts_with("running") && counts.len() == 2 && counts[0] > 0
        }),
        "{progress_seen:?}"
    );
    // The job panel is gone once the answer is shown.
    let hidden = page
        .run("return document.getElementById('job').hidden", json!([]))
        .await;
    assert_eq!(hidden, true);
    // The site profile's weightings, which GET /profiles/{id} does not know, are drawn from the
    // same request (?figure=weightings): a picture the browser could decode, not a broken one.
    let started = Instant::now();
    let figure = loop {
        let figure = page
            .run(
                "const img = document.getElementById('profile-figure');\
                 return {src: img.getAttribute('src') || '', width: img.complete ? img.naturalWidth : 0}",
                json!([]),
            )
            .await;
        let shown = figure["src"]
            .as_str()
            .is_some_and(|s| s.starts_with("blob:"))
            && figure["width"].as_u64() > Some(0);
        if shown || started.elapsed() > Duration::from_secs(30) {
            break figure;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    };
    assert!(
        figure["src"]
            .as_str()
            .is_some_and(|s| s.starts_with("blob:")),
        "the weightings figure: {figure}"
    );
    assert!(figure["width"].as_u64() > Some(0), "{figure}");
    page.assert_no_console_error().await;
    page.close().await;
}

/// A problem on screen belongs to the request that got it: a body the page cannot even send (not
/// JSON) clears the last request's problem instead of leaving it beside the new error.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_new_attempt_clears_the_last_problem() {
    if !installed() {
        assert!(std::env::var_os("TVI_REQUIRE_BROWSER").is_none());
        eprintln!("SKIPPED: no browser here ({CHROMIUM} and {CHROMEDRIVER})");
        return;
    }
    let app = spawn_app().await;
    let driver = Driver::start().await;
    let session = driver.session().await;
    let at = |path: &str| format!("/session/{session}{path}");
    let post = reqwest::Method::POST;
    driver
        .call(
            post.clone(),
            &at("/url"),
            Some(json!({"url": app.url("/")})),
        )
        .await;
    let run = |script: String| {
        let (driver, path) = (&driver, at("/execute/sync"));
        async move {
            driver
                .call(
                    reqwest::Method::POST,
                    &path,
                    Some(json!({"script": script, "args": []})),
                )
                .await
        }
    };
    let submit = |body: &str| {
        format!(
            "document.getElementById('body').value = {}; document.getElementById('compute').click();",
            json!(body)
        )
    };
    let state = "return [document.getElementById('problem').hidden, \
                 document.getElementById('status').textContent]";
    // Waits until the page shows what `done` accepts, and returns it.
    let wait_for = |done: fn(&Value) -> bool| {
        let run = &run;
        async move {
            let started = Instant::now();
            loop {
                let shown = run(state.to_string()).await;
                if done(&shown) || started.elapsed() > Duration::from_secs(20) {
                    return shown;
                }
                tokio::time::sleep(Duration::from_millis(100)).await;
            }
        }
    };
    run(submit(r#"{"vehicles": []}"#)).await;
    let shown = wait_for(|s| s[0] == json!(false)).await;
    assert_eq!(shown[0], json!(false), "the 422 is shown: {shown}");
    run(submit("{")).await;
    let shown = wait_for(|s| {
        s[1].as_str()
            .is_some_and(|t| !t.is_empty() && t != "computing…")
    })
    .await;
    assert_eq!(
        shown[0],
        json!(true),
        "the old problem left the screen: {shown}"
    );
    driver
        .call(
            reqwest::Method::DELETE,
            &format!("/session/{session}"),
            None,
        )
        .await;
}

/// Vehicles measured at two sites whose grounds are identified from their TM_L, transposed to
/// the nominal site: the page shows the sites (identified, with their fit) and each vehicle's
/// ΔTVI as measured beside the transposed one, and says so in its summary.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_transposition_shows_its_sites_and_the_tvis_as_measured() {
    show_a_transposition(None).await;
}

/// The same with API keys on.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn with_api_keys_a_transposition_shows_its_sites() {
    show_a_transposition(Some("transposition-key")).await;
}

async fn show_a_transposition(api_key: Option<&str>) {
    if !installed() {
        assert!(std::env::var_os("TVI_REQUIRE_BROWSER").is_none());
        eprintln!("SKIPPED: no browser here");
        return;
    }
    let cross = crate::transposition::cross_site(&crate::helpers::patient_app().await).await;
    let app = spawn_app_with(ServeSettings {
        request_timeout_seconds: 600.0,
        api_keys: api_key.map(String::from),
        ..ServeSettings::default()
    })
    .await;
    let page = BrowserPage::open(app.url("/")).await;
    if let Some(key) = api_key {
        page.run(
            "document.getElementById('key').value = arguments[0]",
            json!([key]),
        )
        .await;
    }
    page.run(
        "document.getElementById('body').value = arguments[0]",
        json!([cross.body.to_string()]),
    )
    .await;
    page.click("#compute").await;
    let read = "const rows = (id) => [...document.querySelectorAll(`#${id} tbody tr`)]\
                  .map(r => [...r.cells].map(c => c.textContent));\
                return {hidden: document.getElementById('transposition').hidden,\
                        summary: document.getElementById('summary').textContent,\
                        status: document.getElementById('status').textContent,\
                        sites: rows('transposition-sites'), vehicles: rows('transposition-vehicles')}";
    let started = Instant::now();
    let shown = loop {
        let shown = page.run(read, json!([])).await;
        if shown["hidden"] == json!(false) {
            break shown;
        }
        assert!(
            started.elapsed() < Duration::from_secs(300),
            "no transposition shown: {shown}"
        );
        tokio::time::sleep(Duration::from_millis(200)).await;
    };
    assert!(
        shown["summary"]
            .as_str()
            .unwrap()
            .ends_with("transposed to nominal."),
        "{shown}"
    );
    let sites = shown["sites"].as_array().unwrap();
    // The two measurement sites, then the target.
    assert_eq!(sites.len(), 3, "{shown}");
    assert_eq!(sites[2][0], "nominal (target)", "{shown}");
    assert_eq!(sites[2][2], "given", "{shown}");
    for (row, id) in sites.iter().zip(["A", "B"]) {
        assert_eq!(row[0], id);
        assert!(row[1].as_str().unwrap().starts_with("c_s "), "{row}");
        assert!(
            row[2]
                .as_str()
                .unwrap()
                .starts_with("identified from its TM_L"),
            "{row}"
        );
        assert!(
            row[3].as_str().unwrap().parse::<f64>().unwrap() < 1.0,
            "{row}"
        );
    }
    let vehicles = shown["vehicles"].as_array().unwrap();
    let t3 = vehicles
        .iter()
        .find(|row| row[0] == "T3")
        .expect("T3's row");
    assert_eq!(t3[1], "A");
    let number = |text: &Value| {
        text.as_str()
            .unwrap()
            .replace('−', "-")
            .parse::<f64>()
            .unwrap()
    };
    // ΔTVI_2 as measured and transposed, as the answer has them to the digit shown.
    assert!((number(&t3[6]) - cross.before).abs() <= 0.051, "{t3}");
    assert!((number(&t3[7]) - cross.nominal_delta).abs() < 0.5, "{t3}");
    page.assert_no_console_error().await;
    page.close().await;
}
