//! `POST /studies/robustness`: the paper's Table 5 with the vehicle model.

use serde_json::{Value, json};

use tvi_service::startup::configuration::ServeSettings;

use crate::helpers::{
    assert_bold_cells, doc, doc_rows, example, pointers, problem, spawn_app,
    spawn_app_sharing_models, spawn_app_sharing_models_with,
};

fn site<'a>(answer: &'a Value, id: &str) -> &'a Value {
    answer["sites"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["id"] == id)
        .unwrap()
}

#[tokio::test]
async fn the_papers_sites_move_the_vibration_differences_by_less_than_a_decibel() {
    // Four new sites' receptance tables while other tests run: more than the default 30 s may pass.
    let app = spawn_app_sharing_models_with(ServeSettings {
        request_timeout_seconds: 600.0,
        ..ServeSettings::default()
    })
    .await;
    let response = app
        .post("/studies/robustness", &example("paper-table-5"))
        .await;
    let status = response.status();
    let answer: Value = response.json().await.unwrap();
    assert_eq!(status, 200, "{answer}");
    assert_eq!(answer["profile"], "nominal@4");
    // At the nominal site the study is POST /tvi with the same model vehicles.
    let tvi: Value = app
        .post_tvi(&example("paper-table-3"))
        .await
        .json()
        .await
        .unwrap();
    let s1 = site(&answer, "S1");
    for (a, b) in s1["vehicles"]
        .as_array()
        .unwrap()
        .iter()
        .zip(tvi["vehicles"].as_array().unwrap())
    {
        assert_eq!(a["vibration_db"], b["tvi"]["vibration_db"]);
        assert_eq!(a["delta_noise_db"], b["delta_tvi"]["noise_db"]);
    }
    // The force density comes from the axle forces, not from a receiver: 12 m is 16 m.
    assert_eq!(site(&answer, "S6")["vehicles"], s1["vehicles"]);
    // Each spread is max − min of the vehicle's ΔTVI over the sites; the paper finds the
    // vibration ones within 1 dB (§6; Table 5: T2–T6 0.1, 1.0, 0.2, 0.1, 1.0 dB), and this model
    // each within 0.5 dB of the paper's (T6's 1.1 dB the largest, as in the paper).
    let paper_spreads = [0.0, 0.1, 1.0, 0.2, 0.1, 1.0];
    let sites = answer["sites"].as_array().unwrap();
    for (i, spread) in answer["vehicles"].as_array().unwrap().iter().enumerate() {
        let deltas: Vec<f64> = sites
            .iter()
            .map(|s| s["vehicles"][i]["delta_vibration_db"].as_f64().unwrap())
            .collect();
        let expected = deltas.iter().cloned().fold(f64::MIN, f64::max)
            - deltas.iter().cloned().fold(f64::MAX, f64::min);
        let got = spread["delta_vibration_spread_db"].as_f64().unwrap();
        assert!((got - expected).abs() < 1e-12);
        assert!((got - paper_spreads[i]).abs() < 0.5, "{spread}");
    }
    // The site changes the TVIs themselves: soft pads lower the noise indicator of every vehicle.
    let s2 = site(&answer, "S2");
    for (a, b) in s2["vehicles"]
        .as_array()
        .unwrap()
        .iter()
        .zip(s1["vehicles"].as_array().unwrap())
    {
        assert!(a["noise_dba"].as_f64().unwrap() < b["noise_dba"].as_f64().unwrap());
    }
}

#[tokio::test]
async fn a_bad_study_is_refused_with_pointers() {
    let app = spawn_app().await;
    let model = json!({"vehicle": {"preset": "intercity"}, "speed_km_h": 100});
    let two = json!([{"id": "A", "model": model}, {"id": "B", "model": model}]);
    let cases = [
        (
            json!({"vehicles": [{"id": "A", "model": model}], "sites": [{"id": "S1"}]}),
            "/vehicles",
        ),
        (json!({"vehicles": two, "sites": []}), "/sites"),
        (
            json!({"vehicles": two, "sites": [{"id": "S1"}, {"id": "S1"}]}),
            "/sites/1/id",
        ),
        (
            json!({"vehicles": two, "sites": [{"id": "S1", "track": {"type": "none"}}]}),
            "/sites/0/track",
        ),
        (
            json!({"vehicles": two, "sites": [{"id": "S1", "distance_m": 500}]}),
            "/sites/0/distance_m",
        ),
        (
            json!({"vehicles": two, "sites": [{"id": "S1"}], "profile": "nominal@9"}),
            "/profile",
        ),
        (
            json!({"vehicles": [{"id": "A", "model": model},
                {"id": "B", "model": {"vehicle": {"preset": "tgv"}, "speed_km_h": 100}}],
                "sites": [{"id": "S1"}]}),
            "/vehicles/1/model/vehicle/preset",
        ),
        (
            json!({"vehicles": two, "sites": [{"id": "S1"}], "reference_vehicle": "C"}),
            "/reference_vehicle",
        ),
    ];
    for (body, pointer) in cases {
        let problem = problem(app.post("/studies/robustness", &body).await, 422).await;
        assert!(
            pointers(&problem).iter().any(|p| p == pointer),
            "{body}: {problem}"
        );
    }
}

