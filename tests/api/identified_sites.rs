//! The paper's robustness study (Table 5) with sites S2–S6 given only by their TM_L at 8, 16 and
//! 32 m: each vehicle's force density "obtained" at the true site, the sites' grounds identified,
//! every force density transposed to S1, and the spread of each ΔTVI over the sites against the
//! same transposition with the sites' true parameters.

use serde_json::{Value, json};

use crate::helpers::{TestApp, example, patient_app};

const BANDS: [f64; 9] = [8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0];

async fn json_of(app: &TestApp, path: &str, body: &Value) -> Value {
    let response = app.post(path, body).await;
    let status = response.status();
    let answer: Value = response.json().await.unwrap();
    assert_eq!(status, 200, "{path}: {answer}");
    answer
}

fn spreads(study: &Value) -> Vec<(f64, f64)> {
    study["vehicles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| {
            (
                v["delta_vibration_spread_db"].as_f64().unwrap(),
                v["delta_noise_spread_db"].as_f64().unwrap(),
            )
        })
        .collect()
}

// The sites identified from their TM_L transpose as the true ones do: every vehicle's ΔTVI
// spread over the six sites, after the transposition to S1, within 0.3 dB of the spread with the
// sites' true parameters.
#[tokio::test]
async fn table_5_transposed_through_identified_sites_matches_the_true_sites() {
    let app = patient_app().await;
    let table = example("paper-table-5");
    let sites = table["sites"].as_array().unwrap().clone();
    let vehicles = table["vehicles"].as_array().unwrap().clone();
    let mut obtained = Vec::new();
    for vehicle in &vehicles {
        let mut by_site = serde_json::Map::new();
        for site in &sites {
            let mut body = vehicle["model"].clone();
            body["site"] = json!({"track": site.get("track").cloned().unwrap_or(json!({})), "ground": site.get("ground").cloned().unwrap_or(json!({}))});
            let answer = json_of(&app, "/force-density/predict", &body).await;
            by_site.insert(
                site["id"].as_str().unwrap().into(),
                answer["force_density"].clone(),
            );
        }
        obtained.push(json!({"id": vehicle["id"], "force_densities": by_site}));
    }
    let true_study = json!({
        "vehicles": obtained,
        "sites": sites,
        "transposition": {"reference_site": "S1", "model": vehicles[0]["model"]},
    });
    let with_true = json_of(&app, "/studies/robustness", &true_study).await;

    let mut identified_sites = Vec::new();
    for site in &sites {
        if site["id"] == "S1" {
            identified_sites.push(site.clone());
            continue;
        }
        let mut predict = json!({"distances_m": [8, 16, 32], "bands_hz": BANDS});
        for field in ["track", "ground"] {
            if let Some(value) = site.get(field) {
                predict[field] = value.clone();
            }
        }
        let tm = json_of(&app, "/transfer-mobility/predict", &predict).await;
        let mut given = json!({
            "id": site["id"],
            "ground": "identify",
            "line_transfer_mobilities": tm["transfer_mobilities"],
        });
        for field in ["track", "distance_m"] {
            if let Some(value) = site.get(field) {
                given[field] = value.clone();
            }
        }
        identified_sites.push(given);
    }
    let mut identified_study = true_study.clone();
    identified_study["sites"] = json!(identified_sites);
    let with_identified = json_of(&app, "/studies/robustness", &identified_study).await;

    let (as_obtained, true_spreads, identified_spreads) = (
        spreads(&with_true),
        spreads(&with_true["transposed"]),
        spreads(&with_identified["transposed"]),
    );
    let report: Vec<String> = (0..vehicles.len())
        .map(|i| {
            format!(
                "{}: as obtained {:.2}/{:.2}, true sites {:.2}/{:.2}, identified {:.2}/{:.2}",
                vehicles[i]["id"],
                as_obtained[i].0,
                as_obtained[i].1,
                true_spreads[i].0,
                true_spreads[i].1,
                identified_spreads[i].0,
                identified_spreads[i].1
            )
        })
        .collect();
    for (i, (truth, found)) in true_spreads.iter().zip(&identified_spreads).enumerate() {
        assert!(
            (truth.0 - found.0).abs() < 0.3 && (truth.1 - found.1).abs() < 0.3,
            "vehicle {i}: {report:#?}"
        );
    }
    for site in with_identified["sites"].as_array().unwrap() {
        if site["id"] != "S1" {
            assert!(
                site["identification"]["rms_misfit_db"].as_f64().unwrap() < 1.0,
                "{site}"
            );
        }
    }
}
