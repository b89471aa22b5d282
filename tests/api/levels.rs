//! `POST /levels` and `GET /buildings`: levels in buildings at any site (paper §7, Table 6).

use serde_json::{Value, json};

use tvi_service::startup::configuration::ServeSettings;

use crate::helpers::{
    assert_bold_cells, doc_rows, example, example_request, pointers, problem, spawn_app,
    spawn_app_sharing_models, spawn_app_sharing_models_with, spawn_app_with, vehicle,
};

/// The vehicles of the README's example: measured passages and given force densities.
fn measured_vehicles() -> Value {
    example_request()["vehicles"].clone()
}

async fn levels(app: &crate::helpers::TestApp, body: &Value) -> Value {
    let response = app.post("/levels", body).await;
    let status = response.status();
    let answer: Value = response.json().await.unwrap();
    assert_eq!(status, 200, "{answer}");
    answer
}

#[tokio::test]
async fn at_the_nominal_site_16_m_and_nominal_building_the_levels_are_the_tvis_exactly() {
    // Paper Eqs. 2–4 are the nominal special case of §7's building levels.
    let app = spawn_app_sharing_models().await;
    let mut tvi_request = example_request();
    tvi_request["profile"] = json!("nominal@4");
    let tvi: Value = app.post_tvi(&tvi_request).await.json().await.unwrap();
    let answer = levels(
        &app,
        &json!({"vehicles": measured_vehicles(), "reference_vehicle": "T1",
                "situations": [{"id": "N", "distances_m": [16], "building": "nominal"}]}),
    )
    .await;
    assert_eq!(answer["vibration_weighting"], "wm_curve");
    let at_16 = &answer["situations"][0]["distances"][0];
    assert_eq!(at_16["distance_m"], 16.0);
    for (levels, indicator) in at_16["vehicles"]
        .as_array()
        .unwrap()
        .iter()
        .zip(tvi["vehicles"].as_array().unwrap())
    {
        assert_eq!(levels["id"], indicator["id"]);
        assert_eq!(levels["vibration_db"], indicator["tvi"]["vibration_db"]);
        assert_eq!(levels["noise_dba"], indicator["tvi"]["noise_dba"]);
        assert_eq!(
            levels["delta_vibration_db"],
            indicator["delta_tvi"]["vibration_db"]
        );
        assert_eq!(levels["delta_noise_db"], indicator["delta_tvi"]["noise_db"]);
    }
    // With the velocity form the levels are nominal@3's TVIs (v3's TM_L is v4's), to the bit.
    let mut tvi_request = example_request();
    tvi_request["profile"] = json!("nominal@3");
    let v3: Value = app.post_tvi(&tvi_request).await.json().await.unwrap();
    let velocity = levels(
        &app,
        &json!({"vehicles": measured_vehicles(), "reference_vehicle": "T1",
                "vibration_weighting": "wm_velocity",
                "situations": [{"id": "N", "distances_m": [16], "building": "nominal"}]}),
    )
    .await;
    assert_eq!(velocity["vibration_weighting"], "wm_velocity");
    for (levels, indicator) in velocity["situations"][0]["distances"][0]["vehicles"]
        .as_array()
        .unwrap()
        .iter()
        .zip(v3["vehicles"].as_array().unwrap())
    {
        assert_eq!(levels["vibration_db"], indicator["tvi"]["vibration_db"]);
        assert_eq!(levels["noise_dba"], indicator["tvi"]["noise_dba"]);
    }
    // The weighted spectra are the terms of the overall levels (paper Fig. 4): their energetic
    // sums are vibration_db and noise_dba.
    for v in at_16["vehicles"].as_array().unwrap() {
        let sum = |spectrum: &Value| {
            let levels = spectrum["levels_db"].as_array().unwrap();
            10.0 * levels
                .iter()
                .map(|l| 10f64.powf(l.as_f64().unwrap() / 10.0))
                .sum::<f64>()
                .log10()
        };
        assert_eq!(
            v["weighted_floor_velocity"]["frequencies_hz"]
                .as_array()
                .unwrap()
                .len(),
            20
        );
        assert!(
            (sum(&v["weighted_floor_velocity"]) - v["vibration_db"].as_f64().unwrap()).abs() < 1e-9
        );
        assert!((sum(&v["weighted_room_noise"]) - v["noise_dba"].as_f64().unwrap()).abs() < 1e-9);
    }
    // The echo names the nominal site and building, C_b4 = +0.883 dB.
    let situation = &answer["situations"][0];
    assert_eq!(situation["site"]["track"]["type"], "ballasted");
    assert_eq!(situation["site"]["ground"]["s_wave_m_s"], 200.0);
    assert!(situation["site"].get("distance_m").is_none());
    // The convention is the request's, reported once at the top, not per situation.
    assert!(situation["site"].get("vibration_weighting").is_none());
    assert!((situation["building"]["room_radiation_db"].as_f64().unwrap() - 0.883).abs() < 5e-4);
}

