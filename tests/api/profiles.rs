use serde_json::Value;

use crate::helpers::spawn_app;

#[tokio::test]
async fn profiles_are_listed_with_versions() {
    let app = spawn_app().await;
    let body: Value = app.get("/profiles").await.json().await.unwrap();
    let profiles = body["profiles"].as_array().unwrap();
    assert_eq!(profiles[0]["id"], "nominal@1");
    assert_eq!(profiles[0]["latest"], false);
    assert_eq!(profiles[1]["id"], "nominal@2");
    assert_eq!(profiles[1]["latest"], false);
    assert_eq!(profiles[2]["id"], "nominal@3");
    assert_eq!(profiles[2]["latest"], false);
    assert_eq!(profiles[3]["id"], "nominal@4");
    assert_eq!(profiles[3]["latest"], true);
}

// Version 2 puts the ballasted track of paper Table 2 on the soil of version 1: the same at low
// frequencies, where the track moves with the ground, and well below it where the track's
// spreading and the 3.6 m strip filter the short waves; the change is listed per band.
#[tokio::test]
async fn nominal_v2_is_the_track_on_version_1_s_soil_with_its_change() {
    let app = spawn_app().await;
    let v2: Value = app.get("/profiles/nominal@2").await.json().await.unwrap();
    let v1: Value = app.get("/profiles/nominal@1").await.json().await.unwrap();
    assert_eq!(v2["id"], "nominal@2");
    assert_eq!(v2["site"]["track"]["type"], "ballasted");
    assert_eq!(v2["site"]["track"]["railpad_stiffness_n_m"], 150e6);
    assert_eq!(v2["site"]["ground"]["s_wave_m_s"], 200.0);
    assert_eq!(v2["site"]["band_averaging"], "energy");
    assert_eq!(v2["site"]["coupling"], "average");
    assert!(v1.get("site").is_none() && v1.get("change_from_previous").is_none());
    let deltas = changes(&v2, &v1, 1);
    for (i, &delta) in deltas.iter().enumerate() {
        let hz = v2["bands"][i]["frequency_hz"].as_f64().unwrap();
        if hz <= 4.0 {
            assert!(delta.abs() < 0.3, "{hz} Hz: {delta}");
        }
        if hz >= 63.0 {
            assert!(delta < -5.0, "{hz} Hz: {delta}");
        }
    }
}

/// The per-band change of `profile` from `previous` as listed, checked against their TM_L.
fn changes(profile: &Value, previous: &Value, from_version: u32) -> Vec<f64> {
    let change = &profile["change_from_previous"];
    assert_eq!(change["from_version"], from_version);
    let deltas: Vec<f64> = change["line_transfer_mobility_db"]["values_db"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d.as_f64().unwrap())
        .collect();
    assert_eq!(deltas.len(), 25);
    let level = |p: &Value, i: usize| p["bands"][i]["line_transfer_mobility_db"].as_f64().unwrap();
    for (i, delta) in deltas.iter().enumerate() {
        assert!((delta - (level(profile, i) - level(previous, i))).abs() < 1e-9);
    }
    deltas
}

// Version 4 (the latest) is version 3 with the W_m curve on velocity levels (paper Eq. 3): the
// same TM_L and W_F,2, W_m lower by 20·lg(f/f3), which its change from version 3 lists.
#[tokio::test]
async fn nominal_is_version_4_v3_with_the_papers_wm() {
    let app = spawn_app().await;
    let v4: Value = app.get("/profiles/nominal").await.json().await.unwrap();
    let v3: Value = app.get("/profiles/nominal@3").await.json().await.unwrap();
    assert_eq!(v4["id"], "nominal@4");
    assert_eq!(v4["vibration_weighting"]["id"], "wm_curve");
    assert_eq!(v3["vibration_weighting"]["id"], "wm_velocity");
    assert_eq!(v4["site"], v3["site"]);
    let change = &v4["change_from_previous"];
    assert_eq!(change["from_version"], 3);
    let f3 = 1.0 / (0.028 * 2.0 * std::f64::consts::PI);
    for (i, (new, old)) in v4["bands"]
        .as_array()
        .unwrap()
        .iter()
        .zip(v3["bands"].as_array().unwrap())
        .enumerate()
    {
        assert_eq!(
            new["line_transfer_mobility_db"],
            old["line_transfer_mobility_db"]
        );
        assert_eq!(new["noise_weighting_db"], old["noise_weighting_db"]);
        let f = new["exact_frequency_hz"].as_f64().unwrap();
        let expected = -20.0 * (f / f3).log10();
        let wm_change = change["wm_db"]["values_db"][i].as_f64().unwrap();
        assert!((wm_change - expected).abs() < 1e-9, "{f} Hz: {wm_change}");
        assert_eq!(change["line_transfer_mobility_db"]["values_db"][i], 0.0);
        // ISO 8041-1 Table B.9 at 10 Hz: factor 0.4941, i.e. −6.12 dB.
        if new["frequency_hz"] == 10.0 {
            assert!((new["wm_db"].as_f64().unwrap() + 6.12).abs() < 0.01);
        }
    }
    let wm = v4["components"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["symbol"] == "W_m")
        .unwrap();
    assert!(wm["provenance"].as_str().unwrap().contains("wm_curve"));
}

