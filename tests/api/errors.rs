//! Every kind of bad input answers problem+json pointing at the offending field; none answers 500.

use serde_json::{Value, json};
use tvi_service::startup::configuration::ServeSettings;

use crate::helpers::{
    assert_no_stray_nulls, flat, pointers, problem, spawn_app, spawn_app_with, vehicle,
};

async fn invalid(body: Value) -> Value {
    let app = spawn_app().await;
    problem(app.post_tvi(&body).await, 422).await
}

#[tokio::test]
async fn malformed_json_is_400() {
    let app = spawn_app().await;
    let response = app
        .client
        .post(app.url("/tvi"))
        .header("content-type", "application/json")
        .body("{\"vehicles\": [")
        .send()
        .await
        .unwrap();
    let body = problem(response, 400).await;
    assert_eq!(body["type"], "/problems/malformed-json");
}

#[tokio::test]
async fn wrong_types_and_unknown_fields_are_400_with_a_pointer() {
    let app = spawn_app().await;
    let body = problem(
        app.post_tvi(&json!({"vehicles": [{"id": "A", "force_density": {"frequencies_hz": [10], "levels_db": ["loud"]}}]}))
            .await,
        400,
    )
    .await;
    assert_eq!(
        pointers(&body),
        vec!["/vehicles/0/force_density/levels_db/0"]
    );
    let body = problem(
        app.post_tvi(&json!({"vehicles": [], "band_polcy": "common"}))
            .await,
        400,
    )
    .await;
    assert_eq!(body["type"], "/problems/wrong-type");
    assert!(body["detail"].as_str().unwrap().contains("band_polcy"));
    let body = problem(
        app.post_tvi(&json!({"vehicles": [], "band_policy": "lenient"}))
            .await,
        400,
    )
    .await;
    assert_eq!(pointers(&body), vec!["/band_policy"]);
}

#[tokio::test]
async fn a_body_over_the_limit_is_413() {
    let app = spawn_app_with(ServeSettings {
        max_body_bytes: 1024,
        ..ServeSettings::default()
    })
    .await;
    let vehicles: Vec<Value> = (0..20).map(|i| vehicle(&format!("V{i}"), 40.0)).collect();
    let body = problem(app.post_tvi(&json!({"vehicles": vehicles})).await, 413).await;
    let detail = body["detail"].as_str().unwrap();
    // The limit and the setting that raises it, as a flag and as a variable.
    assert!(
        detail.contains("1024")
            && detail.contains("--max-body-bytes")
            && detail.contains("TVI_MAX_BODY_BYTES"),
        "{detail}"
    );
}

#[tokio::test]
async fn a_body_that_is_not_json_is_415() {
    let app = spawn_app().await;
    let response = app
        .client
        .post(app.url("/tvi"))
        .header("content-type", "text/plain")
        .body("{}")
        .send()
        .await
        .unwrap();
    problem(response, 415).await;
    let response = app
        .client
        .post(app.url("/tvi"))
        .body("{}")
        .send()
        .await
        .unwrap();
    problem(response, 415).await;
}

#[tokio::test]
async fn a_frequency_that_is_not_a_band_is_422_at_its_index() {
    let body = invalid(json!({"vehicles": [vehicle("A", 40.0), {"id": "B", "measurements": [
        {"velocity_level": {"frequencies_hz": [10, 11, 12.5, 400], "levels_db": [1, 2, 3, 4]}, "transfer_mobility": flat(-140.0, 25)}]}]}))
    .await;
    assert_eq!(
        pointers(&body),
        vec![
            "/vehicles/1/measurements/0/velocity_level/frequencies_hz/1",
            "/vehicles/1/measurements/0/velocity_level/frequencies_hz/3"
        ]
    );
    assert!(
        body["errors"][0]["detail"]
            .as_str()
            .unwrap()
            .contains("not a one-third-octave band")
    );
    // The closest valid value, in the field's words.
    assert!(
        body["errors"][1]["detail"]
            .as_str()
            .unwrap()
            .contains("400 Hz is a one-third-octave band outside the service's range 1–315 Hz (nearest served band: 315 Hz)"),
        "{body}"
    );
}