#[tokio::test]
async fn a_situation_with_two_distances_is_two_single_distance_situations() {
    // Solved together, the receivers share one adaptive along-track integral per frequency:
    // within its tolerance (measured ≤ 0.001 dB per band) of solving each alone. Bare soil
    // (track none) with band-centre values keeps the test quick.
    let app = spawn_app_sharing_models().await;
    let site = json!({"track": {"type": "none"}, "band_averaging": "centre"});
    let vehicles = json!([vehicle("A", 60.0), vehicle("B", 62.0)]);
    let both = levels(
        &app,
        &json!({"vehicles": vehicles, "situations": [{"id": "X", "site": site, "distances_m": [24, 12]}]}),
    )
    .await;
    for (k, distance) in [24.0, 12.0].into_iter().enumerate() {
        let alone = levels(
            &app,
            &json!({"vehicles": vehicles, "situations": [{"id": "X", "site": site, "distances_m": [distance]}]}),
        )
        .await;
        let together = &both["situations"][0]["distances"][k];
        let single = &alone["situations"][0]["distances"][0];
        assert_eq!(together["distance_m"], distance, "the given order is kept");
        let bands = |d: &Value, what: &str| -> Vec<f64> {
            d["vehicles"][1][what]["levels_db"]
                .as_array()
                .unwrap()
                .iter()
                .map(|l| l.as_f64().unwrap())
                .collect()
        };
        for what in ["floor_velocity", "room_noise"] {
            for (a, b) in bands(together, what).iter().zip(bands(single, what)) {
                assert!((a - b).abs() < 0.005, "{what} at {distance} m: {a} vs {b}");
            }
        }
        for key in ["vibration_db", "noise_dba"] {
            let a = together["vehicles"][0][key].as_f64().unwrap();
            let b = single["vehicles"][0][key].as_f64().unwrap();
            assert!((a - b).abs() < 0.005, "{key} at {distance} m");
        }
    }
    // Nearer is louder: 12 m above 24 m.
    let overall = |k: usize| {
        both["situations"][0]["distances"][k]["vehicles"][0]["vibration_db"]
            .as_f64()
            .unwrap()
    };
    assert!(overall(1) > overall(0));
}

#[tokio::test]
async fn a_common_offset_of_every_force_density_moves_the_levels_but_not_their_differences() {
    let app = spawn_app_sharing_models().await;
    let situations = json!([{"id": "X", "site": {"track": {"type": "none"}, "band_averaging": "centre"},
        "distances_m": [12], "building": "fta-single-residential"}]);
    let shaped = |id: &str, offset: f64, tilt: f64| {
        let levels: Vec<f64> = (0..25).map(|i| 50.0 + offset + tilt * i as f64).collect();
        json!({"id": id, "force_density": {"frequencies_hz": &crate::helpers::LABELS_HZ[..25], "levels_db": levels}})
    };
    let answer = |offset: f64| {
        json!({"vehicles": [shaped("A", offset, 0.0), shaped("B", offset, 0.4), shaped("C", offset, -0.3)],
            "situations": situations})
    };
    let base = levels(&app, &answer(0.0)).await;
    let moved = levels(&app, &answer(7.5)).await;
    let vehicles = |a: &Value| a["situations"][0]["distances"][0]["vehicles"].clone();
    for (b, m) in vehicles(&base)
        .as_array()
        .unwrap()
        .iter()
        .zip(vehicles(&moved).as_array().unwrap())
    {
        for key in ["delta_vibration_db", "delta_noise_db"] {
            let (b, m) = (b[key].as_f64().unwrap(), m[key].as_f64().unwrap());
            assert!((b - m).abs() < 1e-9, "{key}: {b} vs {m}");
        }
        for key in ["vibration_db", "noise_dba"] {
            let shift = m[key].as_f64().unwrap() - b[key].as_f64().unwrap();
            assert!(
                (shift - 7.5).abs() < 1e-9,
                "{key} moves by the offset: {shift}"
            );
        }
    }
}

