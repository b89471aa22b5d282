//! Answers as CSV tables (`Accept: text/csv`; `tvi-service compute --csv`): one row per vehicle
//! of a `POST /tvi` answer, in the order of the request, then its notes as `# note:` lines; one
//! row per band of the spectra of `/spectra/third-octave`, `/transfer-mobility/line` and
//! `/transfer-mobility/predict`.

use crate::api::input::assessment::Class;
use crate::api::tvi::dto::response::{TviAnswer, VehicleSummary};

/// The columns of the ranking table, in order.
pub(crate) const TVI_COLUMNS: [&str; 10] = [
    "vehicle_id",
    "label",
    "tvi_1_db",
    "tvi_2_dba",
    "delta_tvi_1_db",
    "delta_tvi_2_db",
    "class_vibration",
    "class_noise",
    "rank_vibration",
    "rank_noise",
];

/// The columns added with a transposition: where each vehicle was measured (site ids, space
/// separated) and its ΔTVI before the transposition (empty for a vehicle not measured).
pub(crate) const TRANSPOSITION_COLUMNS: [&str; 3] = [
    "measured_at",
    "delta_tvi_1_as_measured_db",
    "delta_tvi_2_as_measured_db",
];

pub(crate) fn class_name(class: Class) -> &'static str {
    match class {
        Class::Reference => "reference",
        Class::Lower => "lower",
        Class::Comparable => "comparable",
        Class::Higher => "higher",
    }
}

/// The ranking table of an answer (full, standard or summary alike). Numbers are written as the
/// JSON answer writes them (shortest round-trip decimals), so both hold the same text.
pub(crate) fn tvi_ranking_csv(answer: &TviAnswer) -> String {
    let vehicles: Vec<VehicleSummary> = match answer {
        TviAnswer::Response(response) => {
            response.vehicles.iter().map(VehicleSummary::from).collect()
        }
        TviAnswer::Summary(summary) => summary.vehicles.clone(),
    };
    // With a transposition, what it changed: the ΔTVI as measured and the sites, per vehicle.
    let transposition = match answer {
        TviAnswer::Response(response) => response.transposition.as_ref(),
        TviAnswer::Summary(_) => None,
    };
    let mut writer = csv::Writer::from_writer(Vec::new());
    let mut head: Vec<&str> = TVI_COLUMNS.to_vec();
    if transposition.is_some() {
        head.extend(TRANSPOSITION_COLUMNS);
    }
    writer.write_record(&head).expect("writes to memory");
    for v in &vehicles {
        let numbers = [
            v.tvi.vibration_db,
            v.tvi.noise_dba,
            v.delta_tvi.vibration_db,
            v.delta_tvi.noise_db,
        ];
        let mut record = vec![v.id.clone(), v.label.clone().unwrap_or_default()];
        record.extend(
            numbers
                .iter()
                .map(|n| serde_json::to_string(n).expect("finite")),
        );
        record.extend([class_name(v.class.vibration), class_name(v.class.noise)].map(String::from));
        record.extend([v.rank.vibration, v.rank.noise].map(|r| r.to_string()));
        if let Some(transposition) = transposition {
            let transposed = transposition.vehicles.iter().find(|t| t.id == v.id);
            record.extend(match transposed {
                Some(t) => {
                    let mut sites: Vec<&str> =
                        t.measurements.iter().map(|m| m.site.as_str()).collect();
                    sites.dedup();
                    [
                        sites.join(" "),
                        serde_json::to_string(&t.as_measured.delta_tvi.vibration_db)
                            .expect("finite"),
                        serde_json::to_string(&t.as_measured.delta_tvi.noise_db).expect("finite"),
                    ]
                }
                None => [String::new(), String::new(), String::new()],
            });
        }
        writer.write_record(&record).expect("writes to memory");
    }
    let mut table = String::from_utf8(writer.into_inner().expect("writes to memory"))
        .expect("CSV of UTF-8 fields");
    table.push_str(&notes_block(answer));
    table
}

/// The answer's notes (such as the CSV rows left out with `outside_bands=ignore`) as comment
/// lines after the table, `# note: …`, so that the table says what the JSON answer says; readers
/// skip them with their comment option (pandas `comment="#"`, the csv crate's `comment`).
fn notes_block(answer: &TviAnswer) -> String {
    let (notes, transposed_to) = match answer {
        TviAnswer::Response(response) => (
            &response.notes,
            response.transposition.as_ref().map(|t| t.to.clone()),
        ),
        TviAnswer::Summary(summary) => (&summary.notes, summary.transposed_to.clone()),
    };
    let transposed = transposed_to.map(|to| {
        format!(
            "# note: every measured force density is transposed to site {to}: the TVIs, classes \
             and ranks are the transposed ones\n"
        )
    });
    notes
        .iter()
        .map(|note| format!("# note: {}\n", note.replace(['\r', '\n'], " ")))
        .chain(transposed)
        .collect()
}
