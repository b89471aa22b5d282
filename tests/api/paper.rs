//! The paper's own numbers: this service's answers to `examples/paper-table-3.json`,
//! `-5` and `-6` with the default profile and presets, counted against Tables 4, 5 and 6 band by
//! band and difference by difference (docs/calc/paper_tables.py counts the same way). Each count is held at what
//! was measured when the presets were calibrated, so a change that loses agreement fails here.

use serde_json::{Value, json};
use tvi_service::startup::configuration::ServeSettings;

use crate::helpers::{example, spawn_app_sharing_models_with};

/// Paper Table 4: ΔTVI_1 and ΔTVI_2 of T2–T6 by TRAFFIC, MOTIV and the SILVARSTAR tool.
const TABLE4: [(&str, [f64; 3], [f64; 3]); 5] = [
    ("T2", [0.3, 0.2, 0.2], [2.0, 2.3, 2.4]),
    ("T3", [3.9, 3.9, 3.9], [1.9, 1.1, 2.0]),
    ("T4", [-3.2, -3.2, -2.4], [-1.5, -0.9, -2.2]),
    ("T5", [1.5, 1.8, 2.1], [2.2, 2.6, 2.2]),
    ("T6", [9.3, 10.3, 9.6], [1.9, 1.2, 1.7]),
];

/// Paper Table 5: per site, T1's TVI and T2−T1 … T6−T1, vibration then noise.
const TABLE5: [(&str, [f64; 6], [f64; 6]); 6] = [
    (
        "S1",
        [53.5, 0.2, 3.9, -2.4, 2.1, 9.6],
        [48.1, 2.4, 2.0, -2.4, 2.2, 1.7],
    ),
    (
        "S2",
        [54.8, 0.2, 4.5, -2.4, 2.1, 8.7],
        [47.4, 1.3, 1.2, -2.3, 2.2, 1.4],
    ),
    (
        "S3",
        [53.4, 0.3, 3.8, -2.3, 2.1, 9.7],
        [54.5, 2.8, 1.9, -2.4, 2.3, 2.0],
    ),
    (
        "S4",
        [53.2, 0.2, 3.5, -2.4, 2.0, 9.5],
        [49.9, 2.8, 2.0, -1.9, 2.3, 0.7],
    ),
    (
        "S5",
        [53.7, 0.2, 4.1, -2.5, 2.0, 9.6],
        [47.7, 2.0, 2.7, -2.4, 2.2, 2.0],
    ),
    (
        "S6",
        [53.7, 0.2, 3.7, -2.3, 2.0, 9.6],
        [48.8, 2.5, 1.9, -2.1, 2.2, 1.3],
    ),
];

/// Paper Table 6: per situation and distance, T1's level and T2−T1 … T6−T1, vibration then
/// noise, in the order of `examples/paper-table-6.json`.
const TABLE6: [(&str, u32, [f64; 6], [f64; 6]); 18] = [
    (
        "W1",
        8,
        [57.0, 0.2, 3.9, -2.5, 2.0, 9.3],
        [54.5, 2.6, 1.7, -2.5, 2.2, 1.5],
    ),
    (
        "W1",
        16,
        [53.5, 0.2, 3.9, -2.4, 2.1, 9.6],
        [48.1, 2.4, 2.0, -2.4, 2.2, 1.7],
    ),
    (
        "W1",
        32,
        [49.0, 0.1, 3.6, -2.5, 2.0, 10.8],
        [37.4, 1.7, 3.0, -2.3, 2.3, 2.1],
    ),
    (
        "W2",
        8,
        [56.8, 0.2, 3.8, -2.5, 2.0, 9.5],
        [56.4, 3.2, 1.2, -2.4, 2.3, 1.3],
    ),
    (
        "W2",
        16,
        [53.5, 0.2, 3.8, -2.5, 2.0, 9.6],
        [48.7, 2.7, 1.8, -2.4, 2.3, 1.6],
    ),
    (
        "W2",
        32,
        [49.0, 0.1, 3.6, -2.4, 2.0, 10.8],
        [38.1, 1.8, 2.7, -2.4, 2.2, 2.0],
    ),
    (
        "W3",
        8,
        [54.2, 0.1, 3.4, -2.5, 1.9, 11.7],
        [48.9, 2.9, 1.5, -2.4, 2.3, 1.4],
    ),
    (
        "W3",
        16,
        [51.8, 0.1, 3.5, -2.5, 1.9, 11.0],
        [43.4, 2.6, 2.0, -2.4, 2.3, 1.7],
    ),
    (
        "W3",
        32,
        [48.1, 0.1, 3.4, -2.5, 1.9, 11.6],
        [33.5, 1.5, 3.2, -2.3, 2.3, 2.2],
    ),
    (
        "W4",
        8,
        [64.5, 0.1, 2.8, -2.5, 1.8, 13.6],
        [54.7, 2.6, 1.7, -2.5, 2.2, 1.5],
    ),
    (
        "W4",
        16,
        [61.1, 0.1, 2.6, -2.4, 1.8, 14.1],
        [43.0, 1.6, 3.2, -2.3, 2.3, 2.2],
    ),
    (
        "W4",
        32,
        [57.4, 0.0, 1.9, -2.5, 1.6, 14.9],
        [29.1, 0.6, 4.1, -2.4, 2.2, 2.5],
    ),
    (
        "W5",
        8,
        [48.4, 0.6, 3.8, -2.4, 2.1, 6.8],
        [53.3, 3.0, 1.3, -2.4, 2.3, 1.4],
    ),
    (
        "W5",
        16,
        [45.4, 0.6, 3.9, -2.4, 2.1, 6.6],
        [49.3, 2.8, 1.4, -2.4, 2.3, 1.4],
    ),
    (
        "W5",
        32,
        [41.6, 0.4, 4.0, -2.4, 2.1, 6.8],
        [42.1, 2.4, 1.8, -2.4, 2.2, 1.6],
    ),
    (
        "W6",
        8,
        [62.3, 0.2, 3.9, -2.5, 2.0, 9.2],
        [60.5, 2.8, 1.5, -2.5, 2.2, 1.4],
    ),
    (
        "W6",
        16,
        [58.8, 0.2, 3.9, -2.5, 2.1, 9.4],
        [53.9, 2.6, 1.9, -2.4, 2.3, 1.7],
    ),
    (
        "W6",
        32,
        [54.2, 0.1, 3.6, -2.5, 2.0, 10.6],
        [42.9, 1.8, 2.9, -2.3, 2.3, 2.1],
    ),
];

