//! `POST /spectra/time-history` and `velocity_time_history` in `POST /tvi`: a minute of a record
//! at 4096 Hz in each body format within the default limits, the same levels from every format,
//! levels that `POST /tvi` takes as they are, and bad records answered at their pointers.

use serde_json::{Value, json};

use crate::helpers::{TestApp, example_request, pointers, problem, spawn_app};

const RATE: f64 = 4096.0;
const V0: f64 = 5e-8;

/// 60 s at 4096 Hz: 1 mm/s at 31.5 Hz (the band's exact centre, 10^1.5 Hz) and 0.2 mm/s at 8 Hz.
fn minute_record() -> Vec<f64> {
    let (f1, f2) = (10f64.powf(1.5), 10f64.powf(0.9));
    (0..(60.0 * RATE) as usize)
        .map(|i| {
            let t = i as f64 / RATE;
            let two_pi = 2.0 * std::f64::consts::PI;
            1e-3 * (two_pi * f1 * t).sin() + 2e-4 * (two_pi * f2 * t).sin()
        })
        .collect()
}

fn level_at(answer: &Value, frequency_hz: f64) -> f64 {
    let spectrum = &answer["spectrum"];
    let i = spectrum["frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .position(|f| f.as_f64() == Some(frequency_hz))
        .unwrap_or_else(|| panic!("no {frequency_hz} Hz in {spectrum}"));
    spectrum["levels_db"][i].as_f64().unwrap()
}

async fn post_body(
    app: &TestApp,
    path: &str,
    content_type: &str,
    body: Vec<u8>,
) -> reqwest::Response {
    app.client
        .post(app.url(path))
        .header("content-type", content_type)
        .body(body)
        .send()
        .await
        .unwrap()
}

fn wav_16_bit(samples: &[f64], full_scale: f64, channels: u16) -> Vec<u8> {
    let spec = hound::WavSpec {
        channels,
        sample_rate: RATE as u32,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    let mut bytes = std::io::Cursor::new(Vec::new());
    let mut writer = hound::WavWriter::new(&mut bytes, spec).unwrap();
    for x in samples {
        for channel in 0..channels {
            // Channel 0 holds the signal, the others silence.
            let value = if channel == 0 { x / full_scale } else { 0.0 };
            writer
                .write_sample((value * 32768.0).round() as i16)
                .unwrap();
        }
    }
    writer.finalize().unwrap();
    bytes.into_inner()
}

/// A minute at 4096 Hz as JSON, as a `time_s,value` CSV table and as 16-bit WAV fits the default
/// body limit, and each reads the 1 mm/s sine at 31.5 Hz as 20·lg(1e-3/√2/5e-8) = 83.01 dB
/// (WAV within its quantisation) over the whole record; a silent channel has no band.
#[tokio::test]
async fn a_minute_at_4096_hz_in_every_body_format_gives_the_same_levels() {
    let app = spawn_app().await;
    let samples = minute_record();
    let expected = 20.0 * (1e-3 / 2f64.sqrt() / V0).log10();
    let json_body =
        serde_json::to_vec(&json!({"sampling_rate_hz": RATE, "samples": samples})).unwrap();
    let json_answer: Value = {
        let response =
            post_body(&app, "/spectra/time-history", "application/json", json_body).await;
        assert_eq!(response.status(), 200);
        response.json().await.unwrap()
    };
    assert!((level_at(&json_answer, 31.5) - expected).abs() < 0.1);
    assert_eq!(json_answer["record"]["samples"], 245_760);
    assert_eq!(json_answer["spectrum"]["reference"], "5e-8 m/s");

    let mut csv = String::from("time_s,value\n");
    for (i, x) in samples.iter().enumerate() {
        csv.push_str(&format!("{},{x:e}\n", i as f64 / RATE));
    }
    let response = post_body(
        &app,
        "/spectra/time-history",
        "text/csv",
        csv.clone().into_bytes(),
    )
    .await;
    let status = response.status();
    let csv_answer: Value = response.json().await.unwrap();
    assert_eq!(status, 200, "{csv_answer}");
    assert_eq!(csv_answer["spectrum"], json_answer["spectrum"]);
    // The same table as European spreadsheets write it: semicolons and decimal commas.
    let european = csv.replace(',', ";").replace('.', ",");
    let response = post_body(
        &app,
        "/spectra/time-history",
        "text/csv",
        european.into_bytes(),
    )
    .await;
    let status = response.status();
    let european_answer: Value = response.json().await.unwrap();
    assert_eq!(status, 200, "{european_answer}");
    assert_eq!(european_answer["spectrum"], json_answer["spectrum"]);
    // One column of decimal-comma values: its commas separate nothing, so they are decimal
    // commas, not a second cell (which "has 2 fields; the table has 1" said on every line).
    let mut one_column = String::from("value\r\n");
    for x in &samples {
        one_column.push_str(&format!("{x:e}\r\n").replace('.', ","));
    }
    let response = post_body(
        &app,
        &format!("/spectra/time-history?sampling_rate_hz={RATE}"),
        "text/csv",
        one_column.into_bytes(),
    )
    .await;
    let status = response.status();
    let one_column_answer: Value = response.json().await.unwrap();
    assert_eq!(status, 200, "{one_column_answer}");
    assert_eq!(one_column_answer["spectrum"], json_answer["spectrum"]);

    // Full scale 2 mm/s: `calibration` is 2 in mm/s; channel 1 of 2 is silent.
    let wav = wav_16_bit(&samples, 2e-3, 2);
    let response = post_body(
        &app,
        "/spectra/time-history?unit=mm/s&calibration=2&channel=0",
        "audio/wav",
        wav.clone(),
    )
    .await;
    assert_eq!(response.status(), 200);
    let wav_answer: Value = response.json().await.unwrap();
    assert!((level_at(&wav_answer, 31.5) - expected).abs() < 0.1);
    assert!((level_at(&wav_answer, 8.0) - level_at(&json_answer, 8.0)).abs() < 0.1);
    // The silent channel has no band at all: a 422 that says why, at the file.
    let response = post_body(&app, "/spectra/time-history?channel=1", "audio/wav", wav).await;
    let silent = problem_of(response, 422).await;
    assert_eq!(pointers(&silent), ["/wav"]);
    assert!(
        silent["errors"][0]["detail"]
            .as_str()
            .unwrap()
            .contains("no_signal")
    );
}

/// The answer's spectrum goes into `POST /tvi` unchanged, and a measurement that gives the
/// record itself as `velocity_time_history` has the same force density and TVIs.
#[tokio::test]
async fn the_levels_are_a_velocity_level_that_tvi_takes_and_tvi_takes_the_record_too() {
    let app = spawn_app().await;
    // 20 s at 4096 Hz of broadband noise shaped like a passage: every band has a level.
    let mut state: u64 = 12345;
    let samples: Vec<f64> = (0..(20.0 * RATE) as usize)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            1e-4 * ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
        })
        .collect();
    let record = json!({"sampling_rate_hz": RATE, "samples": samples, "window": {"start_s": 16.0, "end_s": 20.0}});
    let response = app.post("/spectra/time-history", &record).await;
    assert_eq!(response.status(), 200);
    let analysed: Value = response.json().await.unwrap();
    let mut by_levels = example_request();
    let transfer_mobility =
        by_levels["vehicles"][0]["measurements"][0]["transfer_mobility"].clone();
    let bands = analysed["spectrum"]["frequencies_hz"].clone();
    // The transfer mobility over the same bands as the velocity.
    let mut tm = json!({"frequencies_hz": [], "levels_db": []});
    for f in bands.as_array().unwrap() {
        let i = transfer_mobility["frequencies_hz"]
            .as_array()
            .unwrap()
            .iter()
            .position(|g| g == f);
        if let Some(i) = i {
            tm["frequencies_hz"].as_array_mut().unwrap().push(f.clone());
            tm["levels_db"]
                .as_array_mut()
                .unwrap()
                .push(transfer_mobility["levels_db"][i].clone());
        }
    }
    by_levels["vehicles"][0]["measurements"] =
        json!([{"velocity_level": analysed["spectrum"], "transfer_mobility": tm}]);
    by_levels["band_policy"] = json!("common");
    let mut by_record = by_levels.clone();
    by_record["vehicles"][0]["measurements"] =
        json!([{"velocity_time_history": record, "transfer_mobility": tm}]);
    let from_levels: Value = app.post_tvi(&by_levels).await.json().await.unwrap();
    let response = app.post_tvi(&by_record).await;
    assert_eq!(response.status(), 200);
    let from_record: Value = response.json().await.unwrap();
    assert_eq!(
        from_levels["vehicles"][0]["force_density"],
        from_record["vehicles"][0]["force_density"]
    );
    assert_eq!(
        from_levels["vehicles"][0]["tvi"],
        from_record["vehicles"][0]["tvi"]
    );
}

