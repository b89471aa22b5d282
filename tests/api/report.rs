//! The printable reports: `POST /tvi` and `POST /levels` with `Accept: text/html` answer one
//! self-contained HTML document (nothing loaded from anywhere, user strings as text, print CSS,
//! the service version and the SHA-256 of the canonical request), which renders in headless
//! Chromium without a console error and prints to PDF. The two examples in `docs/` are the
//! service's own answers (`UPDATE_EXAMPLES=1 cargo test --release report` rewrites them).

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::{Value, json};
use tvi_service::startup::configuration::ServeSettings;

use crate::helpers::{TestApp, example, example_request, pointers, problem, spawn_app};
use crate::helpers::{spawn_app_sharing_models_with, vehicle};
use crate::page::{CHROMIUM, Driver, ERROR_HOOK, installed};

/// SHA-256 of `examples/tvi-request.json` in RFC 8785 form, computed outside the service with
/// Python: `hashlib.sha256(rfc8785.dumps(json.load(open(path, "rb")))).hexdigest()`.
const TVI_REQUEST_SHA256: &str = "a2369f67097a10be5f331236e4989d49b00988bfe12e594718609ebcc90ea5e7";

/// The README's ranking by TVI_1: T4 quietest, then T1 (the reference), T2, T5, T3, T6.
const RANKING: [&str; 6] = ["T4", "T1", "T2", "T5", "T3", "T6"];

const HOSTILE_ID: &str = "<script>alert(1)</script>";
const HOSTILE_LABEL: &str = "Tom & Jerry's \"<b>bold</b>\" <img src=x onerror=alert(2)>";

async fn report(app: &TestApp, path: &str, body: &Value) -> String {
    let response = app
        .client
        .post(app.url(path))
        .header("accept", "text/html")
        .json(body)
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), 200, "{path}");
    assert_eq!(
        response.headers()["content-type"],
        "text/html; charset=utf-8"
    );
    response.text().await.unwrap()
}

/// Values of the attributes `name` (`src`, `href`, …) anywhere in `html`, quoted or not.
fn attribute_values(html: &str, name: &str) -> Vec<String> {
    let lower = html.to_ascii_lowercase();
    let needle = format!("{name}=");
    let mut values = Vec::new();
    let mut from = 0;
    while let Some(at) = lower[from..].find(&needle).map(|i| from + i) {
        from = at + needle.len();
        let preceded_by_space = lower[..at].ends_with(|c: char| c.is_ascii_whitespace());
        if !preceded_by_space {
            continue;
        }
        let rest = &html[from..];
        let value = match rest.chars().next() {
            Some(quote @ ('"' | '\'')) => rest[1..].split(quote).next().unwrap_or(""),
            _ => rest
                .split(|c: char| c.is_whitespace() || c == '>')
                .next()
                .unwrap_or(""),
        };
        values.push(value.to_string());
    }
    values
}

/// Whether a URL reaches outside the document: a scheme (`https:`, `data:`, `file:`) or `//`.
fn is_external(url: &str) -> bool {
    let url = url.trim();
    let scheme = url.split_once(':').is_some_and(|(scheme, _)| {
        !scheme.is_empty()
            && scheme
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c))
    });
    scheme || url.starts_with("//")
}

fn assert_self_contained(html: &str) {
    for attribute in [
        "src",
        "href",
        "xlink:href",
        "action",
        "srcset",
        "poster",
        "data",
    ] {
        let external: Vec<String> = attribute_values(html, attribute)
            .into_iter()
            .filter(|value| is_external(value))
            .collect();
        assert!(
            external.is_empty(),
            "{attribute}= reaching out: {external:?}"
        );
    }
    let lower = html.to_ascii_lowercase();
    for element in [
        "<script", "<link", "<iframe", "<img", "<object", "<embed", "@import", "url(",
    ] {
        assert!(!lower.contains(element), "{element} in the report");
    }
}

#[test]
fn the_external_resource_check_finds_what_it_should() {
    assert!(is_external("https://example.org/a.css") && is_external("//cdn/x.js"));
    assert!(is_external("data:image/png;base64,AA") && !is_external("#ranking"));
    let page = r##"<a href="#x">x</a> <img  src='https://e/x.png'> <use xlink:href=//e/s.svg>"##;
    assert_eq!(attribute_values(page, "src"), ["https://e/x.png"]);
    assert_eq!(attribute_values(page, "href"), ["#x"]);
    assert_eq!(attribute_values(page, "xlink:href"), ["//e/s.svg"]);
}

