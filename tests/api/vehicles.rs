//! `POST /force-density/predict`, `model` vehicles in `POST /tvi`, and `GET /vehicles/presets`.

use serde_json::{Value, json};

use crate::helpers::{
    assert_no_stray_nulls, example, pointers, problem, spawn_app, spawn_app_sharing_models,
};

fn levels(spectrum: &Value) -> Vec<f64> {
    spectrum["levels_db"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l.as_f64().unwrap())
        .collect()
}

async fn predict(body: &Value) -> Value {
    let app = spawn_app_sharing_models().await;
    let response = app.post("/force-density/predict", body).await;
    assert_eq!(response.status(), 200);
    response.json().await.unwrap()
}

#[tokio::test]
async fn the_intercity_example_gives_a_force_density_from_1_to_250_hz_made_of_its_axle_forces() {
    let answer = predict(&example("force-density-intercity")).await;
    assert_no_stray_nulls(&answer);
    let force_density = &answer["force_density"];
    assert_eq!(force_density["reference"], "1 N/m^0.5");
    assert_eq!(force_density["frequencies_hz"][0], 1.0);
    assert_eq!(force_density["frequencies_hz"][24], 250.0);
    let l_f = levels(force_density);
    assert_eq!(l_f.len(), 25);
    assert!(l_f.iter().all(|l| l.is_finite()));
    // L_F = 10·lg(Σ_j F_j²/L): the force density is the power sum of the four axles per 25 m.
    let axles = answer["axle_forces"].as_array().unwrap();
    assert_eq!(axles.len(), 4);
    let length = answer["parameters_used"]["vehicle"]["vehicle_length_m"]
        .as_f64()
        .unwrap();
    for (band, level) in l_f.iter().enumerate() {
        let power: f64 = axles
            .iter()
            .map(|a| 10f64.powf(levels(&a["force"])[band] / 10.0))
            .sum();
        assert!((10.0 * (power / length).log10() - level).abs() < 1e-9);
    }
    assert_eq!(
        answer["parameters_used"]["vehicle"]["preset"],
        "intercity@2"
    );
    assert_eq!(answer["parameters_used"]["vehicle"]["model"], "10-dof");
    assert_eq!(
        answer["parameters_used"]["unevenness"]["track"],
        "ballasted-normal"
    );
    assert_eq!(
        answer["parameters_used"]["site"]["track"]["type"],
        "ballasted"
    );
    assert_eq!(answer["model_version"], 3);
}

#[tokio::test]
async fn a_site_s_receptance_is_computed_once_and_then_served_from_the_cache() {
    let app = spawn_app().await;
    let body = json!({"vehicle": {"preset": "freight"}, "speed_km_h": 80,
        "site": {"track": {"type": "slab"}, "band_averaging": "centre"}});
    let first: Value = app
        .post("/force-density/predict", &body)
        .await
        .json()
        .await
        .unwrap();
    assert_eq!(first["track_receptance_cached"], false);
    let other = json!({"vehicle": {"preset": "intercity"}, "speed_km_h": 160,
        "site": {"track": {"type": "slab"}, "band_averaging": "centre"}});
    let second: Value = app
        .post("/force-density/predict", &other)
        .await
        .json()
        .await
        .unwrap();
    // Another vehicle and speed on the same site: the same receptance table.
    assert_eq!(second["track_receptance_cached"], true);
    assert_eq!(first["track_receptance"], second["track_receptance"]);
    assert_ne!(first["force_density"], second["force_density"]);
}

