use serde_json::Value;

use crate::helpers::spawn_app;

fn committed() -> Value {
    serde_json::from_str(include_str!("../../openapi/openapi.json")).unwrap()
}

// When this fails, regenerate: cargo run -- openapi > openapi/openapi.json
#[test]
fn committed_document_matches_the_code() {
    let generated = tvi_service::api::openapi::document_json();
    // Not assert_eq!: the document is too long to be worth printing.
    assert!(
        generated == include_str!("../../openapi/openapi.json"),
        "openapi/openapi.json is stale: run `cargo run -- openapi > openapi/openapi.json`"
    );
}

#[tokio::test]
async fn served_document_is_the_committed_one() {
    let app = spawn_app().await;
    let served: Value = app.get("/openapi.json").await.json().await.unwrap();
    assert!(
        served == committed(),
        "GET /openapi.json differs from openapi/openapi.json"
    );
    assert!(served["openapi"].as_str().unwrap().starts_with("3.1"));
}

#[tokio::test]
async fn swagger_ui_is_served_offline() {
    let app = spawn_app().await;
    let response = app.get("/docs/").await;
    assert_eq!(response.status(), 200);
    assert!(response.text().await.unwrap().contains("swagger"));
    let response = app.get("/docs/swagger-ui.css").await;
    assert_eq!(response.status(), 200);
}

#[test]
fn protected_operations_declare_the_bearer_key_and_its_401_and_403() {
    let document = committed();
    let scheme = &document["components"]["securitySchemes"]["bearer"];
    assert_eq!(scheme["type"], "http");
    assert_eq!(scheme["scheme"], "bearer");
    let public = ["/healthz", "/readyz", "/problems", "/problems/{slug}"];
    let mut protected = 0;
    for (path, item) in document["paths"].as_object().unwrap() {
        for (method, operation) in item.as_object().unwrap() {
            let security = &operation["security"];
            if public.contains(&path.as_str()) {
                assert!(
                    security.is_null(),
                    "{method} {path} is open but declares a key"
                );
                continue;
            }
            protected += 1;
            assert_eq!(
                security[0]["bearer"],
                serde_json::json!([]),
                "{method} {path}"
            );
            for status in ["401", "403"] {
                assert!(
                    operation["responses"][status]["content"]["application/problem+json"]
                        .is_object(),
                    "{method} {path} lacks its {status}"
                );
            }
        }
    }
    assert!(protected >= 14, "{protected}");
}

#[tokio::test]
async fn the_problem_types_are_listed_and_unknown_ids_name_the_known_ones() {
    let app = crate::helpers::spawn_app().await;
    let types: Value = app.get("/problems").await.json().await.unwrap();
    let types = types.as_array().unwrap();
    assert!(types.iter().any(|t| t["type"] == "/problems/invalid-input"));
    for t in types {
        let path = t["type"].as_str().unwrap();
        let one: Value = app.get(path).await.json().await.unwrap();
        assert_eq!(&one, t);
    }
    let missing = crate::helpers::problem(app.get("/profiles/foo").await, 404).await;
    let detail = missing["detail"].as_str().unwrap();
    for id in ["nominal", "nominal@1", "nominal@2", "nominal@3"] {
        assert!(detail.contains(id), "{detail}");
    }
    let missing = crate::helpers::problem(app.get("/buildings/villa").await, 404).await;
    assert!(
        missing["detail"]
            .as_str()
            .unwrap()
            .contains("concrete-floors-fe-25")
    );
}

/// Every `$ref` under `value`, with where it is.
fn references(value: &Value, at: &str, found: &mut Vec<(String, String)>) {
    match value {
        Value::Object(members) => {
            for (name, member) in members {
                if let ("$ref", Value::String(target)) = (name.as_str(), member) {
                    found.push((at.to_string(), target.clone()));
                }
                references(member, &format!("{at}/{name}"), found);
            }
        }
        Value::Array(items) => {
            for (index, item) in items.iter().enumerate() {
                references(item, &format!("{at}/{index}"), found);
            }
        }
        _ => {}
    }
}

