//! `POST /tvi` with `sites` and `"transposition"`: vehicles measured at different sites
//! compared as at one (method §6), the sites' grounds identified from their own TM_L.
//!
//! The "measurements" are the service's own models: at site X a vehicle's passage level at 16 m
//! is L_v = L_F(vehicle, X) + TM_L(X, 16 m), its TM_L that of X, and X's TM_L at 8, 16 and 32 m
//! are what its hammer tests would give.

use serde_json::{Value, json};

use crate::helpers::{TestApp, patient_app, pointers, problem, spawn_app};

/// 20·lg(1 / 5e-8): a level re 1 m/s re-referenced to 5e-8 m/s.
const RE_5E8_DB: f64 = 146.020_599_913_279_6;
const IDENTIFY_BANDS: [f64; 11] = [
    8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0,
];

fn intercity(wheelset_mass_kg: Option<f64>) -> Value {
    let mut vehicle = json!({"preset": "intercity"});
    if let Some(mass) = wheelset_mass_kg {
        vehicle["wheelset_mass_kg"] = json!(mass);
    }
    json!({"vehicle": vehicle, "speed_km_h": 100})
}

/// Site A: the soft pads of paper site S2 on the soft soil of S4; site B: the Table 2 track on
/// the stiff soil of S5.
fn site_a() -> Value {
    json!({"track": {"type": "ballasted", "railpad_stiffness_n_m": 40e6}, "ground": {"s_wave_m_s": 100, "p_wave_m_s": 200}})
}
fn site_b() -> Value {
    json!({"track": {"type": "ballasted"}, "ground": {"s_wave_m_s": 400, "p_wave_m_s": 800}})
}

async fn json_of(app: &TestApp, path: &str, body: &Value) -> Value {
    let response = app.post(path, body).await;
    assert_eq!(response.status(), 200, "{path}");
    response.json().await.unwrap()
}

