//! `POST /tvi` with CSV bodies (`Content-Type: text/csv`) and CSV answers (`Accept: text/csv`).

use serde_json::Value;

use crate::helpers::{example_request, spawn_app};

const EXAMPLE_CSV: &str = include_str!("../../examples/tvi-request.csv");

async fn post_csv(app: &crate::helpers::TestApp, query: &str, body: &str) -> reqwest::Response {
    app.client
        .post(app.url(&format!("/tvi{query}")))
        .header("content-type", "text/csv")
        .body(body.to_string())
        .send()
        .await
        .unwrap()
}

#[tokio::test]
async fn the_example_csv_is_the_example_json_and_ranks_alike() {
    // examples/tvi-request.csv holds the README's six vehicles row by row; with the JSON
    // example's options as query parameters it must give the JSON example's answer.
    let app = spawn_app().await;
    let from_csv: Value = post_csv(&app, "?reference_vehicle=T1&profile=nominal", EXAMPLE_CSV)
        .await
        .json()
        .await
        .unwrap();
    let from_json: Value = app.post_tvi(&example_request()).await.json().await.unwrap();
    assert_eq!(from_csv["vehicles"].as_array().unwrap().len(), 6);
    for field in ["ranking", "reference_vehicle", "profile", "bands"] {
        assert_eq!(from_csv[field], from_json[field], "{field}");
    }
    for (csv, json) in from_csv["vehicles"]
        .as_array()
        .unwrap()
        .iter()
        .zip(from_json["vehicles"].as_array().unwrap())
    {
        for field in [
            "id",
            "label",
            "tvi",
            "delta_tvi",
            "class",
            "rank",
            "force_density",
        ] {
            assert_eq!(csv[field], json[field], "{} {field}", json["id"]);
        }
    }
}

#[tokio::test]
async fn an_accept_of_text_csv_answers_the_ranking_table() {
    let app = spawn_app().await;
    let json: Value = app.post_tvi(&example_request()).await.json().await.unwrap();
    let response = app
        .client
        .post(app.url("/tvi"))
        .header("accept", "text/csv")
        .json(&example_request())
        .send()
        .await
        .unwrap();
    assert_eq!(response.status(), 200);
    assert!(
        response.headers()["content-type"]
            .to_str()
            .unwrap()
            .starts_with("text/csv")
    );
    let table = response.text().await.unwrap();
    let mut reader = csv::Reader::from_reader(table.as_bytes());
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(
        header[..4],
        ["vehicle_id", "label", "tvi_1_db", "tvi_2_dba"]
    );
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 6);
    for (row, vehicle) in rows.iter().zip(json["vehicles"].as_array().unwrap()) {
        assert_eq!(&row[0], vehicle["id"].as_str().unwrap());
        // As the JSON writes them (within an ulp or so: serde_json's default float parsing,
        // used here, is not exact).
        let close = |i: usize, json: &Value| {
            (row[i].parse::<f64>().unwrap() - json.as_f64().unwrap()).abs() < 1e-12
        };
        assert!(close(2, &vehicle["tvi"]["vibration_db"]));
        assert!(close(5, &vehicle["delta_tvi"]["noise_db"]));
        assert_eq!(&row[6], vehicle["class"]["vibration"].as_str().unwrap());
        assert_eq!(
            row[9].parse::<u64>().unwrap(),
            vehicle["rank"]["noise"].as_u64().unwrap()
        );
    }
}