// Version 3 couples the same track to the same soil as a rigid strip: below 10 Hz,
// where the strip is short against the waves, within 0.2 dB of version 2; above, the solved
// contact stress changes TM_L by a few decibels either way, no more.
#[tokio::test]
async fn nominal_v3_is_the_rigid_strip_with_its_change_from_version_2() {
    let app = spawn_app().await;
    let v3: Value = app.get("/profiles/nominal@3").await.json().await.unwrap();
    let v2: Value = app.get("/profiles/nominal@2").await.json().await.unwrap();
    assert_eq!(v3["id"], "nominal@3");
    assert_eq!(v3["site"]["coupling"], "rigid_strip");
    assert_eq!(v3["site"]["track"], v2["site"]["track"]);
    assert_eq!(v3["site"]["ground"], v2["site"]["ground"]);
    for (i, &delta) in changes(&v3, &v2, 2).iter().enumerate() {
        let hz = v3["bands"][i]["frequency_hz"].as_f64().unwrap();
        if hz <= 10.0 {
            assert!(delta.abs() < 0.2, "{hz} Hz: {delta}");
        }
        assert!(delta.abs() < 3.0, "{hz} Hz: {delta}");
    }
}

// Method §6.3 spot values of TM_L at 16 m, and paper Eqs. 3 and 4 for W_F,1 and W_F,2.
#[tokio::test]
async fn nominal_profile_shows_every_component_with_provenance() {
    let app = spawn_app().await;
    let body: Value = app.get("/profiles/nominal@1").await.json().await.unwrap();
    assert_eq!(body["version"], 1);
    assert_eq!(body["vibration_range_hz"], serde_json::json!([1.0, 80.0]));
    assert_eq!(body["noise_range_hz"], serde_json::json!([1.0, 250.0]));
    let components = body["components"].as_array().unwrap();
    assert_eq!(components.len(), 7);
    for component in components {
        assert!(
            !component["field"].as_str().unwrap().is_empty(),
            "{component}"
        );
        assert!(component["provenance"].as_str().unwrap().len() > 20);
    }
    let bands = body["bands"].as_array().unwrap();
    assert_eq!(bands.len(), 25);
    let band = |hz: f64| bands.iter().find(|b| b["frequency_hz"] == hz).unwrap();
    for (hz, tm_l) in [(10.0, -146.0), (40.0, -133.7), (80.0, -130.1)] {
        let value = band(hz)["line_transfer_mobility_db"].as_f64().unwrap();
        assert!((value - tm_l).abs() < 0.15, "{hz} Hz: {value}");
    }
    for b in bands {
        let sum = b["line_transfer_mobility_db"].as_f64().unwrap()
            + 146.0206
            + b["floor_coupling_db"].as_f64().unwrap();
        if let Some(w1) = b["vibration_weighting_db"].as_f64() {
            assert!((w1 - sum - b["wm_db"].as_f64().unwrap()).abs() < 1e-3);
        }
        let w2 = b["noise_weighting_db"].as_f64().unwrap();
        assert!(
            (w2 - sum
                - b["room_radiation_db"].as_f64().unwrap()
                - b["a_weighting_db"].as_f64().unwrap())
            .abs()
                < 1e-3
        );
    }
    assert!(band(100.0).get("vibration_weighting_db").is_none());
    assert_eq!(body["infinite_line"], true);
    assert_eq!(body["distance_m"], 16.0);
    assert_eq!(band(2.0)["floor_coupling_source"], "held_from_lowest_band");
    assert_eq!(band(31.5)["floor_coupling_source"], "tabulated");
    assert_eq!(
        band(125.0)["floor_coupling_source"],
        "held_from_highest_band"
    );
    assert!(body["computation_time_ms"].as_f64().unwrap() > 0.0);
}

