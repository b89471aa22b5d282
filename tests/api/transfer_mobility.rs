//! `POST /transfer-mobility/line` and impacts inside `POST /tvi`.

use serde_json::{Value, json};

use crate::helpers::{flat, pointers, problem, spawn_app};

async fn post(app: &crate::helpers::TestApp, body: &Value) -> reqwest::Response {
    app.client
        .post(app.url("/transfer-mobility/line"))
        .json(body)
        .send()
        .await
        .unwrap()
}

fn at_10_hz(level: f64) -> Value {
    json!({"frequencies_hz": [10], "levels_db": [level]})
}

// FTA-style worked example, by hand: impacts at −20, −10, 0, 10, 20 m with TM_P −100, −95, −90,
// −95, −100 dB re 1 (m/s)/N; trapezoidal weights 5, 10, 10, 10, 5 m;
// Σ w·10^(TM/10) = 1.0e-9 + 6.32456e-9 + 1.0e-8 = 1.732456e-8 → TM_L = −77.6134 dB. In FTA units
// the same line is −77.6134 + 180.819 = 103.206 dB re 1 (uin/s)/(lbf/in^0.5).
#[tokio::test]
async fn impacts_along_the_line_give_the_hand_computed_line_mobility() {
    let app = spawn_app().await;
    let impacts: Vec<Value> = [
        (-20.0, -100.0),
        (-10.0, -95.0),
        (0.0, -90.0),
        (10.0, -95.0),
        (20.0, -100.0),
    ]
    .iter()
    .map(|&(x, l)| json!({"position_m": x, "point_transfer_mobility": at_10_hz(l)}))
    .collect();
    let body: Value = post(
        &app,
        &json!({"receiver_distance_m": 16, "impacts": impacts}),
    )
    .await
    .json()
    .await
    .unwrap();
    let tm_l = body["line_transfer_mobility"]["levels_db"][0]
        .as_f64()
        .unwrap();
    assert!((tm_l - -77.6134).abs() < 1e-4, "{body}");
    assert_eq!(body["line_length_m"], 40.0);
    assert_eq!(
        body["impact_weights_m"],
        json!([5.0, 10.0, 10.0, 10.0, 5.0])
    );
    let fta: Value = post(&app, &json!({"receiver_distance_m": 16, "impacts": impacts, "reference": "1 (uin/s)/(lbf/in^0.5)"}))
        .await
        .json()
        .await
        .unwrap();
    let tm_l_fta = fta["line_transfer_mobility"]["levels_db"][0]
        .as_f64()
        .unwrap();
    assert!((tm_l_fta - (tm_l + 180.819)).abs() < 1e-3);
    // FTA units on the way in: TM_P re 1 (uin/s)/lbf = TM_P re 1 (m/s)/N + 164.867 dB.
    let imperial: Vec<Value> = impacts
        .iter()
        .map(|i| {
            let level = i["point_transfer_mobility"]["levels_db"][0].as_f64().unwrap() + 164.8672;
            json!({"position_m": i["position_m"], "point_transfer_mobility": {"frequencies_hz": [10], "levels_db": [level], "reference": "1 (uin/s)/lbf"}})
        })
        .collect();
    let body: Value = post(
        &app,
        &json!({"receiver_distance_m": 16, "impacts": imperial}),
    )
    .await
    .json()
    .await
    .unwrap();
    assert!(
        (body["line_transfer_mobility"]["levels_db"][0]
            .as_f64()
            .unwrap()
            - tm_l)
            .abs()
            < 1e-3
    );
}

#[tokio::test]
async fn the_regression_route_reports_its_fit() {
    let app = spawn_app().await;
    let body: Value = post(&app, &crate::helpers::example("line-regression"))
        .await
        .json()
        .await
        .unwrap();
    assert_eq!(body["method"], "regression");
    assert_eq!(body["line_length_m"], 100.0);
    let fits = body["fit"].as_array().unwrap();
    assert_eq!(fits.len(), 25);
    assert_eq!(fits[0]["coefficients_db"].as_array().unwrap().len(), 3);
    assert_eq!(fits[0]["points"], 7);
    assert!(fits[0]["residual_std_db"].as_f64().unwrap() > 0.0);
    assert_eq!(body["measured_distance_range_m"], json!([4.0, 64.0]));
}