#[test]
fn every_reference_of_the_document_resolves() {
    // Some schemas are named by string (a job's answer, the exclusive fields' variants): a
    // renamed schema must not leave a dangling reference, which generators refuse.
    let document = committed();
    let mut found = Vec::new();
    references(&document, "", &mut found);
    assert!(found.len() > 400, "{} references", found.len());
    for (at, target) in found {
        let pointer = target.strip_prefix('#').expect("a local reference");
        assert!(
            document.pointer(pointer).is_some(),
            "{at}: {target} does not resolve"
        );
    }
}

#[test]
fn a_jobs_json_answer_is_typed_by_the_answers_of_the_operations_that_run_as_jobs() {
    // `GET /jobs/{id}/result` answers what the job's operation answers: its schema is one of
    // those operations' 200 JSON schemas, and every operation that takes `Prefer:
    // respond-async` (a 202 answer) is among them.
    let document = committed();
    let answer = &document["components"]["schemas"]["JobAnswer"]["oneOf"];
    let listed: Vec<&str> = answer
        .as_array()
        .unwrap()
        .iter()
        .map(|item| item["$ref"].as_str().unwrap())
        .collect();
    let mut job_operations = Vec::new();
    for (path, operations) in document["paths"].as_object().unwrap() {
        for (method, operation) in operations.as_object().unwrap() {
            if operation["responses"].get("202").is_none() {
                continue;
            }
            let schema = &operation["responses"]["200"]["content"]["application/json"]["schema"];
            let target = schema["$ref"].as_str().unwrap();
            // An answer of two shapes (`POST /tvi`: full or summary) is listed by its shapes.
            let component = document.pointer(target.strip_prefix('#').unwrap()).unwrap();
            let shapes: Vec<&str> = match component["oneOf"].as_array() {
                Some(items) => items.iter().map(|i| i["$ref"].as_str().unwrap()).collect(),
                None => vec![target],
            };
            for shape in shapes {
                assert!(
                    listed.contains(&shape),
                    "{method} {path}: {shape} is not in JobAnswer"
                );
                job_operations.push(shape);
            }
        }
    }
    job_operations.sort();
    let mut listed = listed;
    listed.sort();
    assert_eq!(
        job_operations, listed,
        "JobAnswer lists an operation that takes no jobs"
    );
    let result = &document["paths"]["/jobs/{id}/result"]["get"]["responses"];
    assert_eq!(
        result["200"]["content"]["application/json"]["schema"]["$ref"],
        "#/components/schemas/JobAnswer"
    );
    assert_eq!(
        result["422"]["content"]["application/problem+json"]["schema"]["$ref"],
        "#/components/schemas/Problem"
    );
}

#[test]
fn each_input_spectrum_shows_an_example_in_its_own_quantity() {
    // One example on the shared `Spectrum` schema showed a velocity level (re 5e-8 m/s) for
    // transfer mobilities too: each property holding one has its own, in the reference of its
    // quantity, and the shared schema none.
    let document = committed();
    let schemas = &document["components"]["schemas"];
    assert!(schemas["Spectrum"].get("example").is_none());
    for (schema, property, reference) in [
        ("MeasurementWithLineMobility", "velocity_level", "5e-8 m/s"),
        (
            "MeasurementWithLineMobility",
            "transfer_mobility",
            "1 (m/s)/(N/m^0.5)",
        ),
        ("ForceDensityVehicle", "force_density", "1 N/m^0.5"),
        ("Impact", "point_transfer_mobility", "1 (m/s)/N"),
        ("Weighting", "vibration", "5e-8 (m/s)/(N/m^0.5)"),
        ("Weighting", "noise", "2e-5 Pa/(N/m^0.5)"),
    ] {
        let example = &schemas[schema]["properties"][property]["example"];
        assert_eq!(example["reference"], reference, "{schema}.{property}");
        let levels = example["levels_db"].as_array().unwrap();
        assert_eq!(
            levels.len(),
            example["frequencies_hz"].as_array().unwrap().len()
        );
    }
    // Transfer mobilities are far below 0 dB re 1 (m/s)/(N/m^0.5); velocity levels above.
    let mobility = &schemas["MeasurementWithLineMobility"]["properties"]["transfer_mobility"];
    assert!(mobility["example"]["levels_db"][0].as_f64().unwrap() < -100.0);
}