#[tokio::test]
async fn csv_errors_point_at_the_line_and_column() {
    let app = spawn_app().await;
    let header = "vehicle_id,source,measurement,frequency_hz,level_db\n";
    // Line 3: not a number; line 4: 11 Hz is no band centre (found by the usual validation
    // and pointed back at its line).
    let body = format!("{header}A,force_density,,10,60\nA,force_density,,12.5,x\n");
    let problem = crate::helpers::problem(post_csv(&app, "", &body).await, 422).await;
    assert_eq!(crate::helpers::pointers(&problem), ["/csv/line/3/level_db"]);
    let body = format!("{header}A,force_density,,10,60\nA,force_density,,11,61\n");
    let problem =
        crate::helpers::problem(post_csv(&app, "?band_policy=common", &body).await, 422).await;
    assert_eq!(
        crate::helpers::pointers(&problem),
        ["/csv/line/3/frequency_hz"]
    );
    // An unknown reference vehicle is an option of the query.
    let body = format!("{header}A,force_density,,10,60\n");
    let problem = crate::helpers::problem(
        post_csv(&app, "?reference_vehicle=Z&band_policy=common", &body).await,
        422,
    )
    .await;
    assert_eq!(
        crate::helpers::pointers(&problem),
        ["/query/reference_vehicle"]
    );
}

#[tokio::test]
async fn analyser_bands_outside_1_to_315_hz_are_refused_or_left_out_when_asked() {
    let app = spawn_app().await;
    let mut body = String::from("vehicle_id,source,measurement,frequency_hz,level_db\n");
    for n in -1..=43 {
        // 0.8 Hz … 20 kHz, as analysers export.
        let frequency = 10f64.powf(f64::from(n) / 10.0);
        body.push_str(&format!("A,force_density,,{frequency:.4},60\n"));
        body.push_str(&format!("B,force_density,,{frequency:.4},62\n"));
    }
    let refused = crate::helpers::problem(post_csv(&app, "", &body).await, 422).await;
    assert!(crate::helpers::pointers(&refused).contains(&"/csv/line/2/frequency_hz".to_string()));
    let answer: Value = post_csv(&app, "?outside_bands=ignore", &body)
        .await
        .json()
        .await
        .unwrap();
    // 45 bands per vehicle, 26 of them in 1–315 Hz: 19 rows of each vehicle left out.
    assert!(
        answer["notes"][0]
            .as_str()
            .unwrap()
            .starts_with("38 CSV rows"),
        "{}",
        answer["notes"]
    );
    let delta = answer["vehicles"][1]["delta_tvi"]["vibration_db"]
        .as_f64()
        .unwrap();
    assert!(
        (delta - 2.0).abs() < 1e-9,
        "B is 2 dB above A in every band: {delta}"
    );
}

#[tokio::test]
async fn csv_options_in_the_query_are_refused_with_a_json_body() {
    let app = spawn_app().await;
    let response = app
        .client
        .post(app.url("/tvi?band_policy=common"))
        .json(&example_request())
        .send()
        .await
        .unwrap();
    let problem = crate::helpers::problem(response, 400).await;
    assert_eq!(crate::helpers::pointers(&problem), ["/query/band_policy"]);
}

/// The rows of a CSV answer, by column name.
fn table(text: &str) -> (Vec<String>, Vec<csv::StringRecord>) {
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header = reader.headers().unwrap().iter().map(String::from).collect();
    (header, reader.records().map(Result::unwrap).collect())
}

#[tokio::test]
async fn spectra_endpoints_answer_their_bands_as_csv_too() {
    let app = spawn_app().await;
    let third_octave = serde_json::json!({"kind": "velocity_psd",
        "frequencies_hz": [8.0, 8.5, 9.0, 9.5, 10.0, 10.5, 11.0, 11.5, 12.0],
        "values": [1e-10, 1.2e-10, 1.5e-10, 2e-10, 2.2e-10, 2e-10, 1.6e-10, 1.3e-10, 1.1e-10]});
    let cases = [
        ("/spectra/third-octave", third_octave, "/spectrum"),
        (
            "/transfer-mobility/line",
            crate::helpers::example("line-impacts"),
            "/line_transfer_mobility",
        ),
        (
            "/transfer-mobility/predict",
            serde_json::json!({"track": {"type": "none"}, "distances_m": [8, 16],
                "bands_hz": [10, 20], "band_averaging": "centre"}),
            "/transfer_mobilities/1/line_transfer_mobility",
        ),
    ];
    for (path, body, spectrum_at) in cases {
        let json: Value = app.post(path, &body).await.json().await.unwrap();
        let response = app
            .client
            .post(app.url(path))
            .header("accept", "text/csv")
            .json(&body)
            .send()
            .await
            .unwrap();
        assert_eq!(response.status(), 200, "{path}");
        assert!(
            response.headers()["content-type"]
                .to_str()
                .unwrap()
                .starts_with("text/csv")
        );
        let (header, rows) = table(&response.text().await.unwrap());
        let spectrum = json.pointer(spectrum_at).unwrap();
        let levels = spectrum["levels_db"].as_array().unwrap();
        // predict: two distances, rows of the second after those of the first.
        let rows: Vec<_> = if header[0] == "distance_m" {
            rows.into_iter().filter(|r| &r[0] == "16.0").collect()
        } else {
            rows
        };
        assert_eq!(rows.len(), levels.len(), "{path}");
        let column = |name: &str| header.iter().position(|h| h == name).unwrap();
        for (row, level) in rows.iter().zip(levels) {
            let csv_level: f64 = row[column("level_db")].parse().unwrap();
            assert!((csv_level - level.as_f64().unwrap()).abs() < 1e-9, "{path}");
            assert_eq!(
                &row[column("reference")],
                spectrum["reference"].as_str().unwrap()
            );
        }
    }
}

