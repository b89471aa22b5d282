//! Input no railway gives is refused with its likely cause, not ranked: a transfer mobility
//! with the opposite sign, velocities in m/s where dB belong, a force density of 400 dB
//! (`src/domain/plausibility.rs` holds the ranges and their sources); `plausibility: "warn"`
//! computes them with a warning instead.

use serde_json::{Value, json};

use crate::helpers::{problem, spawn_app};

const BANDS: [f64; 6] = [8.0, 10.0, 12.5, 16.0, 20.0, 25.0];

fn spectrum(levels: &[f64]) -> Value {
    json!({"frequencies_hz": BANDS, "levels_db": levels})
}

/// Two measured vehicles: T1 plausible, T2 with `velocity` and `transfer_mobility`.
fn body(velocity: &[f64], transfer_mobility: &[f64]) -> Value {
    json!({"vehicles": [
        {"id": "T1", "measurements": [{"velocity_level": spectrum(&[60.0; 6]), "transfer_mobility": spectrum(&[-140.0; 6])}]},
        {"id": "T2", "measurements": [{"velocity_level": spectrum(velocity), "transfer_mobility": spectrum(transfer_mobility)}]},
    ], "band_policy": "common"})
}

#[tokio::test]
async fn implausible_spectra_are_refused_with_their_likely_cause() {
    let app = spawn_app().await;
    let flipped_sign = [134.0, 140.0, 150.0, 155.0, 160.0, 168.0];
    let in_metres_per_second = [9e-6, 2e-5, 5e-5, 1e-4, 1.8e-4, 2.34e-4];
    let cases = [
        (
            body(&[60.0; 6], &flipped_sign),
            "/vehicles/1/measurements/0/transfer_mobility/levels_db/0",
            "opposite sign",
        ),
        (
            body(&in_metres_per_second, &[-140.0; 6]),
            "/vehicles/1/measurements/0/velocity_level/levels_db",
            "look like linear values in m/s",
        ),
        (
            json!({"vehicles": [{"id": "T1", "force_density": spectrum(&[60.0; 6])},
                                {"id": "T2", "force_density": spectrum(&[60.0, 60.0, 400.0, 60.0, 60.0, 60.0])}],
                   "band_policy": "common"}),
            "/vehicles/1/force_density/levels_db/2",
            "linear value in N/m^0.5",
        ),
    ];
    for (request, pointer, cause) in cases {
        let answer = problem(app.post("/tvi", &request).await, 422).await;
        let error = answer["errors"]
            .as_array()
            .unwrap()
            .iter()
            .find(|e| e["pointer"] == pointer)
            .unwrap_or_else(|| panic!("{pointer}: {answer}"));
        let detail = error["detail"].as_str().unwrap();
        assert!(detail.contains(cause), "{cause}: {detail}");
        assert!(detail.contains("plausibility=warn"), "{detail}");

        // Lowered to a warning: computed, and the vehicle carries it.
        let mut warned = request.clone();
        warned["plausibility"] = json!("warn");
        let response = app.post("/tvi", &warned).await;
        let status = response.status();
        let answer: Value = response.json().await.unwrap();
        assert_eq!(status, 200, "{answer}");
        let t2 = &answer["vehicles"][1];
        assert!(
            t2["warnings"]
                .as_array()
                .unwrap()
                .iter()
                .any(|w| w["code"] == "implausible_input" && w["pointer"] == pointer),
            "{t2}"
        );
    }
}

/// A CSV body takes `plausibility` in the query, and is refused at its line otherwise.
#[tokio::test]
async fn a_csv_body_takes_plausibility_in_the_query() {
    let app = spawn_app().await;
    let mut csv = String::from("vehicle_id,source,measurement,frequency_hz,level_db\n");
    for (vehicle, level) in [("T1", 60.0), ("T2", 400.0)] {
        for f in BANDS {
            csv.push_str(&format!("{vehicle},force_density,,{f},{level}\n"));
        }
    }
    let post = |query: &'static str| {
        app.client
            .post(app.url(&format!("/tvi{query}")))
            .header("content-type", "text/csv")
            .body(csv.clone())
            .send()
    };
    let refused = problem(post("?band_policy=common").await.unwrap(), 422).await;
    assert!(
        refused.to_string().contains("plausibility=warn"),
        "{refused}"
    );
    let warned = post("?band_policy=common&plausibility=warn").await.unwrap();
    let status = warned.status();
    let answer: Value = warned.json().await.unwrap();
    assert_eq!(status, 200, "{answer}");
    assert_eq!(
        answer["vehicles"][1]["warnings"][0]["code"],
        "implausible_input"
    );
}

/// docs/api.md's table of the ranges is the code's, row for row.
#[test]
fn the_documented_ranges_are_the_codes() {
    use tvi_service::domain::plausibility::{Plausible, PlausibleRange};
    use tvi_service::domain::reference::{ForceDensity, LineTransferMobility, Velocity};
    fn row<Q: Plausible>() -> String {
        let PlausibleRange {
            lowest_db,
            highest_db,
            largest_at_least_db,
            source,
        } = Q::RANGE;
        let largest = largest_at_least_db.map_or("–".to_string(), |l| format!("{l}"));
        format!(
            "| {} ({}), dB re {} | {lowest_db} | {highest_db} | {largest} | {source} |",
            Q::NAME,
            Q::SYMBOL,
            Q::canonical_reference().label
        )
    }
    let docs =
        std::fs::read_to_string(format!("{}/docs/api.md", env!("CARGO_MANIFEST_DIR"))).unwrap();
    for expected in [
        row::<Velocity>(),
        row::<LineTransferMobility>(),
        row::<ForceDensity>(),
    ] {
        assert!(
            docs.contains(&expected),
            "docs/api.md lacks the row\n{expected}"
        );
    }
}

/// 1/1-octave levels (1, 2, 4, …, 63 Hz) are refused with what to do, with `band_policy`
/// `common` too (which used to compute them as seven third-octave bands, without a word).
#[tokio::test]
async fn octave_bands_are_refused_with_what_to_do() {
    let app = spawn_app().await;
    let octaves = json!({"frequencies_hz": [1, 2, 4, 8, 16, 31.5, 63], "levels_db": [50, 52, 55, 60, 62, 58, 50]});
    for policy in ["strict", "common"] {
        let body = json!({"vehicles": [{"id": "T1", "force_density": octaves}, {"id": "T2", "force_density": octaves}],
                          "band_policy": policy});
        let answer = problem(app.post("/tvi", &body).await, 422).await;
        let error = answer["errors"]
            .as_array()
            .unwrap()
            .iter()
            .find(|e| e["pointer"] == "/vehicles/0/force_density/frequencies_hz")
            .unwrap_or_else(|| panic!("{answer}"));
        let detail = error["detail"].as_str().unwrap();
        assert!(detail.contains("1/1-octave bands"), "{detail}");
        assert!(detail.contains("/spectra/third-octave"), "{detail}");
    }
}