#[tokio::test]
async fn a_tvi_report_is_one_printable_self_contained_document() {
    let app = spawn_app().await;
    let html = report(&app, "/tvi", &example_request()).await;
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert_self_contained(&html);
    // Print CSS: rows are not split across pages, the table heads repeat.
    assert!(html.contains("@media print"));
    assert!(html.contains("tr, dl, figure { break-inside: avoid"));
    for text in [
        // Inputs, profile, provenance, ranking, figure, warnings, reproduction.
        "Intercity coach, 100 km/h (reference)",
        "measured: 2 passage(s)",
        "<dt>Version</dt><dd>4</dd>",
        "E DIN 45672-3:2023-02 Table A.4",
        "<td>T6</td><td>Freight wagon, 100 km/h</td><td class=\"number\">56.8</td><td class=\"number\">+10.0</td><td>higher</td>",
        "L_F + W_F,1",
        "L_F + W_F,2",
        "Warnings and notes",
        concat!("tvi-service ", env!("CARGO_PKG_VERSION")),
        TVI_REQUEST_SHA256,
    ] {
        assert!(html.contains(text), "{text} missing from the report");
    }
    assert_eq!(html.matches("<svg").count(), 1, "one figure of two panels");
}

#[tokio::test]
async fn the_hash_is_the_requests_whatever_its_formatting() {
    let app = spawn_app().await;
    let request = example_request();
    // serde_json writes members sorted and without whitespace: not as the file has them.
    let compact = serde_json::to_string(&request).unwrap();
    assert_ne!(
        compact,
        include_str!("../../examples/tvi-request.json").trim()
    );
    let response = app
        .client
        .post(app.url("/tvi"))
        .header("accept", "text/html")
        .header("content-type", "application/json")
        .body(compact)
        .send()
        .await
        .unwrap();
    assert!(response.text().await.unwrap().contains(TVI_REQUEST_SHA256));
    let mut changed = request.clone();
    changed["vehicles"][1]["label"] = json!("Another label");
    let html = report(&app, "/tvi", &changed).await;
    assert!(!html.contains(TVI_REQUEST_SHA256));
    assert!(html.contains("Another label"));
}

fn with_a_hostile_vehicle() -> Value {
    let mut request = example_request();
    let mut hostile = vehicle(HOSTILE_ID, 60.0);
    hostile["label"] = json!(HOSTILE_LABEL);
    request["vehicles"].as_array_mut().unwrap().push(hostile);
    request
}

#[tokio::test]
async fn user_strings_are_text_never_markup() {
    let app = spawn_app().await;
    let html = report(&app, "/tvi", &with_a_hostile_vehicle()).await;
    assert_self_contained(&html);
    assert!(!html.contains("<script>") && !html.contains("<b>bold"));
    assert!(html.contains("&lt;script&gt;alert(1)&lt;/script&gt;"));
    assert!(html.contains(
        "Tom &amp; Jerry&#39;s &quot;&lt;b&gt;bold&lt;/b&gt;&quot; &lt;img src=x onerror=alert(2)&gt;"
    ));
}

#[tokio::test]
async fn a_csv_body_has_its_report_too() {
    let app = spawn_app().await;
    let csv = include_str!("../../examples/tvi-request.csv");
    let query = "reference_vehicle=T1&profile=nominal";
    let response = app
        .client
        .post(app.url(&format!("/tvi?{query}")))
        .header("content-type", "text/csv")
        .header("accept", "text/html")
        .body(csv)
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), 200);
    let html = response.text().await.unwrap();
    // The body as text and the query, in RFC 8785 form (members sorted, no whitespace).
    let canonical = serde_json::to_string(&json!({"csv": csv, "query": {
        "profile": "nominal", "reference_vehicle": "T1"}}))
    .unwrap();
    let sha256 = tvi_service::api::http::canonical_request::sha256_hex(canonical.as_bytes());
    assert!(html.contains(&sha256), "the CSV body's hash");
    assert!(html.contains("<td>T4</td><td>Articulated intercity coach</td>"));
    // Embedded: the canonical form itself, whose `csv` is the body sent.
    let embedded: Value = serde_json::from_str(&embedded_request(&html)).unwrap();
    assert_eq!(embedded["csv"], csv);
    assert_eq!(embedded["query"]["reference_vehicle"], "T1");
}