#[tokio::test]
async fn bad_vehicles_speeds_and_unevenness_are_refused_with_pointers() {
    let app = spawn_app().await;
    let cases = [
        (
            json!({"vehicle": {"preset": "tgv"}, "speed_km_h": 100}),
            "/vehicle/preset",
        ),
        (
            json!({"vehicle": {"model": "6-dof"}, "speed_km_h": 100}),
            "/vehicle/model",
        ),
        // A parameter of another kind of vehicle: an articulated wheelset model has no
        // secondary suspension and no bogie-centre distance.
        (
            json!({"vehicle": {"preset": "intercity-articulated", "secondary_stiffness_n_m": 1e6},
                "speed_km_h": 100}),
            "/vehicle/secondary_stiffness_n_m",
        ),
        (
            json!({"vehicle": {"preset": "intercity-articulated", "bogie_centre_distance_m": 19},
                "speed_km_h": 100}),
            "/vehicle/bogie_centre_distance_m",
        ),
        (
            json!({"vehicle": {"wheelset_mass_kg": -1500}, "speed_km_h": 100}),
            "/vehicle/wheelset_mass_kg",
        ),
        (
            json!({"vehicle": {"vehicle_length_m": 15}, "speed_km_h": 100}),
            "/vehicle/vehicle_length_m",
        ),
        (json!({"speed_km_h": 0}), "/speed_km_h"),
        (
            json!({"speed_km_h": 100, "unevenness": {"track": "smooth"}}),
            "/unevenness/track",
        ),
        (
            json!({"speed_km_h": 100, "unevenness": {"wheel_roughness": "rusty"}}),
            "/unevenness/wheel_roughness",
        ),
        (
            json!({"speed_km_h": 100, "unevenness": {"track": {"wavelengths_m": [1, 0.8, 0.5],
                "levels_db": [20, 18, 15]}}}),
            "/unevenness/track/wavelengths_m/2",
        ),
        (
            json!({"speed_km_h": 100, "site": {"track": {"type": "none"}}}),
            "/site/track",
        ),
        // Wheel roughness in millimetres taken for metres reaches none of the wavelengths read.
        (
            json!({"speed_km_h": 100, "unevenness": {"wheel_roughness": {
                "wavelengths_m": [400, 315, 250, 200], "levels_db": [17, 15, 13, 11]}}}),
            "/unevenness/wheel_roughness",
        ),
        // Bogies so close that their inner axles almost touch.
        (
            json!({"vehicle": {"model": "wheelset", "bogie_centre_distance_m": 2,
                "axle_spacing_m": 1.99, "vehicle_length_m": 5}, "speed_km_h": 100}),
            "/vehicle/bogie_centre_distance_m",
        ),
        (
            json!({"speed_km_h": 100, "site": {"building": {"room_radiation_db": 0.9,
                "floor_coupling": {"frequencies_hz": [10], "levels_db": [-3]}}}}),
            "/site/building",
        ),
    ];
    for (body, pointer) in cases {
        let problem = problem(app.post("/force-density/predict", &body).await, 422).await;
        assert!(
            pointers(&problem).iter().any(|p| p == pointer),
            "{body}: {problem}"
        );
    }
}

#[tokio::test]
async fn unevenness_short_of_the_wavelengths_the_speed_needs_names_each_missing_band() {
    // At 100 km/h the 1 Hz band needs wavelengths up to 31 m; German-low is stated for 0.5–80 m,
    // so 250 Hz (0.10–0.12 m) and the bands down to 80 Hz are not covered.
    let app = spawn_app().await;
    let body = json!({"speed_km_h": 100, "unevenness": {"track": "german-low"}});
    let problem = problem(app.post("/force-density/predict", &body).await, 422).await;
    let errors = problem["errors"].as_array().unwrap();
    assert!(errors.iter().all(|e| e["pointer"] == "/unevenness/track"));
    let details: Vec<&str> = errors
        .iter()
        .map(|e| e["detail"].as_str().unwrap())
        .collect();
    assert!(details.iter().any(|d| d.contains("250 Hz")), "{details:?}");
    assert!(!details.iter().any(|d| d.contains(" 10 Hz")), "{details:?}");
}

