//! `POST /spectra/third-octave`: the analytic cases over HTTP, and bad input.

use serde_json::{Value, json};

use crate::helpers::{pointers, problem, spawn_app};

async fn post(app: &crate::helpers::TestApp, body: &Value) -> reqwest::Response {
    app.client
        .post(app.url("/spectra/third-octave"))
        .json(body)
        .send()
        .await
        .unwrap()
}

// A flat PSD of 1e-12 (m/s)²/Hz: band level = 10·lg(1e-12·B/(5e-8)²), B = f_m(10^0.05 − 10^−0.05).
#[tokio::test]
async fn a_flat_psd_gives_the_bandwidth_law() {
    let app = spawn_app().await;
    let frequencies: Vec<f64> = (0..40_000).map(|i| 0.5 + f64::from(i) * 0.01).collect();
    let body: Value = post(&app, &json!({"kind": "velocity_psd", "frequencies_hz": frequencies, "values": vec![1e-12; 40_000]}))
        .await
        .json()
        .await
        .unwrap();
    assert_eq!(body["quantity"], "velocity level");
    assert_eq!(body["spectrum"]["reference"], "5e-8 m/s");
    let levels = body["spectrum"]["levels_db"].as_array().unwrap();
    assert_eq!(levels.len(), 26);
    for (n, level) in levels.iter().enumerate() {
        let centre = 10f64.powf(n as f64 / 10.0);
        let bandwidth = centre * (10f64.powf(0.05) - 10f64.powf(-0.05));
        let expected = 10.0 * (1e-12 * bandwidth / 25e-16).log10();
        assert!(
            (level.as_f64().unwrap() - expected).abs() < 1e-6,
            "band {n}"
        );
    }
}

#[tokio::test]
async fn a_transfer_function_gives_mobility_levels_in_the_stated_unit() {
    let app = spawn_app().await;
    let frequencies: Vec<f64> = (0..4000).map(|i| 5.0 + f64::from(i) * 0.05).collect();
    let request = json!({"kind": "transfer_function", "unit": "(m/s)/N", "frequencies_hz": frequencies, "values": vec![1e-5; 4000]});
    let body: Value = post(&app, &request).await.json().await.unwrap();
    assert_eq!(body["quantity"], "point transfer mobility");
    assert_eq!(body["spectrum"]["reference"], "1 (m/s)/N");
    assert!((body["spectrum"]["levels_db"][0].as_f64().unwrap() - -100.0).abs() < 1e-9);
    let reasons: Vec<&str> = body["dropped"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d["reason"].as_str().unwrap())
        .collect();
    assert!(reasons.contains(&"not_covered"));
}

#[tokio::test]
async fn bad_narrowband_input_is_422_at_the_field() {
    let app = spawn_app().await;
    let body = problem(
        post(
            &app,
            &json!({"kind": "velocity_rms", "frequencies_hz": [1, 2, 2, 3], "values": [1, -1, 1]}),
        )
        .await,
        422,
    )
    .await;
    assert_eq!(
        pointers(&body),
        vec!["/values", "/frequencies_hz/2", "/values/1"]
    );
    let body = problem(
        post(
            &app,
            &json!({"kind": "velocity_rms", "frequencies_hz": [], "values": []}),
        )
        .await,
        422,
    )
    .await;
    assert_eq!(pointers(&body), vec!["/frequencies_hz"]);
    let body = problem(
        post(
            &app,
            &json!({"kind": "transfer_function", "frequencies_hz": [1, 2], "values": [1, 1]}),
        )
        .await,
        422,
    )
    .await;
    assert_eq!(pointers(&body), vec!["/unit"]);
    // Lines too sparse for any band.
    let body = problem(
        post(
            &app,
            &json!({"kind": "velocity_psd", "frequencies_hz": [1, 100, 300], "values": [1, 1, 1]}),
        )
        .await,
        422,
    )
    .await;
    assert_eq!(pointers(&body), vec!["/frequencies_hz"]);
    problem(
        post(
            &app,
            &json!({"kind": "acceleration", "frequencies_hz": [1, 2], "values": [1, 1]}),
        )
        .await,
        400,
    )
    .await;
}