/// The CSV answer says what the JSON answer's `notes` say: rows left out with
/// `outside_bands=ignore` are named in a `# note:` line after the table.
#[tokio::test]
async fn a_csv_answer_carries_the_notes_of_the_json_answer() {
    let app = spawn_app().await;
    let mut body = String::from("vehicle_id,source,measurement,frequency_hz,level_db\n");
    for frequency in [0.8, 1.0, 1.25, 20000.0] {
        body.push_str(&format!("A,force_density,,{frequency},60\n"));
    }
    let table = app
        .client
        .post(app.url("/tvi?outside_bands=ignore&band_policy=common&detail=summary"))
        .header("content-type", "text/csv")
        .header("accept", "text/csv")
        .body(body)
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    let lines: Vec<&str> = table.lines().collect();
    assert!(lines[0].starts_with("vehicle_id,"), "{table}");
    assert!(lines[1].starts_with("A,"), "{table}");
    assert_eq!(lines.len(), 3, "{table}");
    assert!(
        lines[2].starts_with("# note: 2 CSV rows") && lines[2].contains("0.8, 20000 Hz"),
        "{table}"
    );
    // Without notes the table is the table alone.
    let plain = post_csv_accepting_csv(&app, EXAMPLE_CSV).await;
    assert!(!plain.contains('#'), "{plain}");
}

async fn post_csv_accepting_csv(app: &crate::helpers::TestApp, body: &str) -> String {
    app.client
        .post(app.url("/tvi"))
        .header("content-type", "text/csv")
        .header("accept", "text/csv")
        .body(body.to_string())
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap()
}

/// The example table as a European spreadsheet exports it: cells separated by `delimiter`,
/// numbers with a decimal comma.
pub(crate) fn european(delimiter: u8) -> String {
    let mut reader = csv::Reader::from_reader(EXAMPLE_CSV.as_bytes());
    let mut writer = csv::WriterBuilder::new()
        .delimiter(delimiter)
        .from_writer(Vec::new());
    writer.write_record(reader.headers().unwrap()).unwrap();
    for record in reader.records() {
        let record = record.unwrap();
        let cells = record.iter().map(|cell| match cell.parse::<f64>() {
            Ok(_) => cell.replace('.', ","),
            Err(_) => cell.to_string(),
        });
        writer.write_record(cells).unwrap();
    }
    String::from_utf8(writer.into_inner().unwrap()).unwrap()
}