#[tokio::test]
async fn bad_impact_and_regression_inputs_are_422_at_the_field() {
    let app = spawn_app().await;
    let one = json!({"receiver_distance_m": 16, "impacts": [{"position_m": 0, "point_transfer_mobility": at_10_hz(-90.0)}]});
    assert_eq!(
        pointers(&problem(post(&app, &one).await, 422).await),
        vec!["/impacts"]
    );
    let twice = json!({"receiver_distance_m": -16, "impacts": [
        {"position_m": 0, "point_transfer_mobility": at_10_hz(-90.0)},
        {"position_m": 0, "point_transfer_mobility": at_10_hz(-91.0)}]});
    assert_eq!(
        pointers(&problem(post(&app, &twice).await, 422).await),
        vec!["/receiver_distance_m", "/impacts/1/position_m"]
    );
    let few = json!({"method": "regression", "degree": 2, "line_length_m": 100, "receiver_distance_m": 16, "points": [
        {"distance_m": 8, "point_transfer_mobility": at_10_hz(-90.0)},
        {"distance_m": 16, "point_transfer_mobility": at_10_hz(-96.0)},
        {"distance_m": 32, "point_transfer_mobility": at_10_hz(-103.0)}]});
    let body = problem(post(&app, &few).await, 422).await;
    assert_eq!(pointers(&body), vec!["/points"]);
    assert!(
        body["errors"][0]["detail"]
            .as_str()
            .unwrap()
            .contains("at least 4 points")
    );
    let wrong = json!({"method": "regression", "degree": 3, "receiver_distance_m": 16, "impacts": [], "points": [
        {"distance_m": 0, "point_transfer_mobility": at_10_hz(-90.0)}]});
    let body = problem(post(&app, &wrong).await, 422).await;
    assert_eq!(pointers(&body), vec!["/impacts", "/line_length_m"]);
    let body = problem(post(&app, &json!({"method": "regression", "degree": 3, "line_length_m": 50, "receiver_distance_m": 16, "points": [
        {"distance_m": -2, "point_transfer_mobility": at_10_hz(-90.0)}]})).await, 422).await;
    assert_eq!(pointers(&body), vec!["/degree", "/points/0/distance_m"]);
}

// A measurement given as impacts gives the same result as the TM_L computed from them.
#[tokio::test]
async fn impacts_inside_a_tvi_measurement_equal_the_computed_line() {
    let app = spawn_app().await;
    let line = crate::helpers::example("line-impacts");
    let computed: Value = post(&app, &line).await.json().await.unwrap();
    let velocity = flat(60.0, 25);
    let with_line = json!({"vehicles": [{"id": "A", "measurements": [
        {"velocity_level": velocity, "transfer_mobility": computed["line_transfer_mobility"], "distance_m": 16}]}]});
    let with_impacts = json!({"vehicles": [{"id": "A", "measurements": [
        {"velocity_level": velocity, "point_transfer_mobilities": line, "distance_m": 16}]}]});
    let a: Value = app.post_tvi(&with_line).await.json().await.unwrap();
    let b: Value = app.post_tvi(&with_impacts).await.json().await.unwrap();
    assert_eq!(a["vehicles"][0]["tvi"], b["vehicles"][0]["tvi"]);
    let both = json!({"vehicles": [{"id": "A", "measurements": [
        {"velocity_level": velocity, "point_transfer_mobilities": line, "transfer_mobility": flat(-140.0, 25)}]}]});
    assert_eq!(
        pointers(&problem(app.post_tvi(&both).await, 422).await),
        vec!["/vehicles/0/measurements/0"]
    );
}