#[tokio::test]
async fn the_papers_six_cases_through_post_tvi_show_its_trends() {
    let app = spawn_app_sharing_models().await;
    let response = app.post_tvi(&example("paper-table-3")).await;
    assert_eq!(response.status(), 200);
    let answer: Value = response.json().await.unwrap();
    assert_no_stray_nulls(&answer);
    let delta = |id: &str, indicator: &str| {
        answer["vehicles"]
            .as_array()
            .unwrap()
            .iter()
            .find(|v| v["id"] == id)
            .unwrap()["delta_tvi"][indicator]
            .as_f64()
            .unwrap()
    };
    // Paper §4: more unevenness at the longer wavelengths a higher speed reads raises both
    // indicators; fewer axles per metre lower both; a rougher wheel and a heavier wheelset raise
    // the noise indicator, which weights the bands above 50 Hz.
    assert!(delta("T5", "vibration_db") > 1.0 && delta("T5", "noise_db") > 1.0);
    assert!(delta("T4", "vibration_db") < -1.0 && delta("T4", "noise_db") < -1.0);
    assert!(delta("T2", "noise_db") > 0.3);
    assert!(delta("T3", "vibration_db") > 0.3);
    let t3 = &answer["vehicles"][2];
    assert_eq!(
        t3["model_parameters"]["vehicle"]["wheelset_mass_kg"],
        1800.0
    );
    assert_eq!(t3["measurement_count"], 0);
}

#[tokio::test]
async fn a_model_vehicle_needs_a_profile_with_a_track_and_one_source_only() {
    let app = spawn_app_sharing_models().await;
    let model = json!({"vehicle": {"preset": "intercity"}, "speed_km_h": 100});
    let cases = [
        (
            json!({"profile": "nominal@1", "vehicles": [{"id": "A", "model": model}]}),
            "/vehicles/0/model",
        ),
        (
            json!({"vehicles": [{"id": "A", "model": model,
                "force_density": {"frequencies_hz": [10], "levels_db": [40]}}]}),
            "/vehicles/0",
        ),
        (
            json!({"vehicles": [{"id": "A", "model": {"speed_km_h": 100,
                "vehicle": {"primary_damping_n_s_m": -5}}}]}),
            "/vehicles/0/model/vehicle/primary_damping_n_s_m",
        ),
        (
            json!({"site": {"track": {"type": "none"}, "distance_m": 16},
                "vehicles": [{"id": "A", "model": model}]}),
            "/site/track",
        ),
    ];
    for (body, pointer) in cases {
        let problem = problem(app.post_tvi(&body).await, 422).await;
        assert!(
            pointers(&problem).iter().any(|p| p == pointer),
            "{body}: {problem}"
        );
    }
}

