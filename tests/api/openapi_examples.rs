//! The examples of the OpenAPI document: every operation shows one, each response example is the
//! service's own answer to the request example beside it (`openapi/examples/`, rewritten with
//! `UPDATE_EXAMPLES=1 cargo test --release openapi_examples`), and every JSON example is
//! accepted by the schema it illustrates.

use std::collections::BTreeSet;

use serde_json::{Value, json};
use tvi_service::startup::configuration::ServeSettings;

use crate::helpers::spawn_app_with;

/// One committed answer: what was asked, and the file that holds the answer.
struct AnswerExample {
    file: &'static str,
    method: &'static str,
    path: &'static str,
    /// A file of `examples/`, or an inline body.
    body: Body,
    accept: Option<&'static str>,
    status: u16,
}

enum Body {
    None,
    Example(&'static str),
    /// A CSV file of `examples/`.
    Csv(&'static str),
    Inline(&'static str),
}

const fn get(file: &'static str, path: &'static str) -> AnswerExample {
    AnswerExample {
        file,
        method: "GET",
        path,
        body: Body::None,
        accept: None,
        status: 200,
    }
}

const fn post(file: &'static str, path: &'static str, example: &'static str) -> AnswerExample {
    AnswerExample {
        file,
        method: "POST",
        path,
        body: Body::Example(example),
        accept: None,
        status: 200,
    }
}

const fn as_csv(example: AnswerExample) -> AnswerExample {
    AnswerExample {
        accept: Some("text/csv"),
        ..example
    }
}

/// A frequency that is no band and a duplicate id: two errors, each at its pointer.
const INVALID_TVI: &str = r#"{"vehicles": [
  {"id": "T1", "force_density": {"frequencies_hz": [1, 1.3], "levels_db": [50, 52]}},
  {"id": "T1", "force_density": {"frequencies_hz": [1, 1.25], "levels_db": [50, 52]}}]}"#;

const ANSWERS: &[AnswerExample] = &[
    // First, so that the metrics count this one request only.
    get("healthz.json", "/healthz"),
    get("metrics.txt", "/metrics"),
    post("tvi.json", "/tvi", "tvi-request.json"),
    post(
        "tvi-summary.json",
        "/tvi?detail=summary",
        "tvi-request.json",
    ),
    as_csv(post("tvi.csv", "/tvi", "tvi-request.json")),
    post(
        "line-impacts.json",
        "/transfer-mobility/line",
        "line-impacts.json",
    ),
    post(
        "line-regression.json",
        "/transfer-mobility/line",
        "line-regression.json",
    ),
    as_csv(post(
        "line-impacts.csv",
        "/transfer-mobility/line",
        "line-impacts.json",
    )),
    post(
        "predict-ballasted.json",
        "/transfer-mobility/predict",
        "predict-ballasted.json",
    ),
    post(
        "ground-identify.json",
        "/ground/identify",
        "ground-identify.json",
    ),
    post(
        "predict-layered.json",
        "/transfer-mobility/predict",
        "predict-layered.json",
    ),
    as_csv(post(
        "predict-layered.csv",
        "/transfer-mobility/predict",
        "predict-layered.json",
    )),
    post(
        "third-octave.json",
        "/spectra/third-octave",
        "third-octave-psd.json",
    ),
    as_csv(post(
        "third-octave.csv",
        "/spectra/third-octave",
        "third-octave-psd.json",
    )),
    post(
        "time-history.json",
        "/spectra/time-history",
        "time-history-passage.json",
    ),
    AnswerExample {
        file: "time-history.csv",
        method: "POST",
        path: "/spectra/time-history",
        body: Body::Csv("time-history.csv"),
        accept: Some("text/csv"),
        status: 200,
    },
    post(
        "force-density-intercity.json",
        "/force-density/predict",
        "force-density-intercity.json",
    ),
    post(
        "force-density-soft-pads.json",
        "/force-density/predict",
        "force-density-soft-pads.json",
    ),
    post(
        "robustness-table-5.json",
        "/studies/robustness",
        "paper-table-5.json",
    ),
    post(
        "levels.json",
        "/levels",
        "levels-nominal-and-soft-soil.json",
    ),
    get("buildings.json", "/buildings"),
    get("building-nominal.json", "/buildings/nominal"),
    get("profiles.json", "/profiles"),
    get("profile-nominal.json", "/profiles/nominal"),
    get("vehicle-presets.json", "/vehicles/presets"),
    get(
        "vehicle-preset-intercity.json",
        "/vehicles/presets/intercity",
    ),
    get("problems.json", "/problems"),
    get("problem-type.json", "/problems/invalid-input"),
    get("readyz.json", "/readyz"),
    AnswerExample {
        file: "problem.json",
        method: "POST",
        path: "/tvi",
        body: Body::Inline(INVALID_TVI),
        accept: None,
        status: 422,
    },
];

fn examples_dir() -> String {
    format!("{}/openapi/examples", env!("CARGO_MANIFEST_DIR"))
}

#[tokio::test]
async fn openapi_examples_are_the_services_answers() {
    // A model cache of its own: the answers say what was cached, and the first request of
    // each kind computes.
    let app = spawn_app_with(ServeSettings {
        request_timeout_seconds: 600.0,
        ..ServeSettings::default()
    })
    .await;
    let update = std::env::var_os("UPDATE_EXAMPLES").is_some();
    let mut stale = Vec::new();
    for example in ANSWERS {
        let mut request = match example.method {
            "GET" => app.client.get(app.url(example.path)),
            _ => app.client.post(app.url(example.path)),
        };
        request = match example.body {
            Body::None => request,
            Body::Example(name) => request
                .header("content-type", "application/json")
                .body(read(&format!(
                    "{}/examples/{name}",
                    env!("CARGO_MANIFEST_DIR")
                ))),
            Body::Csv(name) => request
                .header("content-type", "text/csv")
                .body(read(&format!(
                    "{}/examples/{name}",
                    env!("CARGO_MANIFEST_DIR")
                ))),
            Body::Inline(text) => request
                .header("content-type", "application/json")
                .body(text),
        };
        if let Some(accept) = example.accept {
            request = request.header("accept", accept);
        }
        let response = request.send().await.unwrap();
        assert_eq!(response.status(), example.status, "{}", example.file);
        let answered = canonical(example.file, &response.text().await.unwrap());
        let path = format!("{}/{}", examples_dir(), example.file);
        if !same_answer(example.file, &read(&path), &answered) {
            if update {
                std::fs::write(&path, &answered).unwrap();
            } else {
                stale.push(example.file);
            }
        }
    }
    assert!(
        stale.is_empty(),
        "openapi/examples/{stale:?} are not what the service answers: rerun with \
         UPDATE_EXAMPLES=1, regenerate openapi/openapi.json and commit both"
    );
}

/// No file in `openapi/examples/` is left unchecked.
#[test]
fn every_committed_answer_is_checked() {
    let committed: BTreeSet<String> = std::fs::read_dir(examples_dir())
        .unwrap()
        .map(|entry| entry.unwrap().file_name().into_string().unwrap())
        .collect();
    let checked: BTreeSet<String> = ANSWERS.iter().map(|a| a.file.to_owned()).collect();
    assert_eq!(committed, checked);
}

fn read(path: &str) -> String {
    std::fs::read_to_string(path).unwrap_or_default()
}

/// JSON pretty-printed (diffs stay readable); text as answered.
fn canonical(file: &str, answered: &str) -> String {
    if file.ends_with(".json") {
        let value: Value = serde_json::from_str(answered).unwrap();
        serde_json::to_string_pretty(&value).unwrap() + "\n"
    } else {
        answered.to_owned()
    }
}

/// The same answer up to the last bits of a number (another CPU's libm) and the time it took,
/// and for the metrics, the same metric families.
fn same_answer(file: &str, committed: &str, answered: &str) -> bool {
    if file.ends_with(".json") {
        match serde_json::from_str::<Value>(committed) {
            Ok(committed) => same_json(&committed, &serde_json::from_str(answered).unwrap()),
            Err(_) => false,
        }
    } else if file == "metrics.txt" {
        let families = |text: &str| -> BTreeSet<String> {
            text.lines()
                .filter(|line| line.starts_with("# TYPE"))
                .map(str::to_owned)
                .collect()
        };
        !committed.is_empty() && families(committed) == families(answered)
    } else {
        let committed: Vec<&str> = committed.lines().collect();
        let answered: Vec<&str> = answered.lines().collect();
        committed.len() == answered.len()
            && committed.iter().zip(&answered).all(|(c, a)| {
                let (c, a): (Vec<&str>, Vec<&str>) =
                    (c.split(',').collect(), a.split(',').collect());
                c.len() == a.len() && c.iter().zip(&a).all(|(c, a)| same_field(c, a))
            })
    }
}

fn same_number(committed: f64, answered: f64) -> bool {
    (committed - answered).abs() <= 1e-9 * committed.abs().max(1.0)
}

fn same_field(committed: &str, answered: &str) -> bool {
    match (committed.parse::<f64>(), answered.parse::<f64>()) {
        (Ok(c), Ok(a)) => same_number(c, a),
        _ => committed == answered,
    }
}

fn same_json(committed: &Value, answered: &Value) -> bool {
    match (committed, answered) {
        (Value::Number(c), Value::Number(a)) => {
            same_number(c.as_f64().unwrap(), a.as_f64().unwrap())
        }
        (Value::Array(c), Value::Array(a)) => {
            c.len() == a.len() && c.iter().zip(a).all(|(c, a)| same_json(c, a))
        }
        (Value::Object(c), Value::Object(a)) => {
            c.len() == a.len()
                && c.iter().all(|(key, c)| {
                    a.get(key).is_some_and(|a| {
                        // The time a computation took is the one field that varies by run.
                        (key == "computation_time_ms" && c.is_number() && a.is_number())
                            || same_json(c, a)
                    })
                })
        }
        (c, a) => c == a,
    }
}

fn document() -> Value {
    serde_json::from_str(include_str!("../../openapi/openapi.json")).unwrap()
}

/// The examples an OpenAPI media type or schema object carries, those under
/// `components/examples` followed (a long request example is kept there).
fn examples_of<'d>(document: &'d Value, object: &'d Value) -> Vec<&'d Value> {
    let mut found: Vec<&Value> = object.get("example").into_iter().collect();
    if let Some(named) = object.get("examples").and_then(Value::as_object) {
        for example in named.values() {
            let example = match example.get("$ref").and_then(Value::as_str) {
                Some(target) => document
                    .pointer(target.strip_prefix('#').unwrap())
                    .unwrap_or_else(|| panic!("{target} does not resolve")),
                None => example,
            };
            found.extend(example.get("value"));
        }
    }
    found
}

/// Errors of `instance` against `schema`, whose `$ref`s point into the document's components.
fn schema_errors(document: &Value, schema: &Value, instance: &Value) -> Vec<String> {
    let mut rooted = schema.clone();
    rooted
        .as_object_mut()
        .expect("a schema object")
        .insert("components".into(), document["components"].clone());
    let validator = jsonschema::draft202012::new(&rooted).expect("a valid JSON Schema");
    validator
        .iter_errors(instance)
        .map(|e| format!("{} at {}", e, e.instance_path()))
        .collect()
}

/// Every operation shows an example of each successful answer, and of each JSON request body.
#[test]
fn every_operation_shows_its_answers() {
    let document = document();
    let mut missing = Vec::new();
    for (path, item) in document["paths"].as_object().unwrap() {
        for (method, operation) in item.as_object().unwrap() {
            let success = operation["responses"]
                .as_object()
                .unwrap()
                .iter()
                .filter(|(status, _)| status.starts_with('2'));
            for (status, response) in success {
                for (media, content) in response["content"].as_object().into_iter().flatten() {
                    if examples_of(&document, content).is_empty() {
                        missing.push(format!("{method} {path} {status} {media}"));
                    }
                }
            }
            for (media, content) in operation["requestBody"]["content"]
                .as_object()
                .into_iter()
                .flatten()
            {
                if examples_of(&document, content).is_empty() {
                    missing.push(format!("{method} {path} request {media}"));
                }
            }
        }
    }
    assert!(missing.is_empty(), "no example: {missing:#?}");
}

/// Each JSON example, of a request, an answer or a schema, is valid against its schema: an
/// example that a client copies is one the service accepts, and the schemas describe what the
/// service really answers.
#[test]
fn every_json_example_is_valid_against_its_schema() {
    let document = document();
    let mut invalid = Vec::new();
    let mut checked = 0;
    for (path, item) in document["paths"].as_object().unwrap() {
        for (method, operation) in item.as_object().unwrap() {
            let responses = operation["responses"].as_object().unwrap().iter();
            let request = operation.get("requestBody").map(|body| ("request", body));
            let bodies = responses
                .map(|(status, r)| (status.as_str(), r))
                .chain(request);
            for (what, body) in bodies {
                for (media, content) in body["content"].as_object().into_iter().flatten() {
                    if !media.contains("json") {
                        continue;
                    }
                    for example in examples_of(&document, content) {
                        checked += 1;
                        for error in schema_errors(&document, &content["schema"], example) {
                            invalid.push(format!("{method} {path} {what}: {error}"));
                        }
                    }
                }
            }
        }
    }
    for (name, schema) in document["components"]["schemas"].as_object().unwrap() {
        for example in examples_of(&document, schema) {
            checked += 1;
            for error in schema_errors(&document, schema, example) {
                invalid.push(format!("schema {name}: {error}"));
            }
        }
    }
    assert!(checked > 40, "only {checked} examples");
    assert!(invalid.is_empty(), "{invalid:#?}");
}

/// The validator itself: a vehicle with two sources, or none, is refused by the schema.
#[test]
fn the_schema_refuses_a_vehicle_with_two_sources_or_none() {
    let document = document();
    let vehicle = json!({"$ref": "#/components/schemas/Vehicle"});
    let spectrum = json!({"frequencies_hz": [1.0], "levels_db": [50.0]});
    let measured = json!({"velocity_level": spectrum, "transfer_mobility": spectrum});
    let accepted = |instance: Value| schema_errors(&document, &vehicle, &instance).is_empty();
    assert!(accepted(json!({"id": "A", "force_density": spectrum})));
    assert!(accepted(json!({"id": "A", "measurements": [measured]})));
    assert!(!accepted(json!({"id": "A"})));
    assert!(!accepted(
        json!({"id": "A", "force_density": spectrum, "measurements": [measured]})
    ));
    assert!(!accepted(json!({"id": "A", "force_density": null})));
    let both = json!({"velocity_level": spectrum, "transfer_mobility": spectrum,
                      "point_transfer_mobilities": {"impacts": []}});
    assert!(!accepted(json!({"id": "A", "measurements": [both]})));
}