// docs/validation.md's table of what changed from v2 to v3 is what `GET /profiles/nominal` lists:
// a band per column, or a range of bands `a–b` whose changes all lie in the column's `x…y`.
#[tokio::test]
async fn the_readme_s_change_from_v2_to_v3_is_the_profile_s() {
    let app = spawn_app().await;
    let v3: Value = app.get("/profiles/nominal@3").await.json().await.unwrap();
    let change = &v3["change_from_previous"]["line_transfer_mobility_db"];
    let bands: Vec<(f64, f64)> = change["frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .zip(change["values_db"].as_array().unwrap())
        .map(|(f, v)| (f.as_f64().unwrap(), v.as_f64().unwrap()))
        .collect();
    let validation = crate::helpers::doc("docs/validation.md");
    let lines: Vec<&str> = validation.lines().collect();
    let row = lines
        .iter()
        .position(|l| l.starts_with("| v3 − v2 (dB) |"))
        .expect("docs/validation.md's v3 − v2 row");
    let cells = |line: &str| -> Vec<String> {
        line.trim_matches('|')
            .split('|')
            .map(|c| c.trim().replace('−', "-"))
            .skip(1)
            .collect()
    };
    let (header, values) = (cells(lines[row - 2]), cells(lines[row]));
    assert_eq!(header.len(), values.len());
    let mut covered = 0;
    for (hz, shown) in header.iter().zip(&values) {
        let (low, high): (f64, f64) = match hz.split_once('–') {
            Some((a, b)) => (a.parse().unwrap(), b.parse().unwrap()),
            None => (hz.parse().unwrap(), hz.parse().unwrap()),
        };
        let (least, most): (f64, f64) = match shown.split_once('…') {
            Some((a, b)) => (a.parse().unwrap(), b.parse().unwrap()),
            None => (shown.parse().unwrap(), shown.parse().unwrap()),
        };
        for &(f, delta) in bands.iter().filter(|(f, _)| (low..=high).contains(f)) {
            covered += 1;
            assert!(
                delta >= least - 0.051 && delta <= most + 0.051,
                "{f} Hz: {delta} against docs/validation.md's {shown}"
            );
        }
    }
    assert_eq!(covered, bands.len());
}

// The built-in profiles' TM_L comes from tables the binary carries (ready at once); the profile
// says where the table is and which test recomputes it, and both exist.
#[tokio::test]
async fn every_built_in_profile_says_where_its_tabulated_tm_l_is_and_what_checks_it() {
    let app = spawn_app().await;
    for version in 1..=4 {
        let body: Value = app
            .get(&format!("/profiles/nominal@{version}"))
            .await
            .json()
            .await
            .unwrap();
        let table = &body["tabulated"];
        assert_eq!(table["component"], "TM_L", "v{version}");
        let file = table["file"].as_str().unwrap();
        let repository_file =
            |path: &str| std::fs::read_to_string(format!("{}/{path}", env!("CARGO_MANIFEST_DIR")));
        let source = repository_file(file).unwrap();
        assert!(source.contains("NOMINAL_V1") && source.contains("NOMINAL_V3"));
        let test = table["verified_by"].as_str().unwrap();
        let test_name = test.rsplit("::").next().unwrap();
        let module = repository_file("src/domain/profile/nominal_tables/mod.rs").unwrap();
        assert!(module.contains(&format!("fn {test_name}()")), "{test}");
        assert!(table["tolerance_db"].as_f64().unwrap() <= 1e-3);
        let provenance = body["components"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["symbol"] == "TM_L")
            .unwrap()["provenance"]
            .as_str()
            .unwrap();
        assert!(
            provenance.starts_with("Computed by this service"),
            "v{version}"
        );
        assert!(provenance.contains(test), "v{version}");
    }
}