#[tokio::test]
async fn presets_list_every_parameter_with_its_unit_and_source() {
    let app = spawn_app().await;
    let presets: Value = app.get("/vehicles/presets").await.json().await.unwrap();
    let vehicles = presets["vehicles"].as_array().unwrap();
    let ids: Vec<&str> = vehicles
        .iter()
        .map(|v| v["selector"].as_str().unwrap())
        .collect();
    assert_eq!(
        ids,
        [
            "intercity@1",
            "intercity@2",
            "intercity-articulated@1",
            "intercity-articulated@2",
            "freight@1",
            "freight@2"
        ]
    );
    for vehicle in vehicles {
        let parameters = vehicle["parameters"].as_array().unwrap();
        assert!(parameters.len() >= 15, "{vehicle}");
        assert_eq!(vehicle["latest"], vehicle["version"] == 2);
        for p in parameters {
            assert!(!p["source"].as_str().unwrap().is_empty(), "{p}");
            assert!(!p["value"].is_null(), "{p}");
            // Version 1 is all published values; a calibrated value names its calibration.
            if vehicle["version"] == 1 {
                assert_eq!(p["basis"], "sourced", "{p}");
            }
            if p["basis"] == "calibrated" {
                assert!(
                    p["source"].as_str().unwrap().contains("calibrate_presets"),
                    "{p}"
                );
            }
        }
    }
    // What version 2 calibrates, and only that (the static loads follow the masses).
    let calibrated = |selector: &str| -> Vec<String> {
        let v = vehicles.iter().find(|v| v["selector"] == selector).unwrap();
        v["parameters"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|p| p["basis"] == "calibrated")
            .map(|p| p["name"].as_str().unwrap().to_string())
            .collect()
    };
    assert_eq!(calibrated("intercity@2"), ["wheelset_mass_kg"]);
    assert_eq!(calibrated("intercity-articulated@2"), ["wheelset_mass_kg"]);
    assert_eq!(
        calibrated("freight@2"),
        ["body_mass_kg", "secondary_stiffness_n_m"]
    );
    let latest: Value = app
        .get("/vehicles/presets/intercity")
        .await
        .json()
        .await
        .unwrap();
    assert_eq!(latest["selector"], "intercity@2");
    let first: Value = app
        .get("/vehicles/presets/intercity@1")
        .await
        .json()
        .await
        .unwrap();
    let wheelset = |v: &Value| {
        v["parameters"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["name"] == "wheelset_mass_kg")
            .unwrap()["value"]
            .clone()
    };
    assert_eq!(wheelset(&first), 1700.0);
    assert_eq!(wheelset(&latest), 1200.0);
    assert!(
        presets["track_unevenness"]
            .as_array()
            .unwrap()
            .iter()
            .any(|u| u["id"] == "ballasted-normal")
    );
    assert!(
        presets["wheel_roughness"]
            .as_array()
            .unwrap()
            .iter()
            .any(|u| u["id"] == "high")
            && presets["wheel_roughness"]
                .as_array()
                .unwrap()
                .iter()
                .any(|u| u["id"] == "high@1")
    );
    let one: Value = app
        .get("/vehicles/presets/freight")
        .await
        .json()
        .await
        .unwrap();
    assert_eq!(one["paper_case"], "T6");
    problem(app.get("/vehicles/presets/tgv").await, 404).await;
    problem(app.get("/vehicles/presets/intercity@9").await, 404).await;
}

#[tokio::test]
async fn the_readme_s_fourth_column_of_table_4_is_what_the_service_computes() {
    // docs/validation.md's Table 4 lists "**TVI / ΔTVI**" of this service for T1–T6, vibration
    // then noise.
    let table = crate::helpers::doc("docs/validation.md")
        .split("### This service as a fourth column of the paper's Table 4")
        .nth(1)
        .expect("docs/validation.md has the table");
    let app = spawn_app_sharing_models().await;
    let answer: Value = app
        .post_tvi(&example("paper-table-3"))
        .await
        .json()
        .await
        .unwrap();
    let rows: Vec<&str> = table
        .lines()
        .filter(|l| l.starts_with("| T"))
        .take(6)
        .collect();
    assert_eq!(rows.len(), 6);
    for (row, vehicle) in rows.iter().zip(answer["vehicles"].as_array().unwrap()) {
        let bold: Vec<&str> = row.split("**").skip(1).step_by(2).collect();
        assert_eq!(bold.len(), 2, "{row}");
        let parse = |cell: &str| -> (f64, Option<f64>) {
            let mut parts = cell.split(" / ");
            let tvi = parts.next().unwrap().parse().unwrap();
            let delta = parts.next().unwrap().replace('−', "-");
            (tvi, (delta != "–").then(|| delta.parse().unwrap()))
        };
        for (cell, (tvi, delta)) in bold
            .iter()
            .zip([("vibration_db", "vibration_db"), ("noise_dba", "noise_db")])
        {
            let (shown_tvi, shown_delta) = parse(cell);
            let computed = vehicle["tvi"][tvi].as_f64().unwrap();
            assert!(
                (shown_tvi - computed).abs() <= 0.051,
                "{row}: TVI {computed}"
            );
            if let Some(shown) = shown_delta {
                let computed = vehicle["delta_tvi"][delta].as_f64().unwrap();
                assert!((shown - computed).abs() <= 0.051, "{row}: ΔTVI {computed}");
            }
        }
    }
}