/// A spectrum of 1–315 Hz written in kHz is one wrong unit: said once, with the frequencies in
/// Hz, in a JSON body and in a CSV one, not once for each of its 25 bands.
#[tokio::test]
async fn a_spectrum_in_khz_is_said_once() {
    let bands: Vec<f64> = [
        1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5,
        40.0, 50.0, 63.0, 80.0, 100.0, 125.0, 160.0, 200.0, 250.0, 315.0,
    ]
    .to_vec();
    let khz: Vec<f64> = bands.iter().map(|f| f / 1e3).collect();
    let levels = vec![60.0; khz.len()];
    let body = invalid(json!({"vehicles": [vehicle("A", 40.0),
        {"id": "B", "force_density": {"frequencies_hz": khz, "levels_db": levels}}]}))
    .await;
    assert_eq!(
        pointers(&body),
        ["/vehicles/1/force_density/frequencies_hz"]
    );
    let detail = body["errors"][0]["detail"].as_str().unwrap();
    assert!(
        detail.contains("kHz: give them in Hz (1–315 Hz)"),
        "{detail}"
    );

    let app = spawn_app().await;
    let mut csv = String::from("vehicle_id,source,measurement,frequency_hz,level_db\n");
    for f in &khz {
        csv.push_str(&format!("B,force_density,,{f},60\n"));
    }
    for query in ["", "?outside_bands=ignore"] {
        let response = app
            .client
            .post(app.url(&format!("/tvi{query}")))
            .header("content-type", "text/csv")
            .body(csv.clone())
            .send()
            .await
            .unwrap();
        let body = problem(response, 422).await;
        assert_eq!(pointers(&body), ["/csv/line/2/frequency_hz"], "{query}");
        assert!(
            body["errors"][0]["detail"]
                .as_str()
                .unwrap()
                .contains("in kHz")
        );
    }
}

#[tokio::test]
async fn a_band_listed_twice_is_422() {
    let body = invalid(json!({"vehicles": [{"id": "A", "force_density": {"frequencies_hz": [10, 12.5, 10.0], "levels_db": [1, 2, 3]}}]})).await;
    assert_eq!(
        pointers(&body),
        vec!["/vehicles/0/force_density/frequencies_hz/2"]
    );
}

#[tokio::test]
async fn arrays_of_different_length_are_422() {
    let body = invalid(json!({"vehicles": [{"id": "A", "force_density": {"frequencies_hz": [10, 12.5], "levels_db": [1]}}]})).await;
    assert_eq!(pointers(&body), vec!["/vehicles/0/force_density/levels_db"]);
}

#[tokio::test]
async fn an_unknown_reference_is_422() {
    let body = invalid(json!({"vehicles": [{"id": "A", "measurements": [
        {"velocity_level": {"frequencies_hz": [10], "levels_db": [1], "reference": "1 m/s"}, "transfer_mobility": flat(-140.0, 1)}]}]}))
    .await;
    assert_eq!(
        pointers(&body),
        vec!["/vehicles/0/measurements/0/velocity_level/reference"]
    );
    assert!(
        body["errors"][0]["detail"]
            .as_str()
            .unwrap()
            .contains("\"5e-8 m/s\"")
    );
}

#[tokio::test]
async fn duplicate_and_unknown_vehicle_ids_are_422() {
    let body = invalid(
        json!({"vehicles": [vehicle("A", 40.0), vehicle("A", 41.0)], "reference_vehicle": "Z"}),
    )
    .await;
    assert_eq!(
        pointers(&body),
        vec!["/vehicles/1/id", "/reference_vehicle"]
    );
}