#[tokio::test]
async fn the_catalogue_shows_each_term_per_band_as_its_source_prints_it() {
    let app = spawn_app().await;
    let list: Value = app.get("/buildings").await.json().await.unwrap();
    let ids: Vec<&str> = list["buildings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b["id"].as_str().unwrap())
        .collect();
    for id in [
        "nominal",
        "concrete-floors-fe-20",
        "fta-large-masonry-piles",
    ] {
        assert!(ids.contains(&id), "{ids:?}");
    }
    let at = |b: &Value, hz: f64| -> f64 {
        let bands = &b["floor_coupling_db"];
        let i = bands["frequencies_hz"]
            .as_array()
            .unwrap()
            .iter()
            .position(|f| f.as_f64() == Some(hz))
            .unwrap();
        bands["levels_db"][i].as_f64().unwrap()
    };
    // E DIN 45672-3 Table A.4 (ground floor, no basement): −6.4 dB at 31.5 Hz, the 4 Hz value
    // −3.2 held below; the profiles' C_b^vib.
    let nominal: Value = app.get("/buildings/nominal").await.json().await.unwrap();
    assert_eq!(at(&nominal, 31.5), -6.4);
    assert_eq!(at(&nominal, 1.0), -3.2);
    assert_eq!(
        nominal["components"][0]["bands"][0]["how"],
        "held_from_lowest_band"
    );
    // E DIN 45672-3 Table A.1, concrete floors, f_e = 20 Hz: +13.12 dB at 20 Hz.
    let concrete: Value = app
        .get("/buildings/concrete-floors-fe-20")
        .await
        .json()
        .await
        .unwrap();
    assert_eq!(at(&concrete, 20.0), 13.12);
    // Nelson 1987, large masonry on piles: a 9 dB loss at 31.5 Hz, with the FTA's +6 dB.
    let piles: Value = app
        .get("/buildings/fta-large-masonry-piles")
        .await
        .json()
        .await
        .unwrap();
    assert_eq!(at(&piles, 31.5), -9.0 + 6.0);
    assert_eq!(piles["components"].as_array().unwrap().len(), 2);
    assert!(
        piles["components"][0]["source"]
            .as_str()
            .unwrap()
            .contains("Nelson")
    );
    let missing = problem(app.get("/buildings/castle").await, 404).await;
    assert!(
        missing["detail"]
            .as_str()
            .unwrap()
            .contains("/buildings/castle"),
        "{missing}"
    );
}

#[tokio::test]
async fn criteria_say_which_limit_a_level_exceeds() {
    let app = spawn_app_sharing_models().await;
    let site = json!({"track": {"type": "none"}, "band_averaging": "centre"});
    let body = |level_db: f64| {
        json!({"vehicles": [vehicle("A", level_db)],
            "situations": [{"id": "X", "site": site, "distances_m": [12]}],
            "criteria": {"fta": {"land_use": "residential", "events": "frequent"},
                         "din_4150_2": {"area": "residential", "period": "night"}}})
    };
    let loud = levels(&app, &body(90.0)).await;
    let quiet = levels(&app, &body(20.0)).await;
    let first = |a: &Value| a["situations"][0]["distances"][0]["vehicles"][0].clone();
    let (loud, quiet) = (first(&loud), first(&quiet));
    // FTA category 2, frequent: 72 VdB and 35 dB(A); DIN 4150-2 residential night A_u 0.1, A_o 0.2.
    let limits: Vec<f64> = loud["criteria"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["limit"].as_f64().unwrap())
        .collect();
    assert_eq!(limits, vec![72.0, 35.0, 0.1, 0.2]);
    assert_eq!(loud["exceeds"].as_array().unwrap().len(), 4, "{loud}");
    assert_eq!(loud["din_4150_2"], "not_met");
    assert!(quiet.get("exceeds").is_none(), "{quiet}");
    assert_eq!(quiet["din_4150_2"], "met");
    // The level in VdB is the unweighted floor velocity re 5e-8 m/s, 1–80 Hz, plus 5.88 dB.
    let floor = &loud["floor_velocity"];
    let sum: f64 = floor["frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .zip(floor["levels_db"].as_array().unwrap())
        .filter(|(f, _)| f.as_f64().unwrap() <= 80.0)
        .map(|(_, l)| 10f64.powf(l.as_f64().unwrap() / 10.0))
        .sum();
    let vdb = 10.0 * sum.log10() + 20.0 * (5e-8f64 / 2.54e-8).log10();
    assert!((loud["criteria"][0]["level"].as_f64().unwrap() - vdb).abs() < 1e-9);
}

#[tokio::test]
async fn bad_situations_are_refused_with_pointers() {
    let app = spawn_app_with(ServeSettings {
        batch: tvi_service::startup::configuration::BatchLimits {
            max_level_situations: 2,
            max_level_distances: 3,
            ..Default::default()
        },
        ..ServeSettings::default()
    })
    .await;
    let a = vehicle("A", 60.0);
    let x = |extra: Value| {
        let mut s = json!({"id": "X", "distances_m": [16]});
        s.as_object_mut()
            .unwrap()
            .extend(extra.as_object().unwrap().clone());
        s
    };
    let cases = [
        (
            json!({"vehicles": [a], "situations": [x(json!({"building": "castle"}))]}),
            "/situations/0/building",
        ),
        (
            json!({"vehicles": [a], "situations": [x(json!({"distances_m": []}))]}),
            "/situations/0/distances_m",
        ),
        (
            json!({"vehicles": [a], "situations": [x(json!({"distances_m": [8, 16, 32, 64]}))]}),
            "/situations/0/distances_m",
        ),
        (
            json!({"vehicles": [a], "situations": [x(json!({"distances_m": [8, 8]}))]}),
            "/situations/0/distances_m/1",
        ),
        (
            json!({"vehicles": [a], "situations": [x(json!({"distances_m": [0.5]}))]}),
            "/situations/0/distances_m/0",
        ),
        (
            json!({"vehicles": [a], "situations": [x(json!({})), x(json!({"id": "Y"})), x(json!({"id": "Z"}))]}),
            "/situations",
        ),
        (
            json!({"vehicles": [a], "situations": [x(json!({})), x(json!({}))]}),
            "/situations/1/id",
        ),
        (
            json!({"vehicles": [{"id": "A"}], "situations": [x(json!({}))]}),
            "/vehicles/0",
        ),
        (json!({"vehicles": [a], "situations": []}), "/situations"),
        (
            json!({"vehicles": [a], "situations": [x(json!({"site": {"ground": {"s_wave_m_s": 10}}}))]}),
            "/situations/0/site/ground/s_wave_m_s",
        ),
        (
            json!({"vehicles": [a], "situations": [x(json!({"building": {"floor_coupling_db": {"frequencies_hz": [10], "levels_db": [0]}, "room_radiation_db": 0}}))]}),
            "/situations/0/building/floor_coupling_db/frequencies_hz",
        ),
        (
            json!({"vehicles": [a, {"id": "B", "model": {"vehicle": {"preset": "intercity"}, "speed_km_h": 100}}],
                "model_force_density": "situation",
                "situations": [x(json!({"site": {"track": {"type": "none"}}}))]}),
            "/situations/0/site/track",
        ),
        (
            json!({"vehicles": [a], "situations": [x(json!({}))], "reference_vehicle": "Q"}),
            "/reference_vehicle",
        ),
        (
            json!({"vehicles": [a], "situations": [x(json!({}))],
                "criteria": {"din_4150_2": {"area": "mixed", "period": "night", "passages": 961}}}),
            "/criteria/din_4150_2/passages",
        ),
    ];
    for (body, pointer) in cases {
        let problem = problem(app.post("/levels", &body).await, 422).await;
        assert!(
            pointers(&problem).iter().any(|p| p == pointer),
            "{body}: {problem}"
        );
    }
}

#[tokio::test]
async fn the_readme_s_table_6_is_what_the_levels_compute() {
    // docs/validation.md's Table 6 lists this service's T1 level and ΔT per situation and
    // distance in bold: vibration table first, then noise; rows W1 8 m, 16 m, 32 m, W2 8 m, …
    let rows = doc_rows(
        "docs/validation.md",
        "### The paper's building levels (Table 6)",
        "| W",
    );
    let app = spawn_app_sharing_models_with(ServeSettings {
        request_timeout_seconds: 600.0,
        ..ServeSettings::default()
    })
    .await;
    let answer = levels(&app, &example("paper-table-6")).await;
    assert_eq!(rows.len(), 36);
    assert_bold_cells(&rows, |n| {
        let (level, delta) = if n < 18 {
            ("vibration_db", "delta_vibration_db")
        } else {
            ("noise_dba", "delta_noise_db")
        };
        let at = &answer["situations"][(n % 18) / 3]["distances"][n % 3];
        std::iter::once(at["vehicles"][0][level].as_f64().unwrap())
            .chain((1..6).map(|i| at["vehicles"][i][delta].as_f64().unwrap()))
            .collect()
    });
    // W6 differs from W1 only in its building: the same TM_L, a louder small building.
    let w1 = &answer["situations"][0];
    let w6 = &answer["situations"][5];
    assert_eq!(
        w1["distances"][1]["line_transfer_mobility"],
        w6["distances"][1]["line_transfer_mobility"]
    );
    assert!(w6["line_transfer_mobility_cached"].as_bool().unwrap());
    // With the same force densities everywhere, the model parameters are reported once.
    assert_eq!(answer["model_parameters"].as_object().unwrap().len(), 6);
}

#[tokio::test]
async fn model_vehicles_run_on_the_nominal_site_or_on_each_situation_s_own_track() {
    // Paper §7 combines the same force densities with every site (the default); with
    // `model_force_density: situation` a model runs on each situation's track and ground instead.
    let app = spawn_app_sharing_models_with(ServeSettings {
        request_timeout_seconds: 600.0,
        ..ServeSettings::default()
    })
    .await;
    let vehicles = json!([
        {"id": "T1", "model": {"vehicle": {"preset": "intercity"}, "speed_km_h": 100}},
        {"id": "T6", "model": {"vehicle": {"preset": "freight"}, "speed_km_h": 100}}
    ]);
    let situations = json!([
        {"id": "W1", "distances_m": [16]},
        {"id": "W2", "site": {"track": {"type": "ballasted", "railpad_stiffness_n_m": 40e6}}, "distances_m": [16]}
    ]);
    let body = |mode: &str| json!({"vehicles": vehicles, "situations": situations, "model_force_density": mode});
    let nominal = levels(&app, &body("nominal_site")).await;
    let own = levels(&app, &body("situation")).await;
    assert_eq!(own["model_force_density"], "situation");
    let at = |a: &Value, j: usize| a["situations"][j]["distances"][0]["vehicles"].clone();
    // On the nominal site the two are one computation.
    assert_eq!(at(&nominal, 0), at(&own, 0));
    // On the soft pads the vehicles' own force densities change the levels.
    let (a, b) = (at(&nominal, 1), at(&own, 1));
    let moved = (a[0]["noise_dba"].as_f64().unwrap() - b[0]["noise_dba"].as_f64().unwrap()).abs();
    assert!(moved > 0.1, "{moved}");
    assert_eq!(own["model_parameters"].as_object().unwrap().len(), 2);
}