fn levels(spectrum: &Value) -> Vec<f64> {
    spectrum["levels_db"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect()
}

/// A passage of `model` at `site`, as measured at 16 m: velocity level and TM_L.
async fn passage(app: &TestApp, model: &Value, site: &Value) -> Value {
    let mut body = model.clone();
    body["site"] = site.clone();
    let force = json_of(app, "/force-density/predict", &body).await;
    let mut predict = site.clone();
    predict["distances_m"] = json!([16]);
    let tm = json_of(app, "/transfer-mobility/predict", &predict).await;
    let tm = &tm["transfer_mobilities"][0]["line_transfer_mobility"];
    let l_f = levels(&force["force_density"]);
    let velocity: Vec<f64> = l_f
        .iter()
        .zip(levels(tm))
        .map(|(f, t)| f + t + RE_5E8_DB)
        .collect();
    json!({
        "velocity_level": {"frequencies_hz": tm["frequencies_hz"], "levels_db": velocity},
        "transfer_mobility": {"frequencies_hz": tm["frequencies_hz"], "levels_db": tm["levels_db"]},
        "distance_m": 16,
    })
}

/// The site's TM_L at 8, 16 and 32 m on the identification's bands: its hammer tests.
async fn hammer_tests(app: &TestApp, site: &Value) -> Value {
    let mut predict = site.clone();
    predict["distances_m"] = json!([8, 16, 32]);
    predict["bands_hz"] = json!(IDENTIFY_BANDS);
    let answer = json_of(app, "/transfer-mobility/predict", &predict).await;
    json!(answer["transfer_mobilities"])
}

fn noise_delta(answer: &Value, id: &str) -> f64 {
    answer["vehicles"]
        .as_array()
        .unwrap()
        .iter()
        .find(|v| v["id"] == id)
        .unwrap()["delta_tvi"]["noise_db"]
        .as_f64()
        .unwrap()
}

/// The cross-site case: T1 measured on site B, T3 on site A, as measured and with both sites
/// identified from their hammer tests and transposed to the nominal site.
pub(crate) struct CrossSite {
    /// T3's noise ΔTVI at the nominal site, both vehicles modelled there.
    pub(crate) nominal_delta: f64,
    /// T3's noise ΔTVI of the measurements as they are.
    pub(crate) before: f64,
    /// The `POST /tvi` body of the transposition.
    pub(crate) body: Value,
}

pub(crate) async fn cross_site(app: &TestApp) -> CrossSite {
    let (t1, t3) = (intercity(None), intercity(Some(1800.0)));
    let nominal_delta = {
        let body = json!({"vehicles": [{"id": "T1", "model": t1}, {"id": "T3", "model": t3}]});
        noise_delta(&json_of(app, "/tvi", &body).await, "T3")
    };
    let t1_at_b = passage(app, &t1, &site_b()).await;
    let t3_at_a = passage(app, &t3, &site_a()).await;
    let as_measured = json!({"vehicles": [
        {"id": "T1", "measurements": [t1_at_b.clone()]},
        {"id": "T3", "measurements": [t3_at_a.clone()]},
    ]});
    let before = noise_delta(&json_of(app, "/tvi", &as_measured).await, "T3");

    let mut t1_measured = t1_at_b;
    t1_measured["site"] = json!("B");
    let mut t3_measured = t3_at_a;
    t3_measured["site"] = json!("A");
    let identified_site = |site: Value, tm: Value| json!({"track": site["track"], "ground": "identify", "line_transfer_mobilities": tm});
    let body = json!({
        "vehicles": [
            {"id": "T1", "transposition_model": t1, "measurements": [t1_measured]},
            {"id": "T3", "transposition_model": t3, "measurements": [t3_measured]},
        ],
        "sites": {
            "A": identified_site(site_a(), hammer_tests(app, &site_a()).await),
            "B": identified_site(site_b(), hammer_tests(app, &site_b()).await),
        },
        "transposition": {"to": "nominal"},
    });
    CrossSite {
        nominal_delta,
        before,
        body,
    }
}

// T3 (1800 kg wheelsets) measured on soft pads over a soft soil against T1 measured on the
// Table 2 track over a stiff soil: as measured its noise ΔTVI is several dB below what the two
// give at the nominal site; transposed to the nominal site through grounds identified from the
// two sites' TM_L, within 0.5 dB of it.
#[tokio::test]
async fn vehicles_measured_at_two_sites_are_compared_as_at_the_nominal_one() {
    let app = patient_app().await;
    let CrossSite {
        nominal_delta,
        before,
        body,
    } = cross_site(&app).await;
    assert!(
        before < nominal_delta - 3.0,
        "{before} against {nominal_delta}"
    );
    let answer = json_of(&app, "/tvi", &body).await;
    let after = noise_delta(&answer, "T3");
    assert!(
        (after - nominal_delta).abs() < 0.5,
        "transposed {after}, nominal {nominal_delta}, as measured {before}"
    );
    let transposition = &answer["transposition"];
    assert_eq!(transposition["to"], "nominal");
    let t3 = &transposition["vehicles"][1];
    assert_eq!(t3["id"], "T3");
    assert!((t3["as_measured"]["delta_tvi"]["noise_db"].as_f64().unwrap() - before).abs() < 1e-9);
    assert_eq!(t3["measurements"][0]["site"], "A");
    assert_eq!(t3["model_from"], "/vehicles/1/transposition_model");
    for (id, s_wave) in [("A", 100.0), ("B", 400.0)] {
        let site = &transposition["sites"][id];
        let found = site["ground"]["s_wave_m_s"].as_f64().unwrap();
        assert!((found / s_wave - 1.0).abs() < 0.15, "{id}: {site}");
        assert!(
            site["identification"]["rms_misfit_db"].as_f64().unwrap() < 1.0,
            "{site}"
        );
    }
    let summary = json_of(&app, "/tvi?detail=summary", &body).await;
    assert_eq!(summary["transposed_to"], "nominal");
    // The CSV table too: the sites each vehicle was measured at and its ΔTVI as measured.
    let csv = app
        .client
        .post(app.url("/tvi"))
        .header("accept", "text/csv")
        .json(&body)
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.ends_with("measured_at,delta_tvi_1_as_measured_db,delta_tvi_2_as_measured_db"),
        "{csv}"
    );
    let t3_row = csv.lines().find(|l| l.starts_with("T3,")).unwrap();
    assert!(t3_row.contains(",A,"), "{csv}");
    assert!(csv.contains("transposed to site nominal"), "{csv}");
    // The report shows the sites and what the transposition changed.
    let report = app
        .client
        .post(app.url("/tvi"))
        .header("accept", "text/html")
        .json(&body)
        .send()
        .await
        .unwrap();
    assert_eq!(report.status(), 200);
    let html = report.text().await.unwrap();
    assert!(html.contains("Sites and transposition"), "{html}");
    assert!(html.contains("identified from its TM_L"), "{html}");
    assert!(
        html.contains(&format!("{:+.1}", before).replace('-', "−")),
        "{before}: {html}"
    );
}

fn measured(site: Option<&str>) -> Value {
    let bands: Vec<f64> = vec![10.0, 12.5, 16.0];
    let mut measurement = json!({
        "velocity_level": {"frequencies_hz": bands, "levels_db": [60, 61, 62]},
        "transfer_mobility": {"frequencies_hz": bands, "levels_db": [-140, -139, -138]},
    });
    if let Some(site) = site {
        measurement["site"] = json!(site);
    }
    measurement
}

fn given_site() -> Value {
    json!({"ground": {"s_wave_m_s": 150}})
}

