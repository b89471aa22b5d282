use serde_json::{Value, json};

use crate::helpers::{LABELS_HZ, example_request, flat, spawn_app, vehicle};

fn approx(a: &Value, b: f64) -> bool {
    (a.as_f64().unwrap() - b).abs() < 1e-9
}

#[tokio::test]
async fn example_request_is_classified_and_ranked() {
    let app = spawn_app().await;
    let response = app.post_tvi(&example_request()).await;
    assert_eq!(response.status(), 200);
    assert_eq!(response.headers()["content-type"], "application/json");
    let body: Value = response.json().await.unwrap();
    assert_eq!(body["profile"], json!({"id": "nominal", "version": 4}));
    assert_eq!(body["reference_vehicle"], "T1");
    let vehicles = body["vehicles"].as_array().unwrap();
    assert_eq!(vehicles.len(), 6);
    let t1 = &vehicles[0];
    assert_eq!(
        t1["class"],
        json!({"vibration": "reference", "noise": "reference"})
    );
    assert_eq!(t1["delta_tvi"]["vibration_db"], 0.0);
    assert_eq!(t1["delta_tvi"]["noise_db"], 0.0);
    assert_eq!(
        t1["confidence"],
        json!({"vibration": "reference", "noise": "reference"})
    );
    assert_eq!(t1["measurement_count"], 2);
    assert_eq!(t1["force_density"]["reference"], "1 N/m^0.5");
    assert_eq!(t1["bands"]["vibration"].as_array().unwrap().len(), 20);
    assert_eq!(t1["bands"]["noise"].as_array().unwrap().len(), 25);
    // The articulated train T4 is the quietest by both indicators.
    assert_eq!(
        vehicles[3]["class"],
        json!({"vibration": "lower", "noise": "lower"})
    );
    assert_eq!(body["ranking"]["vibration"][0], "T4");
    assert_eq!(body["ranking"]["noise"][0], "T4");
    // ΔTVI is the difference of the TVIs.
    for v in vehicles {
        let delta = v["tvi"]["vibration_db"].as_f64().unwrap()
            - t1["tvi"]["vibration_db"].as_f64().unwrap();
        assert!(approx(&v["delta_tvi"]["vibration_db"], delta));
    }
}

// One flat force density of L dB over the range and the profile's own W_F: the TVI is the energetic
// sum of L + W_F over the range, computed independently here from GET /profiles/nominal.
#[tokio::test]
async fn tvi_is_the_energetic_sum_of_the_weighted_force_density() {
    let app = spawn_app().await;
    let profile: Value = app.get("/profiles/nominal").await.json().await.unwrap();
    let sum = |field: &str, level: f64| {
        let power: f64 = profile["bands"]
            .as_array()
            .unwrap()
            .iter()
            .filter_map(|b| b[field].as_f64())
            .map(|w| 10f64.powf((level + w) / 10.0))
            .sum();
        10.0 * power.log10()
    };
    let body: Value = app
        .post_tvi(&json!({"vehicles": [vehicle("A", 40.0)]}))
        .await
        .json()
        .await
        .unwrap();
    let tvi = &body["vehicles"][0]["tvi"];
    assert!(
        (tvi["vibration_db"].as_f64().unwrap() - sum("vibration_weighting_db", 40.0)).abs() < 1e-9
    );
    assert!((tvi["noise_dba"].as_f64().unwrap() - sum("noise_weighting_db", 40.0)).abs() < 1e-9);
}