async fn tvis_of(response: reqwest::Response) -> Vec<(Value, Value)> {
    let status = response.status();
    let answer: Value = response.json().await.unwrap();
    assert_eq!(status, 200, "{answer}");
    answer["vehicles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| (v["id"].clone(), v["tvi"].clone()))
        .collect()
}

async fn post_csv_bytes(
    app: &crate::helpers::TestApp,
    query: &str,
    body: Vec<u8>,
) -> reqwest::Response {
    app.client
        .post(app.url(&format!("/tvi{query}")))
        .header("content-type", "text/csv")
        .body(body)
        .send()
        .await
        .unwrap()
}

#[tokio::test]
async fn european_csv_is_read_as_the_same_table() {
    // Semicolons or tabs between cells and decimal commas (German, French and Dutch Excel),
    // guessed from the header or given in the query, and UTF-16 with its byte-order mark (Excel's
    // "Unicode text"): the same vehicles and the same TVIs as the comma-separated table.
    let app = spawn_app().await;
    let expected = tvis_of(post_csv(&app, "", EXAMPLE_CSV).await).await;
    assert_eq!(expected.len(), 6);
    let semicolons = european(b';');
    assert!(semicolons.contains(";26,9;"), "{}", &semicolons[..200]);
    for (query, body) in [
        ("", semicolons.clone()),
        ("?delimiter=semicolon&decimal=comma", semicolons.clone()),
        ("", european(b'\t')),
    ] {
        assert_eq!(
            tvis_of(post_csv(&app, query, &body).await).await,
            expected,
            "{query}"
        );
    }
    let utf16: Vec<u8> = [0xFF, 0xFE]
        .into_iter()
        .chain(european(b'\t').encode_utf16().flat_map(u16::to_le_bytes))
        .collect();
    assert_eq!(
        tvis_of(post_csv_bytes(&app, "", utf16.clone()).await).await,
        expected
    );

    // Told what to do where it cannot be read.
    let detail = |problem: &Value| problem["errors"][0]["detail"].as_str().unwrap().to_string();
    let problem =
        crate::helpers::problem(post_csv_bytes(&app, "", utf16[2..].to_vec()).await, 400).await;
    assert!(
        detail(&problem).contains("UTF-16 without a byte-order mark"),
        "{problem}"
    );
    assert!(
        detail(&problem).contains("save the file as UTF-8"),
        "{problem}"
    );
    let problem =
        crate::helpers::problem(post_csv(&app, "?delimiter=comma", &semicolons).await, 422).await;
    assert!(
        detail(&problem).contains("give ?delimiter=semicolon"),
        "{problem}"
    );
    let problem =
        crate::helpers::problem(post_csv(&app, "?decimal=point", &semicolons).await, 422).await;
    assert_eq!(
        problem["errors"][0]["pointer"], "/csv/line/2/level_db",
        "{problem}"
    );
    assert!(detail(&problem).contains("26,9"), "{problem}");
}

#[tokio::test]
async fn a_table_whose_line_breaks_were_stripped_is_told_to_use_data_binary() {
    // `curl -d @file` strips the line breaks: one line of hundreds of cells.
    let app = spawn_app().await;
    let one_line = EXAMPLE_CSV.replace(['\n', '\r'], "");
    let problem = crate::helpers::problem(post_csv(&app, "", &one_line).await, 400).await;
    let detail = problem["errors"][0]["detail"].as_str().unwrap();
    assert!(detail.contains("--data-binary"), "{problem}");
    assert_eq!(problem["errors"][0]["pointer"], "/csv/line/1");
}

#[tokio::test]
async fn an_error_points_at_its_own_line_after_blank_lines_and_with_crlf() {
    // Excel ends lines with CRLF and exports may hold blank lines: the csv crate's own line of a
    // record was the line before it in both cases, so an error pointed at a neighbour.
    let app = spawn_app().await;
    let mut lines: Vec<String> = EXAMPLE_CSV.lines().map(str::to_string).collect();
    lines.insert(2, String::new());
    // Line 6 now (header, two rows, the blank line, two rows): its level is not a number.
    let mut cells: Vec<String> = lines[5].split(',').map(str::to_string).collect();
    let level = cells.len() - 2;
    cells[level] = "abc".into();
    lines[5] = cells.join(",");
    let body = lines.join("\r\n") + "\r\n";
    let problem = crate::helpers::problem(post_csv(&app, "", &body).await, 422).await;
    assert_eq!(
        problem["errors"][0]["pointer"], "/csv/line/6/level_db",
        "{problem}"
    );
}