/// The request a report embeds, as text.
fn embedded_request(html: &str) -> String {
    let open = "<pre id=\"request\"><code>";
    let start = html.find(open).expect("an embedded request") + open.len();
    let end = start + html[start..].find("</code></pre>").unwrap();
    html[start..end]
        .replace("&quot;", "\"")
        .replace("&#39;", "'")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&")
}

#[tokio::test]
async fn a_report_of_a_bad_request_is_the_usual_problem() {
    let app = spawn_app().await;
    let response = app
        .client
        .post(app.url("/tvi"))
        .header("accept", "text/html")
        .json(&json!({"vehicles": []}))
        .send()
        .await
        .unwrap();
    assert_eq!(pointers(&problem(response, 422).await), ["/vehicles"]);
}

#[tokio::test]
async fn an_accept_a_route_cannot_serve_is_still_406() {
    let app = spawn_app().await;
    let body = json!({"vehicles": [vehicle("A", 60.0)], "situations": [
        {"id": "W1", "distances_m": [16]}]});
    for (path, accept) in [
        ("/levels", "text/csv"),
        ("/levels", "image/svg+xml"),
        ("/tvi", "application/xml"),
    ] {
        let response = app
            .client
            .post(app.url(path))
            .header("accept", accept)
            .json(&body)
            .send()
            .await
            .unwrap();
        problem(response, 406).await;
    }
    // A route without figures is asked for the first of its own formats.
    let response = app
        .client
        .post(app.url("/levels"))
        .header("accept", "image/svg+xml, text/html")
        .json(&body)
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), 200);
    assert!(
        response
            .text()
            .await
            .unwrap()
            .starts_with("<!DOCTYPE html>")
    );
}

/// One app for the levels reports, sharing its model cache: the soft soil is computed once.
async fn levels_app() -> TestApp {
    spawn_app_sharing_models_with(ServeSettings {
        request_timeout_seconds: 600.0,
        ..ServeSettings::default()
    })
    .await
}

#[tokio::test]
async fn a_levels_report_shows_each_situation_distance_and_vehicle() {
    let app = levels_app().await;
    let html = report(&app, "/levels", &example("levels-nominal-and-soft-soil")).await;
    assert_self_contained(&html);
    for text in [
        "<h2>Situation nominal site</h2>",
        "<h2>Situation soft soil</h2>",
        "<dt>Building</dt><dd>concrete-floors-fe-20</dd>",
        "E DIN 45672-3:2023-02 Table A.1",
        "<td class=\"number\">16</td><td>T6</td>",
        "DIN 4150-2:1999 Table 1",
        concat!("tvi-service ", env!("CARGO_PKG_VERSION")),
    ] {
        assert!(html.contains(text), "{text} missing from the report");
    }
    assert_eq!(html.matches("<svg").count(), 2, "one figure per situation");
    assert_eq!(html.matches("<tr><td class=\"number\">16</td>").count(), 4);
}

/// The date a committed example shows in place of the time it was computed: the examples are
/// the OpenAPI document's too, which must not change with the clock.
const EXAMPLE_COMPUTED_AT: &str = "2026-12-24T12:00:00Z";

/// `html` with the time of its computation (under the title and in the printed pages' header)
/// set to [`EXAMPLE_COMPUTED_AT`]; any other answer as it is.
pub(crate) fn with_example_date(html: &str) -> String {
    let Some(computed_at) = computed_at(html) else {
        return html.to_string();
    };
    let shown = |stamp: &str| stamp.replace('T', " ").replace('Z', " UTC");
    html.replace(&computed_at, EXAMPLE_COMPUTED_AT)
        .replace(&shown(&computed_at), &shown(EXAMPLE_COMPUTED_AT))
}

/// The RFC 3339 time of `<time datetime="…">` in a report.
fn computed_at(html: &str) -> Option<String> {
    let start = html.find("<time datetime=\"")? + "<time datetime=\"".len();
    let end = start + html[start..].find('"')?;
    Some(html[start..end].to_string())
}

