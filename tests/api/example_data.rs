//! The quick start's data are the model's: `examples/tvi-request.json` and
//! `examples/tvi-request.csv` hold the paper's six vehicles (T1–T6 of its Tables 4–6) as the
//! service's vehicle–track model gives them on the nominal site (the nominal profile's ballasted
//! track on a half-space of C_s 200 m/s, C_p 400 m/s): T1 and T2 as passages measured there
//! (the passage's velocity level re 5e-8 m/s and the site's TM_L at the same distance), T3–T6 as
//! force densities, every level to 0.1 dB as a measurement report gives it. A first user thus
//! meets the scale of real trains (TVI_1 of an intercity coach near 47 dB), and the data pass
//! the plausibility ranges. `UPDATE_EXAMPLES=1 cargo test --release example_data` rewrites both
//! files from the model.

use serde_json::{Map, Value, json};

use crate::helpers::{TestApp, spawn_app_sharing_models};

const JSON_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/tvi-request.json");
const CSV_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/tvi-request.csv");

/// How a vehicle of the example is given.
enum Given {
    /// Passages measured at these whole distances (m) of the nominal site, one passage id each.
    Passages(&'static [(f64, &'static str)]),
    ForceDensity,
}

struct ExampleVehicle {
    id: &'static str,
    label: &'static str,
    /// The model vehicle, as `POST /force-density/predict` and `POST /tvi` take it.
    model: fn() -> Value,
    given: Given,
}

/// The paper's six test cases (its Table 4), as `examples/paper-table-6.json` gives them.
const VEHICLES: [ExampleVehicle; 6] = [
    ExampleVehicle {
        id: "T1",
        label: "Intercity coach, 100 km/h (reference)",
        model: || json!({"vehicle": {"preset": "intercity"}, "speed_km_h": 100}),
        given: Given::Passages(&[
            (8.0, "2026-05-03T10:12Z 8 m"),
            (16.0, "2026-05-03T10:12Z 16 m"),
        ]),
    },
    ExampleVehicle {
        id: "T2",
        label: "Intercity coach, high wheel roughness",
        model: || {
            json!({"vehicle": {"preset": "intercity"}, "speed_km_h": 100,
                   "unevenness": {"wheel_roughness": "high"}})
        },
        given: Given::Passages(&[(16.0, "2026-05-03T11:47Z 16 m")]),
    },
    ExampleVehicle {
        id: "T3",
        label: "Intercity coach, wheelset mass 1800 kg",
        model: || {
            json!({"vehicle": {"preset": "intercity", "wheelset_mass_kg": 1800},
                   "speed_km_h": 100})
        },
        given: Given::ForceDensity,
    },
    ExampleVehicle {
        id: "T4",
        label: "Articulated intercity coach",
        model: || json!({"vehicle": {"preset": "intercity-articulated"}, "speed_km_h": 100}),
        given: Given::ForceDensity,
    },
    ExampleVehicle {
        id: "T5",
        label: "Intercity coach, 120 km/h",
        model: || json!({"vehicle": {"preset": "intercity"}, "speed_km_h": 120}),
        given: Given::ForceDensity,
    },
    ExampleVehicle {
        id: "T6",
        label: "Freight wagon, 100 km/h",
        model: || json!({"vehicle": {"preset": "freight"}, "speed_km_h": 100}),
        given: Given::ForceDensity,
    },
];

/// A level as a measurement report gives it: to 0.1 dB.
fn tenth_db(level: f64) -> f64 {
    (level * 10.0).round() / 10.0
}

/// `spectrum` with its levels to 0.1 dB and without its `reference` (the request's default).
fn rounded(spectrum: &Value, reference: &str) -> Value {
    assert_eq!(spectrum["reference"], reference, "{spectrum}");
    let levels: Vec<f64> = spectrum["levels_db"]
        .as_array()
        .unwrap()
        .iter()
        .map(|level| tenth_db(level.as_f64().unwrap()))
        .collect();
    // Band labels as a report writes them: 1, 1.25, … (the answers write 1.0).
    let frequencies: Vec<Value> = spectrum["frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            let f = f.as_f64().unwrap();
            if f.fract() == 0.0 {
                json!(f as i64)
            } else {
                json!(f)
            }
        })
        .collect();
    json!({"frequencies_hz": frequencies, "levels_db": levels})
}