#[tokio::test]
async fn inline_weighting_is_used_and_named_custom() {
    let app = spawn_app().await;
    // W_F,1 = 0 dB on two bands: TVI_1 = L_F + 3.01 dB for a flat L_F.
    let request = json!({
        "vehicles": [vehicle("A", 50.0), vehicle("B", 52.0)],
        "weighting": {
            "vibration": {"frequencies_hz": [10, 12.5], "levels_db": [0.0, 0.0]},
            "noise": {"frequencies_hz": [63], "levels_db": [-10.0], "reference": "2e-5 Pa/(N/m^0.5)"}
        }
    });
    let body: Value = app.post_tvi(&request).await.json().await.unwrap();
    assert_eq!(body["profile"], json!({"id": "custom"}));
    let a = &body["vehicles"][0];
    assert!(approx(
        &a["tvi"]["vibration_db"],
        50.0 + 10.0 * 2f64.log10()
    ));
    assert!(approx(&a["tvi"]["noise_dba"], 40.0));
    assert_eq!(a["bands"]["vibration"], json!([10.0, 12.5]));
    let b = &body["vehicles"][1];
    assert!(approx(&b["delta_tvi"]["vibration_db"], 2.0));
    assert_eq!(
        b["class"],
        json!({"vibration": "higher", "noise": "higher"})
    );
}

#[tokio::test]
async fn references_are_converted_on_the_way_in() {
    let app = spawn_app().await;
    // The same force density in N/m^0.5 and in lbf/in^0.5 (1 lbf/in^0.5 = 27.911 N/m^0.5).
    let offset = 20.0 * (4.448_221_615_260_5_f64 / 0.0254f64.sqrt()).log10();
    let imperial = json!({"id": "B", "force_density": {
        "frequencies_hz": &LABELS_HZ[..25], "levels_db": vec![40.0 - offset; 25], "reference": "1 lbf/in^0.5"}});
    // And from measurements in VdB and FTA units: L_v re 1 uin/s, TM_L re 1 (uin/s)/(lbf/in^0.5).
    let velocity_vdb = 40.0 - 20.0 * 5e-8f64.log10() - 140.0 + 20.0 * (5e-8f64 / 2.54e-8).log10();
    let mobility_fta = -140.0 - 20.0 * (2.54e-8 / (4.448_221_615_260_5 / 0.0254f64.sqrt())).log10();
    let measured = json!({"id": "C", "measurements": [{
        "velocity_level": {"frequencies_hz": &LABELS_HZ[..25], "levels_db": vec![velocity_vdb; 25], "reference": "1 uin/s"},
        "transfer_mobility": {"frequencies_hz": &LABELS_HZ[..25], "levels_db": vec![mobility_fta; 25], "reference": "1 (uin/s)/(lbf/in^0.5)"},
        "distance_m": 16}]});
    let body: Value = app
        .post_tvi(&json!({"vehicles": [vehicle("A", 40.0), imperial, measured]}))
        .await
        .json()
        .await
        .unwrap();
    for v in &body["vehicles"].as_array().unwrap()[1..] {
        assert!(
            v["delta_tvi"]["vibration_db"].as_f64().unwrap().abs() < 1e-3,
            "{v}"
        );
        assert!(
            v["delta_tvi"]["noise_db"].as_f64().unwrap().abs() < 1e-3,
            "{v}"
        );
        assert_eq!(v["rank"]["vibration"], 1, "equal TVIs share rank 1");
    }
}

#[tokio::test]
async fn measurements_are_averaged_arithmetically_or_energetically() {
    let app = spawn_app().await;
    let measurement =
        |lv: f64| json!({"velocity_level": flat(lv, 25), "transfer_mobility": flat(-140.0, 25)});
    let request = |mean: &str| json!({"vehicles": [{"id": "A", "measurements": [measurement(60.0), measurement(70.0)]}], "mean": mean});
    let arithmetic: Value = app
        .post_tvi(&request("arithmetic"))
        .await
        .json()
        .await
        .unwrap();
    let energetic: Value = app
        .post_tvi(&request("energetic"))
        .await
        .json()
        .await
        .unwrap();
    let lf = |body: &Value| {
        body["vehicles"][0]["force_density"]["levels_db"][0]
            .as_f64()
            .unwrap()
    };
    assert!((lf(&arithmetic) - (65.0 + 140.0 - 146.0206)).abs() < 1e-3);
    assert!((lf(&energetic) - (67.4036 + 140.0 - 146.0206)).abs() < 1e-3);
    assert_eq!(energetic["mean"], "energetic");
}