fn assert_committed(path: &str, answered: &str) {
    let answered = with_example_date(answered);
    let full = format!("{}/{path}", env!("CARGO_MANIFEST_DIR"));
    if std::env::var_os("UPDATE_EXAMPLES").is_some() {
        std::fs::write(&full, &answered).unwrap();
    }
    let committed = std::fs::read_to_string(&full).unwrap_or_default();
    assert!(
        committed == answered,
        "{path} is not what the service answers; rerun with UPDATE_EXAMPLES=1, regenerate \
         openapi/openapi.json and commit both"
    );
}

/// The example request as a tender file sends it: with its project.
fn tender_request() -> Value {
    let mut request = example("tvi-request");
    request["project"] = json!({
        "name": "Regional rolling stock, lot 2",
        "reference": "2027/S 014-038217",
        "client": "Verkehrsverbund Beispiel",
        "prepared_by": "tvi-service example"
    });
    request
}

#[tokio::test]
async fn the_example_reports_are_the_services_answers() {
    let app = levels_app().await;
    let tvi = report(&app, "/tvi", &tender_request()).await;
    assert_committed("docs/report-example.html", &tvi);
    let levels = report(&app, "/levels", &example("levels-nominal-and-soft-soil")).await;
    assert_committed("docs/report-levels-example.html", &levels);
}