/// The twelve situation differences most telling of the site trends: W1 at 8 and 32 m, W2–W5 at 16 m.
const KEY_SITUATIONS: [(&str, u32); 6] = [
    ("W1", 8),
    ("W1", 32),
    ("W2", 16),
    ("W3", 16),
    ("W4", 16),
    ("W5", 16),
];

async fn app() -> crate::helpers::TestApp {
    spawn_app_sharing_models_with(ServeSettings {
        request_timeout_seconds: 600.0,
        ..ServeSettings::default()
    })
    .await
}

async fn answer(app: &crate::helpers::TestApp, path: &str, body: &Value) -> Value {
    let response = app.post(path, body).await;
    assert_eq!(response.status(), 200);
    response.json().await.unwrap()
}

/// (vibration, noise) rows of T1's level and the five differences.
fn rows(vehicles: &Value, levels: [&str; 2], deltas: [&str; 2]) -> [[f64; 6]; 2] {
    let v = vehicles.as_array().unwrap();
    [0, 1].map(|q| {
        let mut row = [0.0; 6];
        row[0] = v[0][levels[q]].as_f64().unwrap();
        for i in 1..6 {
            row[i] = v[i][deltas[q]].as_f64().unwrap();
        }
        row
    })
}

#[tokio::test]
async fn table_4_every_delta_tvi_lies_within_the_three_models_spread_widened_by_1_db() {
    let app = app().await;
    let tvi = answer(&app, "/tvi", &example("paper-table-3")).await;
    assert_eq!(tvi["profile"], json!({"id": "nominal", "version": 4}));
    let vehicles = tvi["vehicles"].as_array().unwrap();
    let mut within = 0;
    for (case, vibration, noise) in TABLE4 {
        let v = vehicles.iter().find(|v| v["id"] == case).unwrap();
        for (paper, ours) in [
            (vibration, &v["delta_tvi"]["vibration_db"]),
            (noise, &v["delta_tvi"]["noise_db"]),
        ] {
            let ours = ours.as_f64().unwrap();
            let low = paper.iter().copied().fold(f64::INFINITY, f64::min) - 1.0;
            let high = paper.iter().copied().fold(f64::NEG_INFINITY, f64::max) + 1.0;
            within += usize::from((low..=high).contains(&ours));
        }
    }
    assert_eq!(within, 10, "of 10");
    // T1's TVI_1 − TVI_2 within 2 dB of the paper's 4.8–5.5 dB (the W_m curve: 8.4 dB with the
    // version-1 presets, 23.9 with W_m converted to velocity).
    let t1 = &vehicles[0]["tvi"];
    let difference = t1["vibration_db"].as_f64().unwrap() - t1["noise_dba"].as_f64().unwrap();
    assert!((2.8..=7.5).contains(&difference), "{difference}");
}

