//! `POST /transfer-mobility/predict` and site profiles in `POST /tvi`.

use serde_json::{Value, json};

use crate::helpers::{assert_no_stray_nulls, example, pointers, problem, spawn_app};

async fn post(app: &crate::helpers::TestApp, body: &Value) -> reqwest::Response {
    app.client
        .post(app.url("/transfer-mobility/predict"))
        .json(body)
        .send()
        .await
        .unwrap()
}

fn levels(mobility: &Value) -> Vec<f64> {
    mobility["line_transfer_mobility"]["levels_db"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect()
}

// The example: ballasted track of Table 2 on the medium soil at 8, 16 and 32 m. TM_L falls with
// distance in every band (geometric spreading and damping); the rail receptance comes with every
// frequency computed; the same request again is answered from the cache, identically.
#[tokio::test]
async fn example_site_falls_with_distance_and_is_cached() {
    let app = spawn_app().await;
    let request = example("predict-ballasted");
    let response = post(&app, &request).await;
    assert_eq!(response.status(), 200);
    let first: Value = response.json().await.unwrap();
    assert_no_stray_nulls(&first);
    assert_eq!(first["cached"], false);
    assert_eq!(first["converged"], true);
    let mobilities = first["transfer_mobilities"].as_array().unwrap();
    assert_eq!(mobilities.len(), 3);
    let (near, mid, far) = (
        levels(&mobilities[0]),
        levels(&mobilities[1]),
        levels(&mobilities[2]),
    );
    assert_eq!(near.len(), 25);
    for band in 0..25 {
        assert!(
            near[band] > mid[band] && mid[band] > far[band],
            "band {band}"
        );
    }
    // Five frequencies per band by default.
    assert_eq!(first["track_receptance"].as_array().unwrap().len(), 125);
    let used = &first["parameters_used"];
    assert_eq!(used["track"]["sleeper_mass_kg"], 325.0);
    assert_eq!(used["frequencies_per_band"], 5);
    assert_eq!(used["coupling"], "rigid_strip");

    let again: Value = post(&app, &request).await.json().await.unwrap();
    assert_eq!(again["cached"], true);
    assert_eq!(again["transfer_mobilities"], first["transfer_mobilities"]);
}

// Track `none` at the band centres is the soil-only case of profile v1: the 2.5-D model and the
// Lamb's-problem Hankel integral agree.
#[tokio::test]
async fn bare_ground_reproduces_profile_v1() {
    let app = spawn_app().await;
    let request = json!({"track": {"type": "none"}, "distances_m": [16],
        "bands_hz": [2, 10, 40, 80, 200], "band_averaging": "centre"});
    let body: Value = post(&app, &request).await.json().await.unwrap();
    assert!(body.get("track_receptance").is_none());
    let predicted = levels(&body["transfer_mobilities"][0]);
    let v1: Value = app.get("/profiles/nominal@1").await.json().await.unwrap();
    for (i, hz) in [2.0, 10.0, 40.0, 80.0, 200.0].iter().enumerate() {
        let band = v1["bands"]
            .as_array()
            .unwrap()
            .iter()
            .find(|b| b["frequency_hz"] == *hz)
            .unwrap();
        let expected = band["line_transfer_mobility_db"].as_f64().unwrap();
        assert!(
            (predicted[i] - expected).abs() < 0.05,
            "{hz} Hz: {} vs {expected}",
            predicted[i]
        );
    }
}

#[tokio::test]
async fn a_layered_ground_and_a_slab_track_are_computed() {
    let app = spawn_app().await;
    let body: Value = post(&app, &example("predict-layered"))
        .await
        .json()
        .await
        .unwrap();
    assert_eq!(body["parameters_used"]["track"]["type"], "slab");
    assert_eq!(
        body["parameters_used"]["track"]["fastener_stiffness_n_m"],
        60e6
    );
    assert_eq!(
        body["parameters_used"]["ground"]["layers"][0]["thickness_m"],
        3.0
    );
    assert_eq!(levels(&body["transfer_mobilities"][0]).len(), 10);
    assert_eq!(body["track_receptance"].as_array().unwrap().len(), 10);
}

#[tokio::test]
async fn unphysical_or_misplaced_parameters_point_at_their_fields() {
    let app = spawn_app().await;
    let cases = [
        (
            json!({"track": {"type": "ballasted", "slab_width_m": 3.0}, "distances_m": [16]}),
            "/track/slab_width_m",
        ),
        (
            json!({"track": {"type": "slab", "railpad_loss_factor": -1}, "distances_m": [16]}),
            "/track/railpad_loss_factor",
        ),
        (
            json!({"track": {"railpad_stiffness_n_m": 0}, "distances_m": [16]}),
            "/track/railpad_stiffness_n_m",
        ),
        (json!({"distances_m": [0.5]}), "/distances_m/0"),
        (json!({"distances_m": [16, 16]}), "/distances_m/1"),
        (json!({"distances_m": []}), "/distances_m"),
        (
            json!({"ground": {"damping_ratio": 0}, "distances_m": [16]}),
            "/ground/damping_ratio",
        ),
        (
            json!({"ground": {"p_wave_m_s": 210}, "distances_m": [16]}),
            "/ground/p_wave_m_s",
        ),
        (
            json!({"ground": {"s_wave_m_s": 200, "halfspace": {}}, "distances_m": [16]}),
            "/ground",
        ),
        (
            json!({"ground": {"layers": [{"thickness_m": -1}]}, "distances_m": [16]}),
            "/ground/layers/0/thickness_m",
        ),
        (
            json!({"ground": {"layers": [{"thickness_m": 1, "s_wave_m_s": 60}], "halfspace": {"s_wave_m_s": 400, "p_wave_m_s": 800}}, "distances_m": [16]}),
            "/ground/layers/0/s_wave_m_s",
        ),
        (
            json!({"band_averaging": "centre", "frequencies_per_band": 3, "distances_m": [16]}),
            "/frequencies_per_band",
        ),
        (
            json!({"bands_hz": [10, 10], "distances_m": [16]}),
            "/bands_hz/1",
        ),
        (
            json!({"ground": {"layers": []}, "distances_m": [16]}),
            "/ground/layers",
        ),
        (
            json!({"ground": {"s_wave_m_s": 300, "p_wave_m_s": 9000}, "distances_m": [16]}),
            "/ground/p_wave_m_s",
        ),
        (
            json!({"track": {"type": "none"}, "coupling": "centre", "distances_m": [16]}),
            "/coupling",
        ),
        (
            json!({"track": {"type": "slab"}, "coupling": "ballast_spread", "distances_m": [16]}),
            "/coupling",
        ),
        (
            // A sleeper must reach 0.2 m beyond the rail seats.
            json!({"track": {"type": "ballasted", "rail_seat_spacing_m": 1.5, "sleeper_length_m": 1.6},
                "distances_m": [16]}),
            "/track/sleeper_length_m",
        ),
        (
            json!({"track": {"type": "slab", "load_spread_slope": 0.5}, "distances_m": [16]}),
            "/track/load_spread_slope",
        ),
    ];
    for (body, pointer) in cases {
        let problem = problem(post(&app, &body).await, 422).await;
        assert_eq!(pointers(&problem), vec![pointer.to_string()], "{body}");
    }
    // Unknown fields are a 400 like everywhere else.
    let problem = problem(
        post(&app, &json!({"distances_m": [16], "tracks": {}})).await,
        400,
    )
    .await;
    assert!(problem["detail"].as_str().unwrap().contains("tracks"));
}

// A site given in `POST /tvi` with every default is the nominal v4 situation: the same TVIs.
#[tokio::test]
async fn a_default_site_profile_weights_like_nominal_v4() {
    let app = spawn_app().await;
    let mut request = example("tvi-site");
    let site_response: Value = app.post_tvi(&request).await.json().await.unwrap();
    assert_eq!(site_response["profile"]["id"], "site");
    assert_eq!(site_response["profile"]["version"], 4);
    assert_eq!(
        site_response["profile"]["site"]["vibration_weighting"],
        "wm_curve"
    );
    assert_eq!(site_response["profile"]["site"]["track"]["type"], "slab");
    assert_eq!(
        site_response["profile"]["site"]["ground"]["s_wave_m_s"],
        100.0
    );
    assert_eq!(
        site_response["profile"]["site"]["ground"]["density_kg_m3"],
        1800.0
    );

    // Every default: nominal@4; with `wm_velocity`: nominal@3 (site@2 as it was).
    for (site, profile) in [
        (json!({}), "nominal@4"),
        (json!({"vibration_weighting": "wm_velocity"}), "nominal@3"),
    ] {
        request["site"] = site;
        let default_site: Value = app.post_tvi(&request).await.json().await.unwrap();
        request.as_object_mut().unwrap().remove("site");
        request["profile"] = json!(profile);
        let nominal: Value = app.post_tvi(&request).await.json().await.unwrap();
        request.as_object_mut().unwrap().remove("profile");
        for i in 0..2 {
            for indicator in ["vibration_db", "noise_dba"] {
                let a = default_site["vehicles"][i]["tvi"][indicator]
                    .as_f64()
                    .unwrap();
                let b = nominal["vehicles"][i]["tvi"][indicator].as_f64().unwrap();
                assert!(
                    (a - b).abs() < 1e-9,
                    "{profile}, vehicle {i} {indicator}: {a} vs {b}"
                );
            }
        }
    }
    request["profile"] = json!("nominal@3");

    request["site"] = json!({"distance_m": 500});
    let problem = problem(app.post_tvi(&request).await, 422).await;
    assert_eq!(pointers(&problem), vec!["/site".to_string()]);
    request.as_object_mut().unwrap().remove("profile");
    let problem = problem_of(&app, &request).await;
    assert_eq!(pointers(&problem), vec!["/site/distance_m".to_string()]);
}

async fn problem_of(app: &crate::helpers::TestApp, request: &Value) -> Value {
    problem(app.post_tvi(request).await, 422).await
}

// The softest, farthest, finest request the parameter bounds allow would run for minutes: it is
// refused before any work, saying why and what to change.
#[tokio::test]
async fn a_request_that_would_outlast_the_timeout_is_refused_up_front() {
    let app = spawn_app().await;
    let request = json!({"ground": {"layers": [{"thickness_m": 0.5, "s_wave_m_s": 50, "damping_ratio": 0.01}],
            "halfspace": {"s_wave_m_s": 300, "damping_ratio": 0.01}},
        "distances_m": [10, 20, 30, 40, 50, 60, 70, 80, 90, 100], "frequencies_per_band": 16,
        "bands_hz": [1, 1.25, 1.6, 2, 2.5, 3.15, 4, 5, 6.3, 8, 10, 12.5, 16, 20, 25, 31.5, 40, 50,
            63, 80, 100, 125, 160, 200, 250, 315]});
    let started = std::time::Instant::now();
    let problem = problem(post(&app, &request).await, 422).await;
    assert!(
        started.elapsed() < std::time::Duration::from_secs(5),
        "refused without computing"
    );
    assert_eq!(pointers(&problem), vec![String::new()]);
    assert!(
        problem["errors"][0]["detail"]
            .as_str()
            .unwrap()
            .contains("request timeout")
    );
}

// The edges of every accepted track range give finite numbers or a problem, never a null.
#[tokio::test]
async fn extreme_accepted_tracks_give_finite_answers() {
    let app = spawn_app().await;
    let tracks = [
        json!({"type": "ballasted", "rail_bending_stiffness_n_m2": 1e5, "rail_mass_kg_m": 10,
               "rail_loss_factor": 0.001, "railpad_stiffness_n_m": 1e6, "railpad_loss_factor": 0.001,
               "sleeper_spacing_m": 1.0, "sleeper_mass_kg": 20, "ballast_mass_kg_m": 50,
               "ballast_stiffness_n_m": 1e6, "ballast_loss_factor": 0.001, "ballast_bottom_width_m": 0.5}),
        json!({"type": "slab", "rail_bending_stiffness_n_m2": 1e8, "rail_mass_kg_m": 200,
               "fastener_stiffness_n_m": 1e10, "fastener_spacing_m": 0.3, "slab_mass_kg_m": 20000,
               "slab_width_m": 10, "slab_bending_stiffness_n_m2": 1e11, "slab_loss_factor": 1.0}),
    ];
    for track in tracks {
        let request = json!({"track": track, "distances_m": [1, 100], "bands_hz": [1, 31.5, 315],
            "band_averaging": "centre"});
        let response = post(&app, &request).await;
        let status = response.status().as_u16();
        let body: Value = response.json().await.unwrap();
        assert!(status == 200 || status == 422, "{status}: {body}");
        assert_no_stray_nulls(&body);
    }
    // Just outside a range: refused at the field.
    let problem = problem(
        post(
            &app,
            &json!({"track": {"rail_bending_stiffness_n_m2": 1e-300}, "distances_m": [16]}),
        )
        .await,
        422,
    )
    .await;
    assert_eq!(
        pointers(&problem),
        vec!["/track/rail_bending_stiffness_n_m2".to_string()]
    );
}

// The four couplings side by side at one band: each answers with its own TM_L and says
// which it used; `ballast_spread` whose widened rail-seat strips merge is the uniform strip of the
// merged width (`average` with that foot), and below 10 Hz, where the strip is short against the
// waves, the couplings agree within half a decibel.
#[tokio::test]
async fn each_coupling_is_computed_and_echoed() {
    let app = spawn_app().await;
    let at = |coupling: &str, track: Value| {
        json!({"track": track, "coupling": coupling, "distances_m": [16],
            "bands_hz": [4, 63], "band_averaging": "centre"})
    };
    let ballasted = json!({"type": "ballasted"});
    let mut levels = Vec::new();
    for coupling in ["average", "centre", "rigid_strip", "ballast_spread"] {
        let answer: Value = post(&app, &at(coupling, ballasted.clone()))
            .await
            .json()
            .await
            .unwrap();
        assert_eq!(answer["parameters_used"]["coupling"], coupling, "{answer}");
        let db = &answer["transfer_mobilities"][0]["line_transfer_mobility"]["levels_db"];
        levels.push((db[0].as_f64().unwrap(), db[1].as_f64().unwrap()));
    }
    for (low, _) in &levels {
        assert!((low - levels[0].0).abs() < 0.5, "{levels:?}");
    }
    for pair in levels.windows(2) {
        assert!((pair[0].1 - pair[1].1).abs() > 0.1, "{levels:?}");
    }
    // 45° through 0.3 m from 1.1 m of sleeper: 1.7 m strips 1.5 m apart merge into 3.2 m.
    let merged: Value = post(
        &app,
        &at(
            "ballast_spread",
            json!({"type": "ballasted", "load_spread_slope": 1.0}),
        ),
    )
    .await
    .json()
    .await
    .unwrap();
    let strip: Value = post(
        &app,
        &at(
            "average",
            json!({"type": "ballasted", "ballast_bottom_width_m": 3.2}),
        ),
    )
    .await
    .json()
    .await
    .unwrap();
    let db = |answer: &Value, band: usize| {
        answer["transfer_mobilities"][0]["line_transfer_mobility"]["levels_db"][band]
            .as_f64()
            .unwrap()
    };
    for band in 0..2 {
        assert!((db(&merged, band) - db(&strip, band)).abs() < 1e-6);
    }
}