/// The order the file gives the keys in (`serde_json::Map` sorts them): what a reader looks for
/// first.
const KEY_ORDER: [&str; 18] = [
    "vehicles",
    "id",
    "label",
    "measurements",
    "velocity_level",
    "transfer_mobility",
    "distance_m",
    "passage",
    "force_density",
    "frequencies_hz",
    "levels_db",
    "reference_vehicle",
    "profile",
    "band_policy",
    "mean",
    "thresholds_db",
    "vibration",
    "noise",
];

fn in_key_order(map: &Map<String, Value>) -> Vec<(&String, &Value)> {
    let mut entries: Vec<_> = map.iter().collect();
    let rank = |key: &str| {
        KEY_ORDER
            .iter()
            .position(|k| *k == key)
            .unwrap_or(KEY_ORDER.len())
    };
    entries.sort_by_key(|(key, _)| rank(key));
    entries
}

async fn posted(app: &TestApp, path: &str, body: &Value) -> Value {
    let response = app.post(path, body).await;
    assert_eq!(response.status(), 200, "{path} {body}");
    response.json().await.unwrap()
}

/// The example request, computed from the model.
async fn generated_request(app: &TestApp) -> Value {
    let mut vehicles = Vec::new();
    for vehicle in &VEHICLES {
        let mut entry = Map::new();
        entry.insert("id".into(), vehicle.id.into());
        entry.insert("label".into(), vehicle.label.into());
        match vehicle.given {
            Given::ForceDensity => {
                let answer = posted(app, "/force-density/predict", &(vehicle.model)()).await;
                let force_density = rounded(&answer["force_density"], "1 N/m^0.5");
                entry.insert("force_density".into(), force_density);
            }
            Given::Passages(passages) => {
                let mut measurements = Vec::new();
                for &(distance_m, passage) in passages {
                    measurements.push(passage_at(app, vehicle, distance_m, passage).await);
                }
                entry.insert("measurements".into(), measurements.into());
            }
        }
        vehicles.push(Value::Object(entry));
    }
    json!({
        "vehicles": vehicles,
        "reference_vehicle": "T1",
        "profile": "nominal",
        "band_policy": "strict",
        "mean": "arithmetic",
        "thresholds_db": {"vibration": 1.0, "noise": 1.5}
    })
}

/// One measured passage: the model's velocity level at `distance_m` of the nominal site, and the
/// site's TM_L there, as a hammer test would give it.
async fn passage_at(
    app: &TestApp,
    vehicle: &ExampleVehicle,
    distance_m: f64,
    passage: &str,
) -> Value {
    let mut request = (vehicle.model)();
    request["site"] = json!({"distance_m": distance_m});
    let answer = posted(app, "/force-density/predict", &request).await;
    let mobility = posted(
        app,
        "/transfer-mobility/predict",
        &json!({"distances_m": [distance_m]}),
    )
    .await;
    let line = &mobility["transfer_mobilities"][0];
    assert_eq!(line["distance_m"].as_f64(), Some(distance_m));
    json!({
        "velocity_level": rounded(&answer["velocity_level"], "5e-8 m/s"),
        "transfer_mobility": rounded(&line["line_transfer_mobility"], "1 (m/s)/(N/m^0.5)"),
        "distance_m": distance_m as i64,
        "passage": passage
    })
}

/// The request as the committed file lays it out: two-space indents, a spectrum's numbers on one
/// line.
fn layout(value: &Value, indent: usize, out: &mut String) {
    let pad = |n: usize| " ".repeat(n);
    match value {
        Value::Object(map) => {
            out.push_str("{\n");
            for (i, (key, item)) in in_key_order(map).into_iter().enumerate() {
                out.push_str(&format!(
                    "{}{}: ",
                    pad(indent + 2),
                    Value::from(key.as_str())
                ));
                layout(item, indent + 2, out);
                out.push_str(if i + 1 < map.len() { ",\n" } else { "\n" });
            }
            out.push_str(&format!("{}}}", pad(indent)));
        }
        Value::Array(items) if items.iter().all(|item| !item.is_object()) => {
            let cells: Vec<String> = items.iter().map(Value::to_string).collect();
            out.push_str(&format!("[{}]", cells.join(", ")));
        }
        Value::Array(items) => {
            out.push_str("[\n");
            for (i, item) in items.iter().enumerate() {
                out.push_str(&pad(indent + 2));
                layout(item, indent + 2, out);
                out.push_str(if i + 1 < items.len() { ",\n" } else { "\n" });
            }
            out.push_str(&format!("{}]", pad(indent)));
        }
        scalar => out.push_str(&scalar.to_string()),
    }
}