#[tokio::test]
async fn the_model_is_linear_in_the_unevenness_and_identical_looking_models_are_told_apart() {
    // Two custom spectra with the same wavelengths, B's 10 dB above A's: the forces scale with
    // the unevenness, so both indicators differ by exactly 10 dB.
    let wavelengths: Vec<f64> = (-13..=15).map(|i| 10f64.powf(i as f64 / 10.0)).collect();
    let levels = |offset: f64| -> Vec<f64> {
        wavelengths
            .iter()
            .map(|w| offset + 30.0 * w.log10() + 20.0)
            .collect()
    };
    let vehicle = |id: &str, offset: f64| {
        json!({"id": id, "model": {"speed_km_h": 100, "unevenness": {"track": {
            "wavelengths_m": wavelengths, "levels_db": levels(offset)}}}})
    };
    let app = spawn_app_sharing_models().await;
    let response = app
        .post_tvi(&json!({"vehicles": [vehicle("A", 0.0), vehicle("B", 10.0)]}))
        .await;
    assert_eq!(response.status(), 200);
    let answer: Value = response.json().await.unwrap();
    for indicator in ["vibration_db", "noise_db"] {
        let delta = answer["vehicles"][1]["delta_tvi"][indicator]
            .as_f64()
            .unwrap();
        assert!((delta - 10.0).abs() < 1e-9, "{indicator}: {delta}");
    }
}

#[tokio::test]
async fn a_predicted_passage_measured_through_its_site_gives_back_the_force_density() {
    // The existing definition L_F = L_v − TM_L (POST /tvi with a measurement) applied to the
    // predicted passage level and the site's TM_L at 16 m returns the predicted L_F.
    let body = example("force-density-soft-pads");
    let predicted = predict(&body).await;
    let app = spawn_app_sharing_models().await;
    let tm_l: Value = app
        .post(
            "/transfer-mobility/predict",
            &json!({"track": body["site"]["track"], "distances_m": [16]}),
        )
        .await
        .json()
        .await
        .unwrap();
    let measured: Value = app
        .post_tvi(&json!({"vehicles": [{"id": "T3", "measurements": [{
            "velocity_level": predicted["velocity_level"],
            "transfer_mobility": tm_l["transfer_mobilities"][0]["line_transfer_mobility"],
            "distance_m": 16}]}]}))
        .await
        .json()
        .await
        .unwrap();
    let back = levels(&measured["vehicles"][0]["force_density"]);
    let l_f = levels(&predicted["force_density"]);
    assert_eq!(predicted["velocity_level"]["reference"], "5e-8 m/s");
    assert_eq!(
        predicted["parameters_used"]["vehicle"]["wheelset_mass_kg"],
        1800.0
    );
    assert_eq!(back.len(), 25);
    for (a, b) in back.iter().zip(&l_f) {
        assert!((a - b).abs() < 1e-9, "{a} against {b}");
    }
}

#[tokio::test]
async fn the_static_axle_load_follows_the_masses_unless_given() {
    let app = spawn_app_sharing_models().await;
    let load = |answer: &Value| {
        answer["parameters_used"]["vehicle"]["static_axle_load_n"]
            .as_f64()
            .unwrap()
    };
    let post = |vehicle: Value| {
        let app = &app;
        async move {
            app.post(
                "/force-density/predict",
                &json!({"vehicle": vehicle, "speed_km_h": 100}),
            )
            .await
            .json::<Value>()
            .await
            .unwrap()
        }
    };
    let base = load(&post(json!({"preset": "intercity"})).await);
    // Version 2's wheelsets are 1200 kg: 1800 kg puts 600 kg more on each axle.
    let heavier = load(&post(json!({"preset": "intercity", "wheelset_mass_kg": 1800})).await);
    assert!(
        (heavier - base - 600.0 * 9.80665).abs() < 1e-6,
        "{base} → {heavier}"
    );
    let v1 = load(&post(json!({"preset": "intercity@1"})).await);
    assert!((v1 - base - 500.0 * 9.80665).abs() < 1e-6, "{base} → {v1}");
    let given = load(
        &post(json!({"preset": "intercity", "wheelset_mass_kg": 1800,
        "static_axle_load_n": 120000}))
        .await,
    );
    assert_eq!(given, 120000.0);
}