#[tokio::test]
async fn a_vehicle_needs_exactly_one_source() {
    let both = json!({"id": "A", "force_density": flat(40.0, 25), "measurements": [
        {"velocity_level": flat(60.0, 25), "transfer_mobility": flat(-140.0, 25)}]});
    let body =
        invalid(json!({"vehicles": [both, {"id": "B"}, {"id": "C", "measurements": []}]})).await;
    assert_eq!(
        pointers(&body),
        vec!["/vehicles/0", "/vehicles/1", "/vehicles/2/measurements"]
    );
}

#[tokio::test]
async fn profile_and_weighting_are_alternatives_and_profiles_must_exist() {
    let weighting = json!({"vibration": flat(0.0, 3), "noise": flat(0.0, 3)});
    let body = invalid(
        json!({"vehicles": [vehicle("A", 40.0)], "profile": "nominal", "weighting": weighting}),
    )
    .await;
    assert_eq!(pointers(&body), vec!["/weighting"]);
    let body = invalid(json!({"vehicles": [vehicle("A", 40.0)], "profile": "nominal@9"})).await;
    assert_eq!(pointers(&body), vec!["/profile"]);
    assert!(
        body["errors"][0]["detail"]
            .as_str()
            .unwrap()
            .contains("nominal@1")
    );
}

#[tokio::test]
async fn strict_policy_lists_the_missing_bands_per_vehicle() {
    let body = invalid(
        json!({"vehicles": [vehicle("A", 40.0), {"id": "B", "force_density": flat(40.0, 20)}]}),
    )
    .await;
    assert_eq!(pointers(&body), vec!["/vehicles/1/force_density"]);
    let detail = body["errors"][0]["detail"].as_str().unwrap();
    assert!(
        detail.contains("noise") && detail.contains("100, 125, 160, 200, 250 Hz"),
        "{detail}"
    );
}

#[tokio::test]
async fn common_policy_with_no_shared_band_is_422() {
    let high = json!({"id": "B", "force_density": {"frequencies_hz": [250], "levels_db": [40]}});
    let low = json!({"id": "A", "force_density": {"frequencies_hz": [1], "levels_db": [40]}});
    let body = invalid(json!({"vehicles": [low, high], "band_policy": "common"})).await;
    assert_eq!(pointers(&body), vec!["/vehicles"]);
}

#[tokio::test]
async fn levels_beyond_the_physical_range_are_422_so_no_result_overflows() {
    // ±1e308 dB would overflow L_v − TM_L and the spread of TVIs: refused at the field.
    let huge = json!({"frequencies_hz": [1], "levels_db": [1e308]});
    let tiny = json!({"frequencies_hz": [1, 10], "levels_db": [-20.0, -1001.0]});
    let body = invalid(json!({
        "vehicles": [{"id": "A", "measurements": [{"velocity_level": huge, "transfer_mobility": tiny}]}],
        "band_policy": "common"
    }))
    .await;
    assert_eq!(
        pointers(&body),
        vec![
            "/vehicles/0/measurements/0/velocity_level/levels_db/0",
            "/vehicles/0/measurements/0/transfer_mobility/levels_db/1"
        ]
    );
    // At the edge of the range every number stays finite.
    let body: Value = spawn_app()
        .await
        .post_tvi(&json!({
            "vehicles": [
                {"id": "A", "measurements": [
                    {"velocity_level": {"frequencies_hz": [1], "levels_db": [1000.0]}, "transfer_mobility": {"frequencies_hz": [1], "levels_db": [-1000.0]}},
                    {"velocity_level": {"frequencies_hz": [1], "levels_db": [-1000.0]}, "transfer_mobility": {"frequencies_hz": [1], "levels_db": [1000.0]}}]},
                {"id": "B", "force_density": {"frequencies_hz": [1], "levels_db": [-1000.0]}}],
            "weighting": {"vibration": {"frequencies_hz": [1], "levels_db": [1000.0]}, "noise": {"frequencies_hz": [1], "levels_db": [-1000.0]}},
            "band_policy": "common",
            // The numbers' own limits, past the plausible ranges: computed with warnings.
            "plausibility": "warn"
        }))
        .await
        .json()
        .await
        .unwrap();
    assert_no_stray_nulls(&body);
    assert!(
        body["vehicles"][0]["tvi"]["vibration_std_db"]
            .as_f64()
            .unwrap()
            .is_finite()
    );
}