/// What a tender file rests on: when it was computed, the project it belongs to (under the title
/// and in the printed pages' header), the request itself (whose SHA-256 is the one printed, and
/// which posted again answers the same), each vehicle's L_F per band, and ΔTVI with the decimals
/// that decide its class.
#[tokio::test]
async fn a_report_for_a_tender_file_carries_what_the_file_needs() {
    let app = spawn_app().await;
    let before = std::time::SystemTime::now();
    let html = report(&app, "/tvi", &tender_request()).await;
    let after = std::time::SystemTime::now();
    let stamp = computed_at(&html).unwrap();
    let computed = humantime::parse_rfc3339(&stamp).unwrap();
    let to_second =
        |t: std::time::SystemTime| t.duration_since(std::time::UNIX_EPOCH).unwrap().as_secs();
    assert!(
        to_second(before) <= to_second(computed) && to_second(computed) <= to_second(after),
        "{stamp}"
    );
    for text in [
        "<dt>Project</dt><dd>Regional rolling stock, lot 2</dd>",
        "<dt>Reference</dt><dd>2027/S 014-038217</dd>",
        "<dt>Client</dt><dd>Verkehrsverbund Beispiel</dd>",
        "<dt>Prepared by</dt><dd>tvi-service example</dd>",
        "counter(page) \" of \" counter(pages)",
        "Regional rolling stock, lot 2\";",
    ] {
        assert!(html.contains(text), "{text} missing from the report");
    }

    // The request embedded: its text hashes to the printed SHA-256 and answers the same.
    let embedded = embedded_request(&html);
    let sha256 = tvi_service::api::http::canonical_request::sha256_hex(embedded.as_bytes());
    assert!(html.contains(&format!("<dd>{sha256}</dd>")), "{sha256}");
    let reposted: Value = app
        .client
        .post(app.url("/tvi"))
        .header("content-type", "application/json")
        .body(embedded)
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(reposted["ranking"]["vibration"], json!(RANKING));

    // L_F per band of each vehicle, as the JSON answer has them, to 0.1 dB.
    let answer: Value = app.post_tvi(&tender_request()).await.json().await.unwrap();
    let section = &html[html.find("<section id=\"force-densities\">").unwrap()..];
    let section = &section[..section.find("</section>").unwrap()];
    let t3 = &answer["vehicles"][2];
    assert_eq!(t3["id"], "T3");
    let at_63_hz = t3["force_density"]["frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .position(|f| f == 63.0)
        .unwrap();
    let level = t3["force_density"]["levels_db"][at_63_hz].as_f64().unwrap();
    let row = &section[section.find("<tr><td class=\"number\">63</td>").unwrap()..];
    let row = &row[..row.find("</tr>").unwrap()];
    assert!(row.contains(&format!("{:.1}", level)), "{row}");
    assert_eq!(
        section.matches("<tr><td class=\"number\">").count(),
        25,
        "one row per band"
    );

    // ΔTVI −1.492 dB: lower against ±1 dB, shown −1.5; comparable against ±1.5 dB, shown −1.49.
    let flat = |level: f64| {
        json!({"frequencies_hz": [8, 10, 12.5, 16, 20, 25, 31.5, 40, 50, 63],
                                   "levels_db": vec![level; 10]})
    };
    let near = json!({"band_policy": "common", "vehicles": [
        {"id": "R", "force_density": flat(60.0)},
        {"id": "N", "force_density": flat(60.0 - 1.492)}]});
    let html = report(&app, "/tvi", &near).await;
    assert!(
        html.contains("<td class=\"number\">\u{2212}1.5</td><td>lower</td>"),
        "vibration"
    );
    assert!(
        html.contains("<td class=\"number\">\u{2212}1.49</td><td>comparable</td>"),
        "noise"
    );
    assert!(html.contains("The class is decided on the unrounded ΔTVI"));

    // A project text on more than one line is refused where it was given.
    let mut bad = tender_request();
    bad["project"]["reference"] = json!("line one\nline two");
    let body = problem(app.post_tvi(&bad).await, 422).await;
    assert_eq!(pointers(&body), ["/project/reference"]);
}

/// A script run in the page (WebDriver's execute/sync), its value.
async fn run(driver: &Driver, session: &str, script: &str) -> Value {
    driver
        .call(
            reqwest::Method::POST,
            &format!("/session/{session}/execute/sync"),
            Some(json!({"script": script, "args": []})),
        )
        .await
}

/// Installs the error hook (and a record of any policy violation, that is of anything a page
/// tried to load) in the session, to run before every page it opens is parsed.
async fn install_error_hook(driver: &Driver, session: &str) {
    let hook = format!(
        "{ERROR_HOOK} document.addEventListener('securitypolicyviolation', \
         e => __pageErrors.push('blocked: ' + e.blockedURI));"
    );
    driver
        .call(
            reqwest::Method::POST,
            &format!("/session/{session}/goog/cdp/execute"),
            Some(
                json!({"cmd": "Page.addScriptToEvaluateOnNewDocument", "params": {"source": hook}}),
            ),
        )
        .await;
}

async fn open(driver: &Driver, session: &str, file: &std::path::Path) {
    let url = format!("file://{}", file.display());
    driver
        .call(
            reqwest::Method::POST,
            &format!("/session/{session}/url"),
            Some(json!({"url": url})),
        )
        .await;
}

fn skip_without_a_browser() -> bool {
    if installed() {
        return false;
    }
    assert!(
        std::env::var_os("TVI_REQUIRE_BROWSER").is_none(),
        "TVI_REQUIRE_BROWSER is set but no browser is installed"
    );
    eprintln!("SKIPPED: no browser here (apt-get install chromium chromium-driver)");
    true
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_report_renders_in_a_browser_and_prints_to_pdf() {
    if skip_without_a_browser() {
        return;
    }
    let app = spawn_app().await;
    let dir = std::env::temp_dir().join(format!("tvi-report-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let example_file = dir.join("report.html");
    std::fs::write(&example_file, report(&app, "/tvi", &tender_request()).await).unwrap();
    let hostile_file = dir.join("hostile.html");
    let hostile = report(&app, "/tvi", &with_a_hostile_vehicle()).await;
    std::fs::write(&hostile_file, hostile).unwrap();

    let driver = Driver::start().await;
    let session = driver.session().await;
    install_error_hook(&driver, &session).await;
    open(&driver, &session, &example_file).await;
    let rows = run(
        &driver,
        &session,
        "return [...document.querySelectorAll('#ranking tbody tr')].map(r => r.cells[1].textContent)",
    )
    .await;
    assert_eq!(rows, json!(RANKING), "the ranking a user sees");
    let figures = run(
        &driver,
        &session,
        "return document.querySelectorAll('figure svg').length",
    )
    .await;
    assert_eq!(figures, json!(1));
    // Nothing was fetched, nothing was blocked, nothing reached the console as an error.
    let fetched = run(
        &driver,
        &session,
        "return performance.getEntriesByType('resource').length",
    )
    .await;
    assert_eq!(fetched, json!(0), "resources fetched by the report");
    let errors = run(&driver, &session, "return window.__pageErrors").await;
    assert_eq!(errors, json!([]), "errors in the report's console");

    // A vehicle named as markup is shown as its name, and runs nothing.
    open(&driver, &session, &hostile_file).await;
    let ids = run(
        &driver,
        &session,
        "return [...document.querySelectorAll('#ranking tbody tr')].map(r => r.cells[1].textContent)",
    )
    .await;
    assert!(
        ids.as_array().unwrap().contains(&json!(HOSTILE_ID)),
        "{ids}"
    );
    let labels = run(
        &driver,
        &session,
        "return [...document.querySelectorAll('#ranking tbody tr')].map(r => r.cells[2].textContent)",
    )
    .await;
    assert!(
        labels.as_array().unwrap().contains(&json!(HOSTILE_LABEL)),
        "{labels}"
    );
    let scripts = run(&driver, &session, "return document.scripts.length").await;
    assert_eq!(scripts, json!(0));
    let errors = run(&driver, &session, "return window.__pageErrors").await;
    assert_eq!(errors, json!([]), "errors in the hostile report's console");
    driver
        .call(
            reqwest::Method::DELETE,
            &format!("/session/{session}"),
            None,
        )
        .await;

    let pdf = print_to_pdf(&example_file);
    assert!(pdf.starts_with(b"%PDF-"), "not a PDF");
    assert!(pdf.len() > 30_000, "a PDF of {} bytes only", pdf.len());
    // What a printed page shows: its running header with the project, its number of the whole.
    match pdf_text(&example_file.with_extension("pdf")) {
        Some(text) => {
            let pages = text.matches('\u{c}').count().max(1);
            assert!(pages >= 2, "{pages} pages");
            for page in 1..=pages {
                assert!(
                    text.contains(&format!("page {page} of {pages}")),
                    "page {page}: {text}"
                );
            }
            assert!(
                text.matches("Regional rolling stock, lot 2").count() >= pages,
                "the running header on every page: {text}"
            );
        }
        None => assert!(
            std::env::var_os("TVI_REQUIRE_BROWSER").is_none(),
            "TVI_REQUIRE_BROWSER is set but pdftotext (poppler-utils) is missing"
        ),
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The text of a PDF as `pdftotext` (poppler-utils) reads it, pages separated by form feeds;
/// none without it.
fn pdf_text(pdf: &std::path::Path) -> Option<String> {
    let output = Command::new("pdftotext").arg(pdf).arg("-").output().ok()?;
    output
        .status
        .success()
        .then(|| String::from_utf8_lossy(&output.stdout).into_owned())
}

/// `chromium --headless --print-to-pdf` of a file, the PDF's bytes.
fn print_to_pdf(file: &std::path::Path) -> Vec<u8> {
    let pdf = file.with_extension("pdf");
    let profile = file.with_extension("profile");
    let mut child = Command::new(CHROMIUM)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-dev-shm-usage",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-pdf-header-footer",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--print-to-pdf={}", pdf.display()))
        .arg(format!("file://{}", file.display()))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("chromium starts");
    let started = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if started.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            panic!("chromium did not print within 60 s");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    std::fs::read(&pdf).expect("chromium wrote the PDF")
}

// A report of many vehicles draws a figure of 25 at most (the reference, the quietest and the
// loudest by TVI_1) and says so; its ranking still lists every vehicle. A figure of 10,000
// vehicles' spectra made most of a 115 MB report.
#[tokio::test]
async fn a_report_of_many_vehicles_summarises_its_figure() {
    let app = spawn_app().await;
    let vehicles: Vec<Value> = (0..60)
        .map(|i| vehicle(&format!("V{i:02}"), 60.0 + f64::from(i) * 0.25))
        .collect();
    let body = json!({"vehicles": vehicles, "reference_vehicle": "V30"});
    let html = report(&app, "/tvi", &body).await;
    assert!(
        html.contains("25 of the 60 vehicles are drawn"),
        "no note of the summary"
    );
    let figure = &html[html.find("<svg").unwrap()..html.rfind("</svg>").unwrap()];
    // Drawn: the quietest, the loudest and the reference; not the 31st quietest.
    for drawn in ["V00", "V59", "V30"] {
        assert!(figure.contains(drawn), "{drawn} not drawn");
    }
    assert!(!figure.contains("V31"), "V31 drawn");
    for listed in ["V00", "V31", "V59"] {
        assert!(
            html.contains(&format!(">{listed}<")),
            "{listed} not in the ranking"
        );
    }
}
