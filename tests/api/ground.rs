//! `POST /ground/identify`: a synthetic site's TM_L (predicted by `POST /transfer-mobility/predict`
//! for a known soil) identified back, pasted back, cached, run as a job; data no ground gives
//! refused at their pointers.

use std::time::Duration;

use serde_json::{Value, json};

use crate::helpers::{TestApp, assert_no_stray_nulls, patient_app, pointers, problem, spawn_app};

const BANDS: [f64; 11] = [
    8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0,
];

/// The soft soil of the synthetic site: 150 m/s, Poisson's ratio 0.3 (c_p = 280.6 m/s), 4 %.
fn soft_soil() -> Value {
    json!({"s_wave_m_s": 150.0, "p_wave_m_s": 150.0 * (1.4f64 / 0.4).sqrt(), "damping_ratio": 0.04})
}

async fn predicted(app: &TestApp, ground: &Value, distances: &[f64]) -> Vec<Value> {
    let response = app
        .post(
            "/transfer-mobility/predict",
            &json!({"ground": ground, "distances_m": distances, "bands_hz": BANDS}),
        )
        .await;
    assert_eq!(response.status(), 200);
    let answer: Value = response.json().await.unwrap();
    answer["transfer_mobilities"].as_array().unwrap().clone()
}

fn levels(spectrum: &Value) -> Vec<f64> {
    spectrum["levels_db"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect()
}

fn request(measurements: &[Value]) -> Value {
    json!({"measurements": measurements, "predict_distances_m": [24]})
}

// A homogeneous soft soil under the Table 2 track, TM_L at 8 and 32 m: its S-wave speed back
// within 10 %, TM_L at the held-back 24 m within 1 dB; the ground pasted into
// /transfer-mobility/predict gives the fitted TM_L; the same request is cached, bit for bit.
#[tokio::test]
async fn a_synthetic_site_is_identified_and_its_ground_pastes_back() {
    let app = patient_app().await;
    let measured = predicted(&app, &soft_soil(), &[8.0, 32.0]).await;
    let truth_24 = predicted(&app, &soft_soil(), &[24.0]).await;
    let body = request(&measured);
    let response = app.post("/ground/identify", &body).await;
    assert_eq!(response.status(), 200);
    let answer: Value = response.json().await.unwrap();
    assert_no_stray_nulls(&answer);
    let s_wave = answer["ground"]["s_wave_m_s"].as_f64().unwrap();
    assert!((s_wave / 150.0 - 1.0).abs() < 0.10, "{answer}");
    assert!(answer["rms_misfit_db"].as_f64().unwrap() < 0.5, "{answer}");
    let fitted_24 = levels(&answer["predicted"][0]["line_transfer_mobility"]);
    for (fitted, truth) in fitted_24
        .iter()
        .zip(levels(&truth_24[0]["line_transfer_mobility"]))
    {
        assert!((fitted - truth).abs() < 1.0, "{fitted} vs {truth}");
    }
    let parameter = &answer["parameters"][0];
    assert_eq!(parameter["name"], "s_wave_m_s");
    let [low, high] = [
        parameter["interval"][0].as_f64().unwrap(),
        parameter["interval"][1].as_f64().unwrap(),
    ];
    assert!(low <= s_wave && s_wave <= high, "{parameter}");
    assert_eq!(answer["parameters_used"]["fixed"]["density_kg_m3"], 1800.0);

    // The same model: to the along-track integral's tolerance, whose nodes adapt to the set of
    // distances computed together (the fit's also held 24 m).
    let pasted = predicted(&app, &answer["ground"], &[8.0, 32.0]).await;
    for (fit, paste) in answer["fit"].as_array().unwrap().iter().zip(&pasted) {
        let (fit, paste) = (
            levels(&fit["line_transfer_mobility"]),
            levels(&paste["line_transfer_mobility"]),
        );
        assert!(
            fit.iter().zip(&paste).all(|(a, b)| (a - b).abs() < 1e-3),
            "{fit:?} vs {paste:?}"
        );
    }

    let mut again: Value = app
        .post("/ground/identify", &body)
        .await
        .json()
        .await
        .unwrap();
    assert_eq!(again["cached"], true);
    again["cached"] = json!(false);
    assert_eq!(again, answer);
}

// As a job: 202, its progress planned whole at its start (the planned frequencies never grow,
// the done ones never fall), then its answer.
#[tokio::test]
async fn an_identification_runs_as_a_job_whose_progress_never_goes_back() {
    let app = spawn_app().await;
    let ground = json!({"s_wave_m_s": 250.0, "damping_ratio": 0.03});
    let measured = predicted(&app, &ground, &[8.0, 16.0]).await;
    let response = app
        .client
        .post(app.url("/ground/identify"))
        .header("prefer", "respond-async")
        .json(&json!({"measurements": measured, "fixed": {"poisson_ratio": 0.3333}}))
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), 202);
    let job = response.headers()["location"].to_str().unwrap().to_string();
    let mut seen: Vec<(u64, u64)> = Vec::new();
    let status = loop {
        let status: Value = app.get(&job).await.json().await.unwrap();
        let progress = &status["progress"];
        let pair = (
            progress["frequencies_done"].as_u64().unwrap(),
            progress["frequencies_planned"].as_u64().unwrap(),
        );
        if let Some(&(done, planned)) = seen.last()
            && pair.1 > 0
            && planned > 0
        {
            assert!(
                pair.0 >= done && pair.1 == planned,
                "{seen:?} then {pair:?}"
            );
        }
        if pair.1 > 0 {
            seen.push(pair);
            assert!(pair.0 <= pair.1, "{pair:?}");
        }
        if status["state"] == "succeeded" || status["state"] == "failed" {
            break status;
        }
        tokio::time::sleep(Duration::from_millis(30)).await;
    };
    assert_eq!(status["result_status"], 200, "{status}");
    let answer: Value = app
        .get(status["result"].as_str().unwrap())
        .await
        .json()
        .await
        .unwrap();
    let s_wave = answer["ground"]["s_wave_m_s"].as_f64().unwrap();
    assert!((s_wave / 250.0 - 1.0).abs() < 0.10, "{answer}");
}