#[tokio::test]
async fn bad_thresholds_and_distances_are_422() {
    let body = invalid(json!({
        "vehicles": [{"id": "A", "measurements": [{"velocity_level": flat(60.0, 25), "transfer_mobility": flat(-140.0, 25), "distance_m": -3}]}],
        "thresholds_db": {"vibration": 0, "noise": -1}
    }))
    .await;
    assert_eq!(
        pointers(&body),
        vec![
            "/vehicles/0/measurements/0/distance_m",
            "/thresholds_db/vibration",
            "/thresholds_db/noise"
        ]
    );
}

#[tokio::test]
async fn unknown_routes_and_methods_are_problems_too() {
    let app = spawn_app().await;
    problem(app.get("/nowhere").await, 404).await;
    problem(app.get("/tvi").await, 405).await;
    problem(app.get("/profiles/unknown").await, 404).await;
}

// A generated sweep of hostile variations of valid requests — given force densities and
// measurements, both band policies, profile and inline weighting, levels up to ±f64::MAX whose
// sums overflow: whatever the input, the answer is 200 or a 4xx problem, and a 200 never holds a
// null outside the documented nullable fields, nor a non-number where a number belongs.
#[tokio::test]
async fn hostile_variations_never_answer_500_or_null_numbers() {
    let app = spawn_app().await;
    let levels = [
        0.0,
        -1e300,
        1e300,
        1e-300,
        3000.0,
        -3000.0,
        f64::MAX,
        f64::MIN,
    ];
    let frequencies = [0.0, -1.0, 1e-300, 1e300, 0.99, 1.0, 315.0, 316.2, 320.0];
    let spectrum = |frequency: f64, level: f64| json!({"frequencies_hz": [frequency, 10.0], "levels_db": [level, level]});
    let mut statuses = std::collections::BTreeMap::new();
    for &level in &levels {
        for &frequency in &frequencies {
            for policy in ["strict", "common"] {
                let requests = [
                    json!({"vehicles": [vehicle("A", 40.0), {"id": "B", "force_density": spectrum(frequency, level)}],
                           "band_policy": policy}),
                    json!({"vehicles": [vehicle("A", level), {"id": "B", "measurements": [
                            {"velocity_level": spectrum(frequency, level), "transfer_mobility": spectrum(frequency, -level)}]}],
                           "band_policy": policy, "mean": "energetic"}),
                    json!({"vehicles": [vehicle("A", level), vehicle("B", -level)],
                           "weighting": {"vibration": spectrum(frequency, level), "noise": spectrum(10.0, level)},
                           "band_policy": policy}),
                ];
                for mut request in requests {
                    // The numbers' own limits are what this sweeps, past the plausible ranges.
                    request["plausibility"] = json!("warn");
                    let response = app.post_tvi(&request).await;
                    let status = response.status().as_u16();
                    let text = response.text().await.unwrap();
                    assert!(
                        status == 200 || (400..500).contains(&status),
                        "{status} for {request}: {text}"
                    );
                    if status == 200 {
                        assert!(!text.contains("NaN") && !text.contains("inf"), "{text}");
                        assert_no_stray_nulls(&serde_json::from_str(&text).unwrap());
                    }
                    *statuses.entry(status).or_insert(0) += 1;
                }
            }
        }
    }
    // The sweep reaches both successes and refusals.
    assert!(
        statuses.contains_key(&200) && statuses.contains_key(&422),
        "{statuses:?}"
    );
}