#[tokio::test]
async fn table_6_situation_and_train_differences_agree_with_the_paper() {
    let app = app().await;
    let levels = answer(&app, "/levels", &example("paper-table-6")).await;
    assert_eq!(levels["vibration_weighting"], "wm_curve");
    let mut ours = Vec::new();
    for situation in levels["situations"].as_array().unwrap() {
        for at in situation["distances"].as_array().unwrap() {
            ours.push(rows(
                &at["vehicles"],
                ["vibration_db", "noise_dba"],
                ["delta_vibration_db", "delta_noise_db"],
            ));
        }
    }
    assert_eq!(ours.len(), 18);
    let (mut key, mut situations, mut trains) = (0, 0, 0);
    for ((site, distance, vibration, noise), computed) in TABLE6.iter().zip(&ours) {
        for (q, paper) in [vibration, noise].into_iter().enumerate() {
            if (*site, *distance) != ("W1", 16) {
                let shift = computed[q][0] - ours[1][q][0];
                let paper_shift = paper[0] - [TABLE6[1].2, TABLE6[1].3][q][0];
                let hit = (shift - paper_shift).abs() <= 2.0;
                situations += usize::from(hit);
                key += usize::from(hit && KEY_SITUATIONS.contains(&(*site, *distance)));
            }
            trains += (1..6)
                .filter(|&i| (computed[q][i] - paper[i]).abs() <= 1.5)
                .count();
        }
    }
    // As calibrated (docs/validation.md, Table 6): 11 of 12 (W5's noise at 16 m is 2.1 dB off),
    // 30 of 34, 176 of 180; with W_m converted to velocity and the version-1 presets 19 of 34 and
    // 116.
    assert!(key >= 11, "{key} of 12");
    assert!(situations >= 30, "{situations} of 34");
    assert!(trains >= 176, "{trains} of 180");
}

#[tokio::test]
async fn table_5_delta_tvi_and_t1_s_site_differences_agree_with_the_paper() {
    let app = app().await;
    let study = answer(&app, "/studies/robustness", &example("paper-table-5")).await;
    // The echo names the versions the defaults stood for, so that a later default cannot
    // change what a stored answer means; a study's sites carry no W_m convention of their own.
    let t2 = &study["model_parameters"]["T2"];
    assert_eq!(t2["vehicle"]["preset"], "intercity@2");
    assert_eq!(t2["unevenness"]["wheel_roughness"], "high@2");
    assert_eq!(
        study["model_parameters"]["T6"]["vehicle"]["preset"],
        "freight@2"
    );
    let sites = study["sites"].as_array().unwrap();
    assert!(
        sites
            .iter()
            .all(|s| s["site"].get("vibration_weighting").is_none())
    );
    assert_eq!(sites.len(), 6);
    let ours: Vec<[[f64; 6]; 2]> = sites
        .iter()
        .map(|s| {
            rows(
                &s["vehicles"],
                ["vibration_db", "noise_dba"],
                ["delta_vibration_db", "delta_noise_db"],
            )
        })
        .collect();
    let (mut site_differences, mut deltas) = (0, 0);
    for ((site, vibration, noise), computed) in TABLE5.iter().zip(&ours) {
        for (q, paper) in [vibration, noise].into_iter().enumerate() {
            let s1 = [TABLE5[0].1, TABLE5[0].2][q][0];
            if *site != "S1" {
                let shift = computed[q][0] - ours[0][q][0];
                site_differences += usize::from((shift - (paper[0] - s1)).abs() <= 1.0);
            }
            deltas += (1..6)
                .filter(|&i| (computed[q][i] - paper[i]).abs() <= 1.0)
                .count();
        }
    }
    // As calibrated: 6 of 10 (every vibration difference; the noise differences are the force
    // density's response to the site) and 52 of 60; before the calibration, 3 and 35.
    assert!(site_differences >= 6, "{site_differences} of 10");
    assert!(deltas >= 52, "{deltas} of 60");
}

/// What a user of `nominal@3` and the version-1 presets got before `nominal@4` and the version-2
/// presets, to the 0.1 dB of docs/validation.md (T1's TVIs and the ΔTVI of T3 and T6 that the
/// calibration moved most).
#[tokio::test]
async fn nominal_3_with_version_1_presets_gives_what_it_gave() {
    let app = app().await;
    let mut body = example("paper-table-3");
    body["profile"] = json!("nominal@3");
    for vehicle in body["vehicles"].as_array_mut().unwrap() {
        let model = &mut vehicle["model"];
        let preset = model["vehicle"]["preset"].as_str().unwrap().to_string();
        model["vehicle"]["preset"] = json!(format!("{preset}@1"));
        if model["unevenness"]["wheel_roughness"] == "high" {
            model["unevenness"]["wheel_roughness"] = json!("high@1");
        }
    }
    let tvi = answer(&app, "/tvi", &body).await;
    let v = tvi["vehicles"].as_array().unwrap();
    let near = |value: &Value, expected: f64| (value.as_f64().unwrap() - expected).abs() <= 0.051;
    assert!(near(&v[0]["tvi"]["vibration_db"], 65.6), "{}", v[0]["tvi"]);
    assert!(near(&v[0]["tvi"]["noise_dba"], 41.8), "{}", v[0]["tvi"]);
    assert!(near(&v[1]["delta_tvi"]["noise_db"], 0.7));
    assert!(near(&v[2]["delta_tvi"]["vibration_db"], 0.6));
    assert!(near(&v[5]["delta_tvi"]["vibration_db"], -0.6));
}