#[tokio::test]
async fn the_readme_s_table_5_is_what_the_study_computes() {
    // docs/validation.md's Table 5 lists this service's T1 TVI and ΔTVI per site in bold,
    // vibration table first, then noise.
    let rows = doc_rows(
        "docs/validation.md",
        "### The paper's robustness study (Table 5)",
        "| S",
    );
    let app = spawn_app_sharing_models_with(ServeSettings {
        request_timeout_seconds: 600.0,
        ..ServeSettings::default()
    })
    .await;
    let answer: Value = app
        .post("/studies/robustness", &example("paper-table-5"))
        .await
        .json()
        .await
        .unwrap();
    assert_eq!(rows.len(), 12);
    assert_bold_cells(&rows, |n| {
        let (tvi, delta) = if n < 6 {
            ("vibration_db", "delta_vibration_db")
        } else {
            ("noise_dba", "delta_noise_db")
        };
        let site = &answer["sites"][n % 6];
        std::iter::once(site["vehicles"][0][tvi].as_f64().unwrap())
            .chain((1..6).map(|i| site["vehicles"][i][delta].as_f64().unwrap()))
            .collect()
    });
}

#[tokio::test]
async fn obtained_force_densities_transposed_with_their_own_model_are_the_reference_sites() {
    // A's force densities "obtained" at S1 and S2 are the intercity's predictions there; the
    // transposition model is the intercity too, so A transposed to S1 is A at S1 at both sites.
    let app = spawn_app_sharing_models().await;
    let slab = json!({"type": "slab", "fastener_stiffness_n_m": 120e6});
    let mut obtained = serde_json::Map::new();
    for (id, site) in [("S1", json!({})), ("S2", json!({"track": slab}))] {
        let answer: Value = app
            .post(
                "/force-density/predict",
                &json!({"speed_km_h": 100, "site": site}),
            )
            .await
            .json()
            .await
            .unwrap();
        obtained.insert(id.into(), answer["force_density"].clone());
    }
    let body = json!({
        "vehicles": [
            {"id": "A", "force_densities": obtained},
            {"id": "B", "model": {"vehicle": {"preset": "freight"}, "speed_km_h": 100}}
        ],
        "sites": [{"id": "S1"}, {"id": "S2", "track": slab}],
        "transposition": {"reference_site": "S1"}
    });
    let response = app.post("/studies/robustness", &body).await;
    let status = response.status();
    let answer: Value = response.json().await.unwrap();
    assert_eq!(status, 200, "{answer}");
    let before = &answer["sites"];
    let after = &answer["transposed"]["sites"];
    assert_eq!(answer["transposed"]["reference_site"], "S1");
    // Untransposed, the slab track changes A's TVIs; transposed, they are S1's.
    let tvi = |s: &Value, j: usize| s[j]["vehicles"][0]["noise_dba"].as_f64().unwrap();
    assert!((tvi(before, 0) - tvi(before, 1)).abs() > 1.0);
    assert!((tvi(after, 0) - tvi(after, 1)).abs() < 1e-9);
    assert_eq!(
        answer["transposed"]["model_parameters"]["vehicle"]["preset"],
        "intercity@2"
    );
    assert!(answer["model_parameters"]["B"].is_object());
    assert!(answer["model_parameters"].get("A").is_none());
    // A force density for a site the study does not have, or none for one it has.
    let mut bad = body.clone();
    bad["vehicles"][0]["force_densities"]["S9"] = obtained["S1"].clone();
    let problem = problem(app.post("/studies/robustness", &bad).await, 422).await;
    assert!(
        pointers(&problem)
            .iter()
            .any(|p| p == "/vehicles/0/force_densities/S9")
    );
    let mut bad = body.clone();
    bad["transposition"]["reference_site"] = json!("S7");
    let problem = crate::helpers::problem(app.post("/studies/robustness", &bad).await, 422).await;
    assert!(
        pointers(&problem)
            .iter()
            .any(|p| p == "/transposition/reference_site")
    );
}

#[tokio::test]
async fn the_readme_s_transposition_table_is_what_the_study_computes() {
    // "| as obtained | a / b | …" and "| transposed with T1's model | …": ΔTVI_1 / ΔTVI_2
    // spreads of T2–T6 before and after transposing the paper's study to S1.
    let validation = doc("docs/validation.md");
    let row = |label: &str| -> Vec<(f64, f64)> {
        let line = validation
            .lines()
            .find(|l| l.starts_with(label))
            .expect("docs/validation.md has the row");
        line.split('|')
            .skip(2)
            .filter(|c| c.contains('/'))
            .map(|c| {
                let (a, b) = c.trim().split_once(" / ").unwrap();
                (a.parse().unwrap(), b.parse().unwrap())
            })
            .collect()
    };
    let mut body = example("paper-table-5");
    body["transposition"] = json!({"reference_site": "S1"});
    let app = spawn_app_sharing_models_with(ServeSettings {
        request_timeout_seconds: 600.0,
        ..ServeSettings::default()
    })
    .await;
    let answer: Value = app
        .post("/studies/robustness", &body)
        .await
        .json()
        .await
        .unwrap();
    for (label, spreads) in [
        ("| as obtained |", &answer["vehicles"]),
        (
            "| transposed with T1's model |",
            &answer["transposed"]["vehicles"],
        ),
    ] {
        let shown = row(label);
        assert_eq!(shown.len(), 5, "{label}");
        for (i, (vibration, noise)) in shown.iter().enumerate() {
            let v = &spreads[i + 1];
            let got = (
                v["delta_vibration_spread_db"].as_f64().unwrap(),
                v["delta_noise_spread_db"].as_f64().unwrap(),
            );
            assert!(
                (vibration - got.0).abs() <= 0.051 && (noise - got.1).abs() <= 0.051,
                "{label} T{}: {got:?}",
                i + 2
            );
        }
    }
}