fn spectrum(levels: &[f64]) -> Value {
    json!({"frequencies_hz": &BANDS[..levels.len()], "levels_db": levels})
}

// Data no ground gives, and what no fit can resolve, are 422s at the offending field.
#[tokio::test]
async fn impossible_data_are_refused_at_their_pointers() {
    let app = spawn_app().await;
    let falling = |start: f64| -> Vec<f64> { (0..11).map(|k| start - k as f64).collect() };
    let at = |d: f64, levels: &[f64]| json!({"distance_m": d, "line_transfer_mobility": spectrum(levels)});

    let mut positive = falling(-130.0);
    positive[3] = 2.0;
    let cases = [
        (
            json!({"measurements": [at(8.0, &falling(-130.0))], "model": {"kind": "layered", "layers": 1}}),
            "/model",
            "one distance",
        ),
        (
            json!({"measurements": [at(8.0, &positive), at(16.0, &falling(-140.0))]}),
            "/measurements/0/line_transfer_mobility/levels_db/3",
            "0 dB",
        ),
        (
            json!({"measurements": [at(8.0, &falling(-140.0)), at(32.0, &falling(-135.0))]}),
            "/measurements/1/line_transfer_mobility",
            "every band",
        ),
        (
            json!({"measurements": [at(8.0, &falling(-130.0)[..3])]}),
            "/measurements",
            "at least",
        ),
        (
            json!({"measurements": [at(8.0, &falling(-130.0)), at(8.0, &falling(-131.0))]}),
            "/measurements/1/distance_m",
            "twice",
        ),
        (
            json!({"measurements": [{"distance_m": 8.0, "line_transfer_mobility": {"frequencies_hz": [200, 250, 315], "levels_db": [-150, -152, -155]}}]}),
            "/measurements/0/line_transfer_mobility/frequencies_hz/2",
            "250 Hz",
        ),
        (
            json!({"measurements": [at(8.0, &falling(-130.0)), at(16.0, &falling(-134.0))], "bounds": {"s_wave_m_s": [300, 100]}}),
            "/bounds/s_wave_m_s",
            "below",
        ),
    ];
    for (body, pointer, words) in cases {
        let answer = problem(app.post("/ground/identify", &body).await, 422).await;
        let found = pointers(&answer);
        assert!(found.contains(&pointer.to_string()), "{pointer}: {answer}");
        assert!(answer.to_string().contains(words), "{words}: {answer}");
    }
}

/// The Rayleigh-wave speed of the soft soil: c_R/c_s = 0.92741 at Poisson's ratio 0.3 (the root
/// of the Rayleigh equation, Achenbach 1973 §5.11), m/s.
const SOFT_SOIL_RAYLEIGH_M_S: f64 = 150.0 * 0.927_413;