// With the only worker busy and no queue, a request is refused at once with 503 and Retry-After
// rather than queued.
#[tokio::test]
async fn a_full_worker_queue_answers_503_with_retry_after() {
    let app = spawn_app_with(ServeSettings {
        workers: Some(1),
        queue_capacity: 0,
        ..ServeSettings::default()
    })
    .await;
    let (release, wait) = std::sync::mpsc::channel::<()>();
    let pool = app.state.pool.clone();
    let busy = tokio::spawn(async move { pool.run(move || wait.recv().unwrap()).await });
    while app.state.pool.running_jobs() == 0 {
        tokio::time::sleep(std::time::Duration::from_millis(2)).await;
    }
    let response = app
        .post_tvi(&json!({"vehicles": [vehicle("A", 40.0)]}))
        .await;
    assert_eq!(response.headers()["retry-after"], "1");
    let body = problem(response, 503).await;
    assert_eq!(body["type"], "/problems/overloaded");
    release.send(()).unwrap();
    busy.await.unwrap().unwrap();
    let response = app
        .post_tvi(&json!({"vehicles": [vehicle("A", 40.0)]}))
        .await;
    assert_eq!(response.status(), 200);
}

#[tokio::test]
async fn undecodable_path_parameters_are_problems() {
    let app = spawn_app().await;
    problem(app.get("/profiles/%FF").await, 404).await;
    problem(app.get("/problems/%C3%28").await, 404).await;
}

#[tokio::test]
async fn requests_over_the_vehicle_or_measurement_limits_are_422() {
    let app = spawn_app_with(ServeSettings {
        batch: tvi_service::startup::configuration::BatchLimits {
            max_vehicles: 2,
            max_measurements: 3,
            ..Default::default()
        },
        ..ServeSettings::default()
    })
    .await;
    let three = json!({"vehicles": [vehicle("A", 40.0), vehicle("B", 40.0), vehicle("C", 40.0)]});
    let body = problem(app.post_tvi(&three).await, 422).await;
    assert_eq!(pointers(&body), vec!["/vehicles"]);
    assert!(body["detail"].as_str().unwrap().contains("--max-vehicles"));
    let m = json!({"velocity_level": flat(60.0, 25), "transfer_mobility": flat(-140.0, 25)});
    let four = json!({"vehicles": [{"id": "A", "measurements": [m, m, m, m]}]});
    let body = problem(app.post_tvi(&four).await, 422).await;
    assert!(
        body["detail"]
            .as_str()
            .unwrap()
            .contains("--max-measurements")
    );
}

// Found by cargo-fuzz: measurements whose force densities spread over ±1e300 dB made the Welch
// degrees of freedom NaN and the t quantile panic (a 500). Now no interval, with the reason.
#[tokio::test]
async fn the_fuzzers_huge_spread_body_is_answered_without_a_server_error() {
    let app = spawn_app().await;
    let response = app
        .client
        .post(app.url("/tvi"))
        .header("content-type", "application/json")
        .body(include_str!("../fixtures/fuzz-crash-huge-spread.json"))
        .send()
        .await
        .unwrap();
    let status = response.status().as_u16();
    let text = response.text().await.unwrap();
    assert!(status < 500, "{status}: {text}");
    assert!(!text.contains("NaN") && !text.contains("inf"));
}

// A body that trickles in holds a queue place only for the body-read timeout, then gets 408.
#[tokio::test]
async fn a_body_that_does_not_arrive_in_time_is_408() {
    use tokio::io::{AsyncReadExt, AsyncWriteExt};
    let app = spawn_app_with(ServeSettings {
        body_read_timeout_seconds: 0.3,
        ..ServeSettings::default()
    })
    .await;
    let mut stream = tokio::net::TcpStream::connect(app.address).await.unwrap();
    stream
        .write_all(b"POST /tvi HTTP/1.1\r\nHost: t\r\nContent-Type: application/json\r\nContent-Length: 100\r\nConnection: close\r\n\r\n{\"vehi")
        .await
        .unwrap();
    let mut response = String::new();
    tokio::time::timeout(
        std::time::Duration::from_secs(5),
        stream.read_to_string(&mut response),
    )
    .await
    .expect("answered before the client gave up")
    .unwrap();
    assert!(response.starts_with("HTTP/1.1 408"), "{response}");
    assert!(response.contains("/problems/slow-body"));
    assert_eq!(
        app.state.pool.queue_depth() + app.state.pool.running_jobs(),
        0,
        "the place was given back"
    );
}