#[tokio::test]
async fn common_policy_sums_over_shared_bands_and_says_which_were_left_out() {
    let app = spawn_app().await;
    let request = json!({
        "vehicles": [vehicle("A", 40.0), {"id": "B", "force_density": flat(40.0, 12)}],
        "band_policy": "common"
    });
    let body: Value = app.post_tvi(&request).await.json().await.unwrap();
    assert_eq!(
        body["bands"]["vibration"]["used_hz"]
            .as_array()
            .unwrap()
            .len(),
        12
    );
    assert_eq!(
        body["bands"]["vibration"]["left_out_hz"]
            .as_array()
            .unwrap()
            .len(),
        8
    );
    assert_eq!(
        body["bands"]["noise"]["left_out_hz"]
            .as_array()
            .unwrap()
            .len(),
        13
    );
    assert!(approx(
        &body["vehicles"][1]["delta_tvi"]["vibration_db"],
        0.0
    ));
}

#[tokio::test]
async fn unpaired_bands_are_warned_about_not_silently_dropped() {
    let app = spawn_app().await;
    let request = json!({
        "vehicles": [{"id": "A", "measurements": [{"velocity_level": flat(60.0, 26), "transfer_mobility": flat(-140.0, 25)}]}]
    });
    let body: Value = app.post_tvi(&request).await.json().await.unwrap();
    let warnings = body["vehicles"][0]["warnings"].as_array().unwrap();
    assert_eq!(warnings.len(), 1);
    assert_eq!(warnings[0]["code"], "unpaired_bands");
    assert_eq!(
        warnings[0]["pointer"],
        "/vehicles/0/measurements/0/velocity_level"
    );
    assert_eq!(warnings[0]["bands_hz"], json!([315.0]));
}