// TM_L at one distance and a SASW dispersion curve of the soft soil (a half-space does not
// disperse: its Rayleigh-wave speed at every frequency): the curve pins the S-wave speed to a
// few per cent, its fit is reported per frequency, and the cache tells the request apart from
// the one without it.
#[tokio::test]
async fn a_dispersion_curve_is_fitted_with_the_tm_l() {
    let app = patient_app().await;
    let measured = predicted(&app, &soft_soil(), &[16.0]).await;
    let frequencies = [5.0, 10.0, 20.0, 40.0, 80.0];
    let mut body = request(&measured);
    let velocities = vec![SOFT_SOIL_RAYLEIGH_M_S; frequencies.len()];
    body["rayleigh_dispersion"] = json!({
        "frequencies_hz": frequencies,
        "phase_velocity_m_s": velocities,
    });
    let response = app.post("/ground/identify", &body).await;
    assert_eq!(response.status(), 200);
    let answer: Value = response.json().await.unwrap();
    assert_no_stray_nulls(&answer);
    let s_wave = answer["ground"]["s_wave_m_s"].as_f64().unwrap();
    assert!((s_wave / 150.0 - 1.0).abs() < 0.03, "{answer}");
    let fit = answer["dispersion_fit"]
        .as_array()
        .expect("the curve's fit");
    assert_eq!(fit.len(), frequencies.len());
    for (point, f) in fit.iter().zip(frequencies) {
        assert_eq!(point["frequency_hz"], f);
        let fitted = point["fitted_m_s"].as_f64().unwrap();
        assert!(
            (fitted / SOFT_SOIL_RAYLEIGH_M_S - 1.0).abs() < 0.03,
            "{point}"
        );
    }
    let without: Value = app
        .post("/ground/identify", &request(&measured))
        .await
        .json()
        .await
        .unwrap();
    assert_eq!(without["cached"], false, "a curve makes another request");
    assert!(without.get("dispersion_fit").is_none());
}

// A dispersion curve that is not one is refused at its pointers: descending frequencies, one
// velocity too few, velocities in km/s, a negative standard deviation; and a site whose ground
// is given has no use for one.
#[tokio::test]
async fn a_malformed_dispersion_curve_is_refused_at_its_pointers() {
    let app = spawn_app().await;
    let tm = json!([{"distance_m": 16, "line_transfer_mobility": spectrum(&[-140.0; 11])}]);
    let cases = [
        (
            json!({"measurements": tm, "rayleigh_dispersion": {"frequencies_hz": [10, 8], "phase_velocity_m_s": [200, 210]}}),
            vec!["/rayleigh_dispersion/frequencies_hz/1"],
        ),
        (
            json!({"measurements": tm, "rayleigh_dispersion": {"frequencies_hz": [8, 10], "phase_velocity_m_s": [200]}}),
            vec!["/rayleigh_dispersion/phase_velocity_m_s"],
        ),
        (
            json!({"measurements": tm, "rayleigh_dispersion": {"frequencies_hz": [8, 10], "phase_velocity_m_s": [0.2, 0.21], "std_m_s": [-1, 5]}}),
            vec![
                "/rayleigh_dispersion/phase_velocity_m_s/0",
                "/rayleigh_dispersion/phase_velocity_m_s/1",
                "/rayleigh_dispersion/std_m_s/0",
            ],
        ),
    ];
    for (body, expected) in cases {
        let answer = problem(app.post("/ground/identify", &body).await, 422).await;
        let found = pointers(&answer);
        for pointer in &expected {
            assert!(found.contains(&pointer.to_string()), "{pointer}: {answer}");
        }
    }
    let answer = problem(
        app.post(
            "/studies/robustness",
            &json!({"sites": [{"id": "S1"}, {"id": "S2", "ground": {"s_wave_m_s": 150, "p_wave_m_s": 300},
                    "rayleigh_dispersion": {"frequencies_hz": [8], "phase_velocity_m_s": [140]}}],
                    "vehicles": [{"id": "T1", "model": {"vehicle": {"preset": "intercity"}, "speed_km_h": 100}},
                                 {"id": "T2", "model": {"vehicle": {"preset": "intercity"}, "speed_km_h": 120}}],
                    "transposition": {"reference_site": "S1"}}),
        )
        .await,
        422,
    )
    .await;
    assert!(
        pointers(&answer).contains(&"/sites/1/rayleigh_dispersion".to_string()),
        "{answer}"
    );
}