/// A run of this many digits is a number nobody reads.
fn has_unreadable_number(text: &str) -> bool {
    text.split(|c: char| !c.is_ascii_digit())
        .any(|digits| digits.len() > 20)
}

// Numbers are echoed as 1e308, not as 309 digits.
#[tokio::test]
async fn numbers_in_problems_are_readable() {
    let app = spawn_app().await;
    let huge = json!({"frequencies_hz": [1], "levels_db": [1e308]});
    let body = problem(
        app.post_tvi(&json!({"vehicles": [{"id": "A", "force_density": huge}]}))
            .await,
        422,
    )
    .await;
    let detail = body["errors"][0]["detail"].as_str().unwrap();
    assert!(detail.contains("1e308"), "{detail}");
    let text = body.to_string();
    assert!(!has_unreadable_number(&text), "{text}");
    // Frequencies, distances and thresholds alike.
    let body = problem(
        app.post_tvi(&json!({
            "vehicles": [{"id": "A", "measurements": [{"velocity_level": {"frequencies_hz": [1e300], "levels_db": [1]},
                "transfer_mobility": flat(-140.0, 25), "distance_m": -1e300}]}],
            "thresholds_db": {"vibration": -1e-300, "noise": 1.0}
        }))
        .await,
        422,
    )
    .await;
    let text = body.to_string();
    assert!(!has_unreadable_number(&text), "{text}");
    assert!(text.contains("1e300") && text.contains("-1e-300"), "{text}");
}

// Query options are pointed at like body fields: an unknown name lists the known ones, a bad
// value the allowed values.
#[tokio::test]
async fn misspelled_query_options_point_at_the_parameter_and_say_what_it_takes() {
    let app = spawn_app().await;
    let post = |query: &'static str| {
        app.client
            .post(app.url(&format!("/tvi{query}")))
            .json(&crate::helpers::example_request())
            .send()
    };
    let unknown = problem(post("?band_policey=common").await.unwrap(), 400).await;
    assert_eq!(pointers(&unknown), ["/query/band_policey"]);
    let detail = unknown["errors"][0]["detail"].as_str().unwrap();
    assert!(
        detail.contains("band_policy") && detail.contains("detail"),
        "{detail}"
    );
    let bad_value = problem(post("?detail=sumary").await.unwrap(), 400).await;
    assert_eq!(pointers(&bad_value), ["/query/detail"]);
    let detail = bad_value["errors"][0]["detail"].as_str().unwrap();
    assert!(
        detail.contains("sumary")
            && detail.contains("summary")
            && detail.contains("standard")
            && detail.contains("full"),
        "{detail}"
    );
}

// A CSV table sent as JSON is not "expected value at line 1 column 1": where the route takes
// text/csv the problem says to send that, elsewhere that the body must be JSON and looks like CSV.
#[tokio::test]
async fn a_csv_body_sent_as_json_is_told_to_come_as_text_csv() {
    let app = spawn_app().await;
    let csv = include_str!("../../examples/tvi-request.csv");
    let send = |path: &'static str| {
        app.client
            .post(app.url(path))
            .header("content-type", "application/json")
            .body(csv)
            .send()
    };
    let body = problem(send("/tvi").await.unwrap(), 400).await;
    let detail = body["detail"].as_str().unwrap();
    assert!(
        detail.contains("looks like CSV") && detail.contains("Content-Type: text/csv"),
        "{detail}"
    );
    assert!(detail.contains("vehicle_id,source"), "{detail}");
    let body = problem(send("/levels").await.unwrap(), 400).await;
    let detail = body["detail"].as_str().unwrap();
    assert!(
        detail.contains("must be JSON") && detail.contains("looks like CSV"),
        "{detail}"
    );
    assert!(!detail.contains("text/csv"), "{detail}");
}