#[tokio::test]
async fn bad_records_are_answered_at_their_pointers() {
    let app = spawn_app().await;
    let cases = [
        (
            json!({"sampling_rate_hz": 0, "samples": [0.0, 1.0]}),
            "/sampling_rate_hz",
        ),
        (
            json!({"sampling_rate_hz": -4096, "samples": [0.0, 1.0]}),
            "/sampling_rate_hz",
        ),
        (json!({"sampling_rate_hz": 4096, "samples": []}), "/samples"),
        (
            json!({"sampling_rate_hz": 4096, "samples": [1.0]}),
            "/samples",
        ),
        (
            json!({"sampling_rate_hz": 4096, "samples": [0.0, 1e200, 0.0]}),
            "/samples/1",
        ),
        (
            json!({"sampling_rate_hz": 100, "samples": vec![0.0; 200], "window": {"start_s": 1.0, "end_s": 3.0}}),
            "/window/end_s",
        ),
        (
            json!({"sampling_rate_hz": 100, "samples": vec![0.0; 200], "window": {"start_s": -1.0, "end_s": 1.0}}),
            "/window/start_s",
        ),
        (
            json!({"sampling_rate_hz": 100, "samples": [0.0, 1.0], "unit": "g"}),
            "/unit",
        ),
        (
            json!({"sampling_rate_hz": 100, "samples": vec![0.1; 200], "window": "passage", "passage_threshold_db": -3}),
            "/passage_threshold_db",
        ),
        (
            json!({"sampling_rate_hz": 1000, "samples": vec![0.1; 500], "time_weighting": "1s"}),
            "/time_weighting",
        ),
    ];
    for (body, pointer) in cases {
        let response = app.post("/spectra/time-history", &body).await;
        let refused = problem_of(response, 422).await;
        assert!(
            pointers(&refused).contains(&pointer.to_string()),
            "{pointer}: {refused}"
        );
    }
    // NaN in CSV, an uneven time step, a missing rate.
    let csv = "time_s,value\n0,0.1\n0.001,NaN\n0.002,0.3\n0.0031,0.1\n";
    let refused = problem_of(
        post_body(&app, "/spectra/time-history", "text/csv", csv.into()).await,
        422,
    )
    .await;
    let found = pointers(&refused);
    assert!(
        found.contains(&"/csv/line/3/value".to_string()),
        "{refused}"
    );
    let one_column = "value\n0.1\n0.2\n";
    let refused = problem_of(
        post_body(&app, "/spectra/time-history", "text/csv", one_column.into()).await,
        422,
    )
    .await;
    assert_eq!(pointers(&refused), ["/query/sampling_rate_hz"]);
    // A rate that comes from the times is wrong at the times, never at a query parameter the
    // client did not send.
    for (csv, pointer) in [
        ("time_s,value\n", "/csv"),
        ("time_s,value\n0,0.1\n", "/csv"),
        (
            "time_s,value\n0,0.1\n1e-9,0.2\n2e-9,0.1\n",
            "/csv/line/3/time_s",
        ),
    ] {
        let refused = problem_of(
            post_body(&app, "/spectra/time-history", "text/csv", csv.into()).await,
            422,
        )
        .await;
        assert_eq!(pointers(&refused), [pointer], "{csv:?}: {refused}");
    }
    // A WAV that is not one, and a 64-bit float WAV (hound reads 32-bit float only).
    let response = post_body(
        &app,
        "/spectra/time-history",
        "audio/wav",
        b"RIFF0000WAVEfmt ".to_vec(),
    )
    .await;
    let refused = problem_of(response, 400).await;
    assert_eq!(refused["type"], "/problems/malformed-body");
    assert_eq!(pointers(&refused), ["/wav"]);
    let mut wav = wav_16_bit(&[0.0; 64], 1.0, 1);
    wav[20] = 3; // format tag IEEE float
    wav[34] = 64; // 64 bits per sample
    let refused = problem_of(
        post_body(&app, "/spectra/time-history", "audio/wav", wav).await,
        400,
    )
    .await;
    assert_eq!(pointers(&refused), ["/wav"]);
    // A query option with a JSON body, and a WAV channel the file lacks.
    let response = app
        .client
        .post(app.url("/spectra/time-history?sampling_rate_hz=100"))
        .json(&json!({"sampling_rate_hz": 100, "samples": [0.0, 1.0]}))
        .send()
        .await
        .unwrap();
    assert_eq!(
        pointers(&problem_of(response, 400).await),
        ["/query/sampling_rate_hz"]
    );
    let wav = wav_16_bit(&[0.0; 64], 1.0, 1);
    let refused = problem_of(
        post_body(&app, "/spectra/time-history?channel=2", "audio/wav", wav).await,
        422,
    )
    .await;
    assert_eq!(pointers(&refused), ["/query/channel"]);
    // A measurement of POST /tvi with both velocity sources, and a bad record inside one.
    let mut request = example_request();
    request["vehicles"][0]["measurements"][0]["velocity_time_history"] =
        json!({"sampling_rate_hz": 0, "samples": [0.0, 1.0]});
    let refused = problem_of(app.post_tvi(&request).await, 422).await;
    assert!(
        pointers(&refused).contains(&"/vehicles/0/measurements/0".to_string()),
        "{refused}"
    );
    let measurement = &mut request["vehicles"][0]["measurements"][0];
    measurement
        .as_object_mut()
        .unwrap()
        .remove("velocity_level");
    let refused = problem_of(app.post_tvi(&request).await, 422).await;
    assert_eq!(
        pointers(&refused),
        ["/vehicles/0/measurements/0/velocity_time_history/sampling_rate_hz"]
    );
}