// What a transposition cannot use is a 422 at the field that says so.
#[tokio::test]
async fn sites_and_measurements_that_do_not_match_are_refused_at_their_pointers() {
    let app = spawn_app().await;
    let cases = [
        (
            json!({"vehicles": [{"id": "a", "measurements": [measured(Some("Y"))]}], "sites": {"X": given_site()}, "transposition": {"to": "nominal"}}),
            vec!["/vehicles/0/measurements/0/site", "/sites/X"],
        ),
        (
            json!({"vehicles": [{"id": "a", "measurements": [measured(None)]}], "sites": {"X": given_site()}, "transposition": {"to": "nominal"}}),
            vec!["/vehicles/0/measurements/0", "/sites/X"],
        ),
        (
            json!({"vehicles": [{"id": "a", "measurements": [measured(Some("X"))]}], "sites": {"X": given_site()}}),
            vec!["/sites"],
        ),
        (
            json!({"vehicles": [{"id": "a", "measurements": [measured(Some("X"))]}]}),
            vec!["/vehicles/0/measurements/0/site"],
        ),
        (
            json!({"vehicles": [{"id": "a", "measurements": [measured(Some("X"))]}], "sites": {"X": given_site()}, "transposition": {"to": "Z"}}),
            vec!["/transposition/to"],
        ),
        (
            json!({"vehicles": [{"id": "a", "measurements": [measured(Some("X"))]}], "sites": {"X": {"ground": "identify"}}, "transposition": {"to": "nominal"}}),
            vec!["/sites/X/line_transfer_mobilities"],
        ),
        (
            json!({"vehicles": [{"id": "a", "measurements": [measured(Some("X"))]}], "sites": {"X": {"ground": "identify", "line_transfer_mobilities": [
                {"distance_m": 8, "line_transfer_mobility": {"frequencies_hz": [10, 12.5, 16, 20, 25, 31.5, 40, 50, 63], "levels_db": [-130, 1, -131, -132, -133, -134, -135, -136, -137]}}
            ]}}, "transposition": {"to": "nominal"}}),
            vec!["/sites/X/line_transfer_mobilities/0/line_transfer_mobility/levels_db/1"],
        ),
    ];
    for (body, expected) in cases {
        let answer = problem(app.post("/tvi", &body).await, 422).await;
        let found = pointers(&answer);
        for pointer in expected {
            assert!(found.contains(&pointer.to_string()), "{pointer}: {answer}");
        }
    }
}

// POST /levels takes the same vehicles but does not transpose: the transposition's fields are
// refused there rather than taken and ignored (schemathesis found them accepted).
#[tokio::test]
async fn levels_refuse_the_fields_of_a_transposition() {
    let app = spawn_app().await;
    let body = json!({
        "vehicles": [{"id": "a", "measurements": [measured(Some("X"))], "transposition_model": {"vehicle": {"preset": "intercity"}, "speed_km_h": 100}}],
        "situations": [{"id": "nominal site", "distances_m": [16]}],
    });
    let answer = problem(app.post("/levels", &body).await, 422).await;
    let found = pointers(&answer);
    for pointer in [
        "/vehicles/0/transposition_model",
        "/vehicles/0/measurements/0/site",
    ] {
        assert!(found.contains(&pointer.to_string()), "{pointer}: {answer}");
    }
}

/// A malformed ground or target is refused with its own field's words (serde's untagged enums
/// answered "data did not match any variant", naming nothing).
#[tokio::test]
async fn a_malformed_site_ground_names_its_own_field() {
    let app = spawn_app().await;
    let with_ground = |ground: Value| {
        json!({"vehicles": [{"id": "a", "measurements": [measured(Some("X"))]}],
               "sites": {"X": {"ground": ground}}, "transposition": {"to": "nominal"}})
    };
    let cases = [
        (
            with_ground(json!({"s_wave_m_s": "fast", "p_wave_m_s": 200})),
            "/sites/X/ground",
            "at `s_wave_m_s`: invalid type: string \"fast\"",
        ),
        (
            with_ground(json!("identity")),
            "/sites/X/ground",
            "`identity` is not a ground: give \"identify\"",
        ),
        (
            with_ground(json!({"identify": {"model": {"kind": "cubic"}}})),
            "/sites/X/ground",
            "at `identify.model.kind`: unknown variant `cubic`",
        ),
        (
            json!({"vehicles": [{"id": "a", "measurements": [measured(Some("X"))]}],
                   "sites": {"X": given_site()}, "transposition": {"to": {"track": {"typ": "slab"}}}}),
            "/transposition/to",
            "at `track.typ`: unknown field `typ`, expected one of `type`",
        ),
    ];
    for (body, pointer, words) in cases {
        let response = app.post("/tvi", &body).await;
        let status = response.status().as_u16();
        let answer: Value = response.json().await.unwrap();
        assert!(status == 400 || status == 422, "{answer}");
        let error = answer["errors"]
            .as_array()
            .unwrap()
            .iter()
            .find(|e| e["pointer"] == pointer)
            .unwrap_or_else(|| panic!("{pointer}: {answer}"));
        assert!(
            error["detail"].as_str().unwrap().contains(words),
            "{words}: {answer}"
        );
    }
}