// 406 names the types an operation answers in, whatever was asked for.
#[tokio::test]
async fn unsupported_accept_values_are_406_naming_the_types() {
    let app = spawn_app().await;
    let levels = app
        .client
        .post(app.url("/levels"))
        .header("accept", "image/svg+xml")
        .json(&json!({"vehicles": [], "situations": []}))
        .send()
        .await
        .unwrap();
    let body = problem(levels, 406).await;
    assert!(
        body["detail"]
            .as_str()
            .unwrap()
            .contains("application/json"),
        "{body}"
    );
    let tvi = app
        .client
        .post(app.url("/tvi"))
        .header("accept", "image/png")
        .json(&crate::helpers::example_request())
        .send()
        .await
        .unwrap();
    let detail = problem(tvi, 406).await["detail"].to_string();
    for offered in ["application/json", "text/csv", "image/svg+xml"] {
        assert!(detail.contains(offered), "{detail}");
    }
    let profile = app
        .client
        .get(app.url("/profiles/nominal"))
        .header("accept", "text/csv")
        .send()
        .await
        .unwrap();
    let detail = problem(profile, 406).await["detail"].to_string();
    assert!(
        detail.contains("application/json") && detail.contains("image/svg+xml"),
        "{detail}"
    );
}

// RFC 9110 §15.5.6: a 405 sends Allow, and the problem names the allowed method.
#[tokio::test]
async fn a_405_names_the_allowed_method_and_sends_allow() {
    let app = spawn_app().await;
    let response = app.get("/tvi").await;
    assert_eq!(response.headers()["allow"], "POST");
    let body = problem(response, 405).await;
    let detail = body["detail"].as_str().unwrap();
    assert!(
        detail.contains("GET") && detail.contains("allows POST"),
        "{detail}"
    );
    let response = app
        .client
        .delete(app.url("/profiles/nominal"))
        .send()
        .await
        .unwrap();
    let allow = response.headers()["allow"].to_str().unwrap().to_string();
    let body = problem(response, 405).await;
    assert!(allow.contains("GET"), "{allow}");
    assert!(
        body["detail"].as_str().unwrap().contains("allows GET"),
        "{body}"
    );
}

/// serde's messages reworded for the author of the request: a number sent as a string, a
/// misspelt option (body or query) with the closest valid one, a NaN with what JSON allows.
#[tokio::test]
async fn type_errors_say_what_to_write() {
    let app = spawn_app().await;
    let vehicles = json!([vehicle("A", 40.0), vehicle("B", 41.0)]);
    let cases = [
        (
            json!({"vehicles": vehicles, "detail": "sumary"}),
            "did you mean `summary`?",
        ),
        (
            json!({"vehicles": vehicles, "thresholds_db": {"vibration": "8.0", "noise": 1.5}}),
            "\"8.0\" is a string: write 8 without the quotes",
        ),
    ];
    for (body, words) in cases {
        let response = app.post_tvi(&body).await;
        let answer: Value = response.json().await.unwrap();
        assert!(
            answer["detail"].as_str().unwrap().contains(words),
            "{words}: {answer}"
        );
    }
    let nan = app
        .client
        .post(app.url("/tvi"))
        .header("content-type", "application/json")
        .body(r#"{"vehicles": [{"id": "A", "force_density": {"frequencies_hz": [10], "levels_db": [NaN]}}]}"#)
        .send()
        .await
        .unwrap();
    let answer: Value = nan.json().await.unwrap();
    assert!(
        answer["detail"]
            .as_str()
            .unwrap()
            .contains("JSON has no NaN"),
        "{answer}"
    );
    let query: Value = app
        .client
        .post(app.url("/tvi?detail=sumary"))
        .json(&json!({"vehicles": vehicles}))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert!(
        query["detail"]
            .as_str()
            .unwrap()
            .contains("did you mean `summary`?"),
        "{query}"
    );
}