async fn problem_of(response: reqwest::Response, status: u16) -> Value {
    problem(response, status).await
}

/// A short record at a low rate: the bands it cannot hold are listed with their reasons, and
/// the low bands it holds but whose filter has not settled are warned about.
#[tokio::test]
async fn what_a_record_cannot_give_is_said_band_by_band() {
    let app = spawn_app().await;
    let rate = 200.0;
    let samples: Vec<f64> = (0..(4.0 * rate) as usize)
        .map(|i| 1e-3 * (2.0 * std::f64::consts::PI * 20.0 * i as f64 / rate).sin())
        .collect();
    let answer: Value = app
        .post(
            "/spectra/time-history",
            &json!({"sampling_rate_hz": rate, "samples": samples}),
        )
        .await
        .json()
        .await
        .unwrap();
    let reasons: Vec<(f64, String)> = answer["dropped"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| {
            (
                d["frequency_hz"].as_f64().unwrap(),
                d["reason"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    // 45 % of 200 Hz is 90 Hz: 80 Hz (upper edge 89.1 Hz) is the last band.
    assert!(
        reasons.contains(&(100.0, "beyond_sampling_rate".into())),
        "{reasons:?}"
    );
    assert!(!reasons.iter().any(|(f, _)| *f == 80.0));
    assert!(
        reasons.contains(&(1.0, "not_settled".into())),
        "{reasons:?}"
    );
    let warned: Vec<&str> = answer["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w["kind"].as_str().unwrap())
        .collect();
    assert!(
        warned.contains(&"start_transient") && warned.contains(&"short_window"),
        "{warned:?}"
    );
    assert!(
        answer["filter"]
            .as_str()
            .unwrap()
            .contains("IEC 61260-1:2014 class 1")
    );
}

/// 24-bit PCM and 32-bit float WAV read the same levels as 16-bit (within its quantisation), and
/// the query's options apply: the passage window (the 4 s of the sine, plus the Slow decay) and
/// the Slow maximum, which after 4 s of a steady sine is its r.m.s. level less 1 − e^(−4) (0.08 dB).
#[tokio::test]
async fn wav_of_every_supported_sample_format_and_query_options() {
    let app = spawn_app().await;
    let rate = 2048u32;
    // 4 s of silence, 4 s of a 20 Hz sine of 0.5 of full scale, 4 s of silence.
    let samples: Vec<f64> = (0..12 * rate)
        .map(|i| {
            let t = f64::from(i) / f64::from(rate);
            if (4.0..8.0).contains(&t) {
                0.5 * (2.0 * std::f64::consts::PI * 20.0 * t).sin()
            } else {
                0.0
            }
        })
        .collect();
    let write = |format: hound::SampleFormat, bits: u16| -> Vec<u8> {
        let spec = hound::WavSpec {
            channels: 1,
            sample_rate: rate,
            bits_per_sample: bits,
            sample_format: format,
        };
        let mut bytes = std::io::Cursor::new(Vec::new());
        let mut writer = hound::WavWriter::new(&mut bytes, spec).unwrap();
        for x in &samples {
            match format {
                hound::SampleFormat::Float => writer.write_sample(*x as f32).unwrap(),
                hound::SampleFormat::Int => {
                    let full_scale = f64::from(1u32 << (bits - 1));
                    writer
                        .write_sample((x * full_scale).round() as i32)
                        .unwrap()
                }
            }
        }
        writer.finalize().unwrap();
        bytes.into_inner()
    };
    // Full scale 4 mm/s: the sine is 2 mm/s, 20·lg(2e-3/√2/5e-8) = 89.03 dB.
    let expected = 20.0 * (2e-3 / 2f64.sqrt() / V0).log10();
    let query = "/spectra/time-history?unit=mm/s&calibration=4&window=passage&time_weighting=slow";
    let mut leq_16_bit = None;
    for (format, bits) in [
        (hound::SampleFormat::Int, 16),
        (hound::SampleFormat::Int, 24),
        (hound::SampleFormat::Float, 32),
    ] {
        let response = post_body(&app, query, "audio/wav", write(format, bits)).await;
        assert_eq!(response.status(), 200, "{bits}-bit {format:?}");
        let answer: Value = response.json().await.unwrap();
        let start = answer["window"]["start_s"].as_f64().unwrap();
        let end = answer["window"]["end_s"].as_f64().unwrap();
        assert!(
            (4.0..4.4).contains(&start) && (8.0..9.0).contains(&end),
            "{}",
            answer["window"]
        );
        let leq = level_at(&answer, 20.0);
        let leq_16 = *leq_16_bit.get_or_insert(leq);
        assert!(
            (leq - leq_16).abs() < 0.01,
            "{bits}-bit {format:?}: {leq} vs {leq_16}"
        );
        let max = &answer["max_spectrum"];
        assert_eq!(max["time_weighting"], "slow");
        let i = max["spectrum"]["frequencies_hz"]
            .as_array()
            .unwrap()
            .iter()
            .position(|f| f.as_f64() == Some(20.0))
            .unwrap();
        let max_db = max["spectrum"]["levels_db"][i].as_f64().unwrap();
        assert!(
            (max_db - (expected - 0.08)).abs() < 0.1,
            "{bits}-bit {format:?}: {max_db}"
        );
        assert_eq!(answer["record"]["unit"], "mm/s");
    }
}

/// A WAV file holds numbers relative to its full scale: without `?calibration=` the answer warns
/// that full scale was taken as 1 in `unit`; with it, no such warning.
#[tokio::test]
async fn a_wav_body_without_calibration_is_warned_about() {
    let app = spawn_app().await;
    let samples: Vec<f64> = minute_record()
        .into_iter()
        .take(8 * RATE as usize)
        .collect();
    let wav = wav_16_bit(&samples, 2e-3, 1);
    let uncalibrated: Value = post_body(&app, "/spectra/time-history", "audio/wav", wav.clone())
        .await
        .json()
        .await
        .unwrap();
    let warning = &uncalibrated["warnings"][0];
    assert_eq!(warning["kind"], "uncalibrated", "{uncalibrated}");
    assert!(warning.get("frequency_hz").is_none(), "{warning}");
    let detail = warning["detail"].as_str().unwrap();
    assert!(
        detail.contains("?calibration=") && detail.contains("1 m/s"),
        "{detail}"
    );
    let calibrated: Value = post_body(
        &app,
        "/spectra/time-history?unit=mm/s&calibration=2",
        "audio/wav",
        wav,
    )
    .await
    .json()
    .await
    .unwrap();
    let kinds: Vec<&Value> = calibrated["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| &w["kind"])
        .collect();
    assert!(!kinds.contains(&&Value::from("uncalibrated")), "{kinds:?}");
}
