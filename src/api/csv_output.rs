//! Answers as CSV tables (`Accept: text/csv`; `tvi-service compute --csv`): one row per vehicle
//! of a `POST /tvi` answer, in the order of the request.

use super::dto::tvi_response::{Class, TviAnswer};

/// The columns of the ranking table, in order.
pub const TVI_COLUMNS: [&str; 10] = [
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

fn class_name(class: Class) -> &'static str {
    match class {
        Class::Reference => "reference",
        Class::Lower => "lower",
        Class::Comparable => "comparable",
        Class::Higher => "higher",
    }
}

/// The ranking table of an answer (full, standard or summary alike). Numbers are written as the
/// JSON answer writes them (shortest round-trip decimals), so both hold the same text.
pub fn tvi_ranking_csv(answer: &TviAnswer) -> String {
    type Row<'a> = (&'a str, Option<&'a str>, [f64; 4], [Class; 2], [usize; 2]);
    let rows: Vec<Row<'_>> = match answer {
        TviAnswer::Response(response) => (response.vehicles.iter())
            .map(|v| {
                let (t, d) = (&v.tvi, &v.delta_tvi);
                let numbers = [t.vibration_db, t.noise_dba, d.vibration_db, d.noise_db];
                (
                    v.id.as_str(),
                    v.label.as_deref(),
                    numbers,
                    [v.class.vibration, v.class.noise],
                    [v.rank.vibration, v.rank.noise],
                )
            })
            .collect(),
        TviAnswer::Summary(summary) => (summary.vehicles.iter())
            .map(|v| {
                let (t, d) = (&v.tvi, &v.delta_tvi);
                let numbers = [t.vibration_db, t.noise_dba, d.vibration_db, d.noise_db];
                (
                    v.id.as_str(),
                    v.label.as_deref(),
                    numbers,
                    [v.class.vibration, v.class.noise],
                    [v.rank.vibration, v.rank.noise],
                )
            })
            .collect(),
    };
    let mut writer = csv::Writer::from_writer(Vec::new());
    writer.write_record(TVI_COLUMNS).expect("writes to memory");
    for (id, label, numbers, classes, ranks) in rows {
        let mut record: Vec<String> = vec![id.to_string(), label.unwrap_or("").to_string()];
        record.extend(
            numbers
                .iter()
                .map(|n| serde_json::to_string(n).expect("finite")),
        );
        record.extend(classes.iter().map(|&c| class_name(c).to_string()));
        record.extend(ranks.iter().map(usize::to_string));
        writer.write_record(&record).expect("writes to memory");
    }
    String::from_utf8(writer.into_inner().expect("writes to memory")).expect("CSV of UTF-8 fields")
}