#[tokio::test]
async fn ties_share_a_rank_and_thresholds_can_be_set() {
    let app = spawn_app().await;
    let request = json!({
        "vehicles": [vehicle("A", 50.0), vehicle("B", 48.0), vehicle("C", 50.0), vehicle("D", 52.5)],
        "reference_vehicle": "C",
        "thresholds_db": {"vibration": 2.5, "noise": 2.0}
    });
    let body: Value = app.post_tvi(&request).await.json().await.unwrap();
    let ranks: Vec<u64> = body["vehicles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v["rank"]["vibration"].as_u64().unwrap())
        .collect();
    assert_eq!(ranks, vec![2, 1, 2, 4]);
    assert_eq!(body["ranking"]["vibration"], json!(["B", "A", "C", "D"]));
    assert_eq!(body["reference_vehicle"], "C");
    let classes: Vec<&str> = body["vehicles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v["class"]["vibration"].as_str().unwrap())
        .collect();
    assert_eq!(
        classes,
        vec!["comparable", "comparable", "reference", "higher"]
    );
    assert_eq!(
        body["thresholds_db"],
        json!({"vibration": 2.5, "noise": 2.0})
    );
}

#[tokio::test]
async fn exact_centre_frequencies_name_the_same_bands_as_labels() {
    let app = spawn_app().await;
    let exact: Vec<f64> = (0..25).map(|n| 10f64.powf(f64::from(n) / 10.0)).collect();
    let request = json!({"vehicles": [vehicle("A", 40.0), {"id": "B", "force_density": {"frequencies_hz": exact, "levels_db": vec![40.0; 25]}}]});
    let body: Value = app.post_tvi(&request).await.json().await.unwrap();
    assert!(approx(&body["vehicles"][1]["delta_tvi"]["noise_db"], 0.0));
}

#[tokio::test]
async fn detail_sizes_the_answer_in_the_body_or_the_query() {
    let app = crate::helpers::spawn_app().await;
    let request = crate::helpers::example_request();
    let full: serde_json::Value = app.post_tvi(&request).await.json().await.unwrap();
    assert_eq!(full["detail"], "full");
    assert!(full["vehicles"][0]["force_density_statistics"].is_array());

    let mut standard_request = request.clone();
    standard_request["detail"] = "standard".into();
    let standard: serde_json::Value = app.post_tvi(&standard_request).await.json().await.unwrap();
    assert_eq!(standard["detail"], "standard");
    assert!(
        standard["vehicles"][0]
            .get("force_density_statistics")
            .is_none()
    );
    // Everything else is the full answer's.
    let mut stripped = full.clone();
    stripped["detail"] = "standard".into();
    for v in stripped["vehicles"].as_array_mut().unwrap() {
        v.as_object_mut()
            .unwrap()
            .remove("force_density_statistics");
    }
    assert_eq!(standard, stripped);

    let summary: serde_json::Value = app
        .client
        .post(app.url("/tvi?detail=summary"))
        .json(&request)
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(summary["detail"], "summary");
    let mut keys: Vec<&str> = summary
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    keys.sort();
    assert_eq!(
        keys,
        [
            "detail",
            "profile",
            "ranking",
            "reference_vehicle",
            "vehicles"
        ]
    );
    for (s, f) in summary["vehicles"]
        .as_array()
        .unwrap()
        .iter()
        .zip(full["vehicles"].as_array().unwrap())
    {
        assert_eq!(s["tvi"]["vibration_db"], f["tvi"]["vibration_db"]);
        assert_eq!(s["delta_tvi"]["noise_db"], f["delta_tvi"]["noise_db"]);
        assert_eq!(s["class"], f["class"]);
        assert_eq!(s["rank"], f["rank"]);
        assert!(s.get("force_density").is_none());
    }
    assert_eq!(summary["ranking"], full["ranking"]);

    // Body and query must agree; an unknown value or parameter is a 400.
    let conflict = app
        .client
        .post(app.url("/tvi?detail=summary"))
        .json(&standard_request)
        .send()
        .await
        .unwrap();
    let problem = crate::helpers::problem(conflict, 422).await;
    assert_eq!(crate::helpers::pointers(&problem), vec!["/detail"]);
    for query in ["detail=everything", "verbose=1"] {
        let bad = app
            .client
            .post(app.url(&format!("/tvi?{query}")))
            .json(&request)
            .send()
            .await
            .unwrap();
        crate::helpers::problem(bad, 400).await;
    }
}

/// 200 vehicles: an answer of several times 64 KiB, above the 32 KiB from which answers are
/// compressed.
fn two_hundred_vehicles() -> serde_json::Value {
    let vehicles: Vec<serde_json::Value> = (0..200)
        .map(|i| crate::helpers::vehicle(&format!("V{i}"), 50.0 + (i % 9) as f64))
        .collect();
    serde_json::json!({"vehicles": vehicles})
}

#[tokio::test]
async fn answers_are_compressed_as_the_client_accepts_gzip_br_or_zstd() {
    use std::io::Read;
    let app = crate::helpers::spawn_app().await;
    let request = two_hundred_vehicles();
    // A client that names no encoding gets the answer as it is, and is told that another
    // client may get it compressed (RFC 9110 §12.5.5), as a compressed answer says too.
    let plain = app.post_tvi(&request).await;
    assert!(plain.headers().get("content-encoding").is_none());
    assert_eq!(plain.headers()["vary"], "accept-encoding");
    let plain = plain.bytes().await.unwrap();
    for encoding in ["gzip", "br", "zstd"] {
        let compressed = app
            .client
            .post(app.url("/tvi"))
            .header("accept-encoding", encoding)
            .json(&request)
            .send()
            .await
            .unwrap();
        assert_eq!(compressed.headers()["content-encoding"], encoding);
        assert_eq!(compressed.headers()["vary"], "accept-encoding");
        let bytes = compressed.bytes().await.unwrap();
        assert!(
            bytes.len() * 3 < plain.len(),
            "{encoding}: {} vs {}",
            bytes.len(),
            plain.len()
        );
        let mut decoded = Vec::new();
        match encoding {
            "gzip" => {
                flate2::read::GzDecoder::new(&bytes[..])
                    .read_to_end(&mut decoded)
                    .unwrap();
            }
            "br" => {
                brotli::Decompressor::new(&bytes[..], 4096)
                    .read_to_end(&mut decoded)
                    .unwrap();
            }
            _ => decoded = zstd::decode_all(&bytes[..]).unwrap(),
        }
        assert_eq!(decoded, plain, "{encoding}");
    }
    // A small answer is sent as it is, to every client alike: it does not vary.
    let small = app
        .client
        .post(app.url("/tvi"))
        .header("accept-encoding", "gzip, br, zstd")
        .json(&crate::helpers::example_request())
        .send()
        .await
        .unwrap();
    assert!(small.headers().get("content-encoding").is_none());
    assert!(small.headers().get("vary").is_none());
    let small = app.post_tvi(&crate::helpers::example_request()).await;
    assert!(small.headers().get("vary").is_none());
}

#[tokio::test]
async fn a_long_answer_is_streamed_and_is_the_same_bytes_as_computed_whole() {
    let app = crate::helpers::spawn_app().await;
    // 2,500 copies of the README's second vehicle: an answer of about 9 MB, above the 8 MiB up
    // to which answers are sent whole.
    let example = crate::helpers::example_request();
    let vehicles: Vec<serde_json::Value> = (0..2_500)
        .map(|i| {
            let mut vehicle = example["vehicles"][1].clone();
            vehicle["id"] = format!("V{i}").into();
            vehicle
        })
        .collect();
    let request = serde_json::json!({"vehicles": vehicles});
    let response = app.post_tvi(&request).await;
    assert_eq!(response.status(), 200);
    // Streamed: no length known up front (chunked), unlike a shorter answer.
    assert!(response.headers().get("content-length").is_none());
    let streamed = response.bytes().await.unwrap();
    let catalogue = crate::helpers::catalogue();
    let cache = tvi_service::machinery::model_cache::ModelCache::default();
    let whole = tvi_service::api::tvi::compute::compute_json(
        &serde_json::to_vec(&request).unwrap(),
        tvi_service::api::model_runs::ProfileSources {
            catalogue: &catalogue,
            model_cache: &cache,
            model_budget: &tvi_service::machinery::model_budget::ModelBudget::unlimited(),
        },
        tvi_service::api::http::limits::RequestLimits::default(),
    )
    .unwrap();
    assert!(
        whole.len() > tvi_service::machinery::streamed_answer::WHOLE_UP_TO_BYTES,
        "{} bytes",
        whole.len()
    );
    assert_eq!(streamed.as_ref(), whole.as_slice());
    let shorter = app.post_tvi(&two_hundred_vehicles()).await;
    assert!(shorter.headers().get("content-length").is_some());
}

#[tokio::test]
async fn the_readmes_quick_start_output_is_current() {
    // The README shows what its first curl | jq command prints: TVI_1 and TVI_2 rounded to
    // 0.1 dB, classes and ranks of the six example vehicles.
    let block = crate::helpers::doc("README.md")
        .split("<!-- quick-start output: checked by tests/api/tvi.rs -->\n```text\n")
        .nth(1)
        .and_then(|rest| rest.split("```").next())
        .expect("the README's quick-start output block");
    let app = crate::helpers::spawn_app().await;
    let answer: serde_json::Value = app
        .post_tvi(&crate::helpers::example_request())
        .await
        .json()
        .await
        .unwrap();
    let round = |v: &serde_json::Value| (v.as_f64().unwrap() * 10.0).round() / 10.0;
    let lines: Vec<serde_json::Value> = answer["vehicles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| {
            serde_json::json!({"id": v["id"], "tvi": [round(&v["tvi"]["vibration_db"]), round(&v["tvi"]["noise_dba"])],
                "class": v["class"], "rank": v["rank"]})
        })
        .collect();
    let shown: Vec<serde_json::Value> = block
        .lines()
        .map(|line| serde_json::from_str(line).unwrap())
        .collect();
    assert_eq!(shown.len(), lines.len());
    for (shown, computed) in shown.iter().zip(&lines) {
        for field in ["id", "class", "rank"] {
            assert_eq!(
                shown[field], computed[field],
                "{field} of {}",
                computed["id"]
            );
        }
        // jq prints 45.0 as 45: compare the numbers, not their spelling.
        for i in 0..2 {
            assert_eq!(
                shown["tvi"][i].as_f64(),
                computed["tvi"][i].as_f64(),
                "{}",
                computed["id"]
            );
        }
    }
}
