//! Statistics over repeated measurements, checked against values computed by hand.

use serde_json::{Value, json};

use crate::helpers::{flat, spawn_app};

/// A measurement whose force density is `level_db` in every band 1–250 Hz:
/// L_v − TM_L − 146.0206 with TM_L = −140 dB.
fn measurement(level_db: f64) -> Value {
    json!({"velocity_level": flat(level_db - 140.0 - 20.0 * 5e-8f64.log10(), 25), "transfer_mobility": flat(-140.0, 25)})
}

fn vehicle(id: &str, levels: &[f64]) -> Value {
    json!({"id": id, "measurements": levels.iter().map(|&l| measurement(l)).collect::<Vec<_>>()})
}

fn close(value: &Value, expected: f64, tolerance: f64) {
    let v = value
        .as_f64()
        .unwrap_or_else(|| panic!("{value} is not a number"));
    assert!((v - expected).abs() < tolerance, "{v} vs {expected}");
}

// With flat force densities every per-measurement TVI is L_F + a constant, so the TVI statistics
// are those of the L_F values. Reference B = {49, 50, 51, 52} dB, vehicle A = {50, 52, 54} dB:
// means 50.5 and 52, s_A = 2, s_B = √(5/3) = 1.2910; Welch: V = 4/3 + 5/12 = 1.75,
// ν = 3.2347, t(0.975; ν) = 3.0557 (scipy.stats.t.ppf), interval 1.5 ± 3.0557·√1.75 =
// [−2.5423, 5.5423]: straddles the 1 dB threshold.
#[tokio::test]
async fn welch_interval_and_standard_deviations_match_a_hand_computation() {
    let app = spawn_app().await;
    let request = json!({"vehicles": [vehicle("B", &[49.0, 50.0, 51.0, 52.0]), vehicle("A", &[50.0, 52.0, 54.0])]});
    let body: Value = app.post_tvi(&request).await.json().await.unwrap();
    let (b, a) = (&body["vehicles"][0], &body["vehicles"][1]);
    assert_eq!(a["tvi"]["count"], 3);
    close(&a["tvi"]["vibration_std_db"], 2.0, 1e-9);
    close(&b["tvi"]["noise_std_db"], (5.0f64 / 3.0).sqrt(), 1e-9);
    close(&a["delta_tvi"]["vibration_ci95_db"][0], -2.5423, 1e-3);
    close(&a["delta_tvi"]["vibration_ci95_db"][1], 5.5423, 1e-3);
    close(&a["delta_tvi"]["noise_ci95_db"][0], -2.5423, 1e-3);
    assert_eq!(a["confidence"]["vibration"], "straddles_boundary");
    assert_eq!(b["delta_tvi"]["vibration_ci95_db"], Value::Null);
    assert_eq!(
        b["delta_tvi"]["vibration_ci95_reason"],
        "the reference vehicle itself"
    );
    // Per band statistics of the force density.
    let stats = &a["force_density_statistics"][0];
    close(&stats["mean_db"], 52.0, 1e-9);
    close(&stats["std_db"], 2.0, 1e-9);
    assert_eq!(stats["count"], 3);
    assert_eq!(a["measurement_tvi"].as_array().unwrap().len(), 3);
    // The class stays the one of the mean TVI; the neighbours cannot be told apart.
    assert_eq!(a["class"]["vibration"], "higher");
    assert_eq!(
        body["ranking_neighbours_distinguishable"]["vibration"],
        json!([false])
    );
}

#[tokio::test]
async fn a_clear_difference_is_beyond_the_threshold_and_distinguishable() {
    let app = spawn_app().await;
    let request = json!({"vehicles": [vehicle("B", &[50.0, 50.1, 49.9]), vehicle("A", &[60.0, 60.2, 59.8]), vehicle("C", &[50.0, 50.2, 49.8])]});
    let body: Value = app.post_tvi(&request).await.json().await.unwrap();
    assert_eq!(
        body["vehicles"][1]["confidence"]["vibration"],
        "beyond_threshold"
    );
    assert_eq!(
        body["vehicles"][2]["confidence"]["vibration"],
        "within_comparable"
    );
    // Ranking B, C, A (B and C tie at 50 dB; within the tolerance they share a rank).
    assert_eq!(
        body["ranking_neighbours_distinguishable"]["vibration"],
        json!([false, true])
    );
}

#[tokio::test]
async fn without_two_measurements_no_interval_is_given_and_it_says_why() {
    let app = spawn_app().await;
    let request = json!({"vehicles": [vehicle("B", &[50.0, 51.0]), vehicle("A", &[55.0])]});
    let body: Value = app.post_tvi(&request).await.json().await.unwrap();
    let a = &body["vehicles"][1];
    assert_eq!(a["delta_tvi"]["vibration_ci95_db"], Value::Null);
    assert_eq!(
        a["delta_tvi"]["vibration_ci95_reason"],
        "needs at least two measurements of each vehicle"
    );
    assert_eq!(a["confidence"]["noise"], "undetermined");
    assert_eq!(a["tvi"]["vibration_std_db"], Value::Null);
}

#[tokio::test]
async fn outliers_distance_mismatches_and_noise_floors_are_warned_about() {
    let app = spawn_app().await;
    let mut measurements: Vec<Value> = [50.0, 50.4, 49.6, 50.2, 49.8, 58.0]
        .iter()
        .map(|&l| measurement(l))
        .collect();
    measurements[0]["distance_m"] = json!(16);
    measurements[0]["transfer_mobility_distance_m"] = json!(18);
    measurements[1]["transfer_mobility_noise_floor"] = flat(-135.0, 3);
    let body: Value = app
        .post_tvi(&json!({"vehicles": [{"id": "A", "measurements": measurements}]}))
        .await
        .json()
        .await
        .unwrap();
    let warnings = body["vehicles"][0]["warnings"].as_array().unwrap();
    let codes: Vec<&str> = warnings
        .iter()
        .map(|w| w["code"].as_str().unwrap())
        .collect();
    assert!(codes.contains(&"distance_mismatch"), "{codes:?}");
    assert!(codes.contains(&"below_noise_floor"));
    let outliers: Vec<&Value> = warnings
        .iter()
        .filter(|w| w["code"] == "force_density_outlier")
        .collect();
    assert_eq!(outliers.len(), 25, "every band of the sixth measurement");
    assert!(
        outliers
            .iter()
            .all(|w| w["pointer"] == "/vehicles/0/measurements/5")
    );
    // Warnings change nothing: the mean still includes the outlier.
    let mean = (50.0 + 50.4 + 49.6 + 50.2 + 49.8 + 58.0) / 6.0;
    let lf = body["vehicles"][0]["force_density"]["levels_db"][0]
        .as_f64()
        .unwrap();
    assert!((lf - mean).abs() < 1e-6);
}