/// The same request as the CSV body of `POST /tvi`: one row per band and quantity, the label on
/// a vehicle's first row.
fn as_csv(request: &Value) -> String {
    let mut rows = vec!["vehicle_id,source,measurement,frequency_hz,level_db,label".to_string()];
    for vehicle in request["vehicles"].as_array().unwrap() {
        let mut label = format!("\"{}\"", vehicle["label"].as_str().unwrap());
        let mut push = |source: &str, measurement: &str, spectrum: &Value| {
            let frequencies = spectrum["frequencies_hz"].as_array().unwrap();
            let levels = spectrum["levels_db"].as_array().unwrap();
            for (frequency, level) in frequencies.iter().zip(levels) {
                rows.push(format!(
                    "{},{source},{measurement},{frequency},{level},{}",
                    vehicle["id"].as_str().unwrap(),
                    std::mem::take(&mut label)
                ));
            }
        };
        match vehicle["measurements"].as_array() {
            Some(measurements) => {
                for measurement in measurements {
                    let passage = measurement["passage"].as_str().unwrap();
                    push("velocity_level", passage, &measurement["velocity_level"]);
                    push(
                        "transfer_mobility",
                        passage,
                        &measurement["transfer_mobility"],
                    );
                }
            }
            None => push("force_density", "", &vehicle["force_density"]),
        }
    }
    rows.join("\n") + "\n"
}

#[tokio::test]
async fn the_quick_start_data_are_the_models_vehicles_on_the_nominal_site() {
    let app = spawn_app_sharing_models().await;
    let request = generated_request(&app).await;
    let mut json_text = String::new();
    layout(&request, 0, &mut json_text);
    json_text.push('\n');
    let csv_text = as_csv(&request);
    if std::env::var_os("UPDATE_EXAMPLES").is_some() {
        std::fs::write(JSON_PATH, &json_text).unwrap();
        std::fs::write(CSV_PATH, &csv_text).unwrap();
    }
    let committed: Value =
        serde_json::from_str(&std::fs::read_to_string(JSON_PATH).unwrap()).unwrap();
    assert!(
        committed == request,
        "examples/tvi-request.json is not the model's data; rerun with UPDATE_EXAMPLES=1 and \
         regenerate what is computed from it (openapi examples, the report example, the docs)"
    );
    assert_eq!(
        std::fs::read_to_string(CSV_PATH).unwrap(),
        csv_text,
        "examples/tvi-request.csv is not examples/tvi-request.json as CSV"
    );
}

/// The TVIs the example's data give are the model's for the same vehicles: the force density
/// derived from a passage (L_v − TM_L at one site and distance) is the one the model put in, so
/// the ranking a first user sees is on the scale of real trains. The data carry 0.1 dB of
/// rounding, so each TVI may differ from the model's by a little more than that.
#[tokio::test]
async fn the_example_ranks_as_the_model_vehicles_do() {
    let app = spawn_app_sharing_models().await;
    let committed: Value =
        serde_json::from_str(&std::fs::read_to_string(JSON_PATH).unwrap()).unwrap();
    let from_data = posted(&app, "/tvi", &committed).await;
    let mut models = committed.clone();
    for (vehicle, example) in models["vehicles"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .zip(&VEHICLES)
    {
        *vehicle = json!({"id": example.id, "model": (example.model)()});
    }
    let from_models = posted(&app, "/tvi", &models).await;
    let tvis = |answer: &Value| -> Vec<(String, f64, f64)> {
        answer["vehicles"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| {
                (
                    v["id"].as_str().unwrap().to_string(),
                    v["tvi"]["vibration_db"].as_f64().unwrap(),
                    v["tvi"]["noise_dba"].as_f64().unwrap(),
                )
            })
            .collect()
    };
    for ((id, data_1, data_2), (_, model_1, model_2)) in
        tvis(&from_data).into_iter().zip(tvis(&from_models))
    {
        assert!(
            (data_1 - model_1).abs() < 0.15,
            "{id} TVI_1 {data_1} vs the model's {model_1}"
        );
        assert!(
            (data_2 - model_2).abs() < 0.15,
            "{id} TVI_2 {data_2} vs the model's {model_2}"
        );
    }
    // The scale: an intercity coach at 100 km/h, about 47 dB on the nominal site (the paper's
    // Table 6 gives 51–54 dB(W_m)-level vibration for it at its sites).
    let t1 = &tvis(&from_data)[0];
    assert!((40.0..55.0).contains(&t1.1), "T1 TVI_1 {}", t1.1);
    assert_eq!(from_data["ranking"], from_models["ranking"]);
}
