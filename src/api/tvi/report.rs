//! The printable report of `POST /tvi` (`Accept: text/html`): the inputs in brief, the profile
//! with its version and provenance, the ranking with classes and ΔTVI, the uncertainty where
//! vehicles were measured more than once, the figure, the warnings and notes; framed by
//! [`crate::api::http::html_report`].

use crate::api::http::canonical_request::CanonicalRequest;
use crate::api::http::html_report::{
    Cell, ReportPage, Table, db, definitions, figure, list, paragraph, parameters, render_page,
    section, serde_name, signed_db, subheading,
};
use crate::api::input::vehicle_source::source_in_words;
use crate::api::tvi::csv_answer::class_name;
use crate::api::tvi::dto::request::TviRequest;
use crate::api::tvi::dto::response::{Confidence, TviResponse, VehicleResult};
use crate::api::tvi::models::WeightingChoice;
use crate::api::tvi::report_transposition::transposition_section;
use crate::domain::classification::{Threshold, classify};

/// What the report says of the profile the vehicles were weighted with, taken from the profile
/// itself (the answer only names it).
pub(crate) struct ProfileDescription {
    pub description: String,
    pub limitations: String,
    /// (component, unit, source) of each of its terms.
    pub provenance: Vec<(String, String, String)>,
}

impl ProfileDescription {
    pub fn of(choice: &WeightingChoice<'_>) -> Self {
        let profile = match choice {
            WeightingChoice::Profile(profile) => *profile,
            WeightingChoice::Site { profile, .. } => profile.as_ref(),
            WeightingChoice::Custom(_) => {
                return ProfileDescription {
                    description: "W_F,1 and W_F,2 given in the request (`weighting`).".into(),
                    limitations: "As given: the service knows nothing of their provenance.".into(),
                    provenance: Vec::new(),
                };
            }
        };
        ProfileDescription {
            description: profile.description.into(),
            limitations: profile.limitations.into(),
            provenance: (profile.provenance.iter())
                .map(|p| (p.component.into(), p.unit.into(), p.source.clone()))
                .collect(),
        }
    }
}

/// Everything one report is made of.
pub(crate) struct TviReport<'a> {
    pub request: &'a TviRequest,
    /// The full answer (notes of a CSV body included).
    pub response: &'a TviResponse,
    pub profile: &'a ProfileDescription,
    /// The weighted force densities (paper Figure 4), as `Accept: image/svg+xml` answers them.
    pub figure_svg: &'a str,
    /// Which vehicles the figure draws, when not every one.
    pub figure_note: Option<&'a str>,
    pub canonical: &'a CanonicalRequest,
    pub computed_at: std::time::SystemTime,
}

/// The whole HTML document.
pub(crate) fn tvi_report(report: &TviReport<'_>) -> String {
    let response = report.response;
    let summary = format!(
        "{} vehicles weighted with profile {}, classified against {} and ranked by TVI_1 \
         (vibration, dB(W_m)) and TVI_2 (ground-borne noise, dB(A)).",
        response.vehicles.len(),
        profile_name(response),
        response.reference_vehicle
    );
    let transposition = transposition_section(response);
    render_page(&ReportPage {
        title: "Track-independent vehicle indicator (TVI): report",
        summary: &summary,
        sections: [
            inputs(report.request, response),
            profile(response, report.profile),
        ]
        .into_iter()
        .chain(transposition)
        .chain([
            ranking(response),
            force_densities(response),
            uncertainty(response),
            section(
                "figures",
                "Figures",
                &figure(
                    report.figure_svg,
                    &format!(
                        "Weighted force densities L_F + W_F,1 (left) and L_F + W_F,2 (right) \
                         of each vehicle per one-third-octave band: their energetic sums are \
                         TVI_1 and TVI_2 (the paper's Figure 4).{}",
                        report
                            .figure_note
                            .map(|note| format!(" {note}"))
                            .unwrap_or_default()
                    ),
                ),
            ),
            warnings(response),
        ])
        .collect(),
        canonical: report.canonical,
        computed_at: report.computed_at,
        project: (report.request.project.iter())
            .flat_map(|project| project.texts())
            .map(|(name, _, text)| (name, text))
            .collect(),
    })
}

fn profile_name(response: &TviResponse) -> String {
    match response.profile.version {
        Some(version) => format!("{}@{version}", response.profile.id),
        None => response.profile.id.clone(),
    }
}

fn bands_hz(bands: &[f64]) -> String {
    match (bands.first(), bands.last()) {
        (Some(first), Some(last)) => format!("{} bands, {first}–{last} Hz", bands.len()),
        _ => "none".into(),
    }
}

fn inputs(request: &TviRequest, response: &TviResponse) -> String {
    let vehicles = Table {
        head: [
            "Vehicle",
            "Label",
            "Source of the force density",
            "Bands of L_F",
        ]
        .map(String::from)
        .to_vec(),
        rows: (request.vehicles.iter().zip(&response.vehicles))
            .map(|(given, result)| {
                vec![
                    Cell::Text(given.id.clone()),
                    Cell::Text(given.label.clone().unwrap_or_default()),
                    Cell::Text(source_in_words(given)),
                    Cell::Text(bands_hz(&result.force_density.frequencies_hz)),
                ]
            })
            .collect(),
    };
    let thresholds = &response.thresholds_db;
    let options = definitions(&[
        ("Reference vehicle", response.reference_vehicle.clone()),
        ("Band policy", serde_name(response.band_policy)),
        ("Mean of several measurements", serde_name(response.mean)),
        (
            "Class thresholds",
            format!(
                "±{} dB (vibration), ±{} dB (noise)",
                thresholds.vibration, thresholds.noise
            ),
        ),
        (
            "Bands summed, TVI_1",
            bands_hz(&response.bands.vibration.used_hz),
        ),
        (
            "Bands summed, TVI_2",
            bands_hz(&response.bands.noise.used_hz),
        ),
    ]);
    section(
        "inputs",
        "Inputs",
        &(vehicles.to_html() + &subheading("Options") + &options),
    )
}

fn profile(response: &TviResponse, description: &ProfileDescription) -> String {
    let items = vec![
        ("Profile", response.profile.id.clone()),
        (
            "Version",
            (response.profile.version).map_or("none (custom)".into(), |v| v.to_string()),
        ),
        ("Description", description.description.clone()),
        ("Limitations", description.limitations.clone()),
    ];
    let site = (response.profile.site.as_ref())
        .map(|site| parameters(&serde_json::to_value(site).unwrap_or_default()))
        .unwrap_or_default();
    let items: Vec<(String, String)> = (items.into_iter())
        .map(|(term, description)| (term.to_string(), description))
        .chain(
            site.into_iter()
                .map(|(name, value)| (format!("Site: {name}"), value)),
        )
        .collect();
    let provenance = Table {
        head: ["Component", "Unit", "Source"].map(String::from).to_vec(),
        rows: (description.provenance.iter())
            .map(|(component, unit, source)| {
                vec![
                    Cell::Text(component.clone()),
                    Cell::Text(unit.clone()),
                    Cell::Text(source.clone()),
                ]
            })
            .collect(),
    };
    let provenance = match provenance.rows.is_empty() {
        true => paragraph("No provenance: the weighting was given in the request."),
        false => provenance.to_html(),
    };
    section(
        "profile",
        "Weighting profile",
        &(definitions(&items) + &subheading("Provenance") + &provenance),
    )
}

fn ranking(response: &TviResponse) -> String {
    let index: std::collections::HashMap<&str, &VehicleResult> = (response.vehicles.iter())
        .map(|v| (v.id.as_str(), v))
        .collect();
    let by_id = |id: &String| index.get(id.as_str()).copied();
    let thresholds = response.thresholds_db;
    let head = [
        "Rank TVI_1",
        "Vehicle",
        "Label",
        "TVI_1 dB(W_m)",
        "ΔTVI_1 dB",
        "Class, vibration",
        "TVI_2 dB(A)",
        "ΔTVI_2 dB",
        "Class, noise",
        "Rank TVI_2",
    ];
    let row = |v: &VehicleResult| {
        vec![
            Cell::Number(v.rank.vibration.to_string()),
            Cell::Text(v.id.clone()),
            Cell::Text(v.label.clone().unwrap_or_default()),
            Cell::Number(db(v.tvi.vibration_db)),
            Cell::Number(decisive_delta_db(
                v.delta_tvi.vibration_db,
                thresholds.vibration,
            )),
            Cell::Text(class_name(v.class.vibration).into()),
            Cell::Number(db(v.tvi.noise_dba)),
            Cell::Number(decisive_delta_db(v.delta_tvi.noise_db, thresholds.noise)),
            Cell::Text(class_name(v.class.noise).into()),
            Cell::Number(v.rank.noise.to_string()),
        ]
    };
    let table = Table {
        head: head.map(String::from).to_vec(),
        rows: response
            .ranking
            .vibration
            .iter()
            .filter_map(by_id)
            .map(row)
            .collect(),
    };
    let explanation = paragraph(&format!(
        "Ordered by TVI_1, quietest first (rank 1; equal indicators share a rank). ΔTVI is a \
         vehicle's TVI minus that of the reference vehicle {}. The class is decided on the \
         unrounded ΔTVI: lower when ΔTVI ≤ −{v} dB (vibration) or ≤ −{n} dB (noise), higher \
         when ΔTVI ≥ +{v} dB or ≥ +{n} dB, comparable between. By TVI_2 the order is: {}. \
         Levels are rounded to 0.1 dB; a ΔTVI is shown with as many decimals as its class \
         needs (−1.49 against ±1.5 dB is comparable); the JSON answer has them unrounded.",
        response.reference_vehicle,
        response.ranking.noise.join(", "),
        v = thresholds.vibration,
        n = thresholds.noise,
    ));
    section("ranking", "Ranking", &(table.to_html() + &explanation))
}

/// How many vehicles one force-density table shows side by side: a printed page's width.
const VEHICLES_PER_TABLE: usize = 8;

/// Every vehicle's force density L_F per band, dB re 1 N/√m: what the TVIs were weighted from,
/// in tables of a few vehicles each.
fn force_densities(response: &TviResponse) -> String {
    let mut bands: Vec<f64> = (response.vehicles.iter())
        .flat_map(|v| v.force_density.frequencies_hz.iter().copied())
        .collect();
    bands.sort_by(f64::total_cmp);
    bands.dedup();
    let tables: String = (response.vehicles.chunks(VEHICLES_PER_TABLE))
        .map(|vehicles| {
            let level = |v: &VehicleResult, band: f64| {
                let spectrum = &v.force_density;
                (spectrum.frequencies_hz.iter().position(|&f| f == band))
                    .and_then(|i| spectrum.levels_db.get(i))
                    .map_or("–".into(), |&level| db(level))
            };
            Table {
                head: std::iter::once("Band Hz".to_string())
                    .chain(vehicles.iter().map(|v| v.id.clone()))
                    .collect(),
                rows: (bands.iter())
                    .map(|&band| {
                        std::iter::once(Cell::Number(band.to_string()))
                            .chain(vehicles.iter().map(|v| Cell::Number(level(v, band))))
                            .collect()
                    })
                    .collect(),
            }
            .to_html()
        })
        .collect();
    let explanation = paragraph(
        "L_F in dB re 1 N/√m per one-third-octave band, as the TVIs were weighted from it \
         (measured, the mean of a vehicle's measurements; or predicted by the vehicle model), \
         rounded to 0.1 dB.",
    );
    section(
        "force-densities",
        "Force densities",
        &(tables + &explanation),
    )
}

/// A ΔTVI with the decimals that decide its class: 0.1 dB, or more where rounding to 0.1 dB
/// would put it on or across the threshold (−1.492 against ±1.5 dB is "−1.49", not "−1.5").
pub(crate) fn decisive_delta_db(delta_db: f64, threshold_db: f64) -> String {
    let Some(threshold) = Threshold::new(threshold_db) else {
        return signed_db(delta_db);
    };
    let class = |value: f64| classify(value, threshold);
    let exact = class(delta_db);
    (1..=6)
        .map(|decimals| {
            let scale = 10f64.powi(decimals);
            ((delta_db * scale).round() / scale, decimals as usize)
        })
        .find(|&(rounded, _)| {
            class(rounded) == exact && (rounded.abs() - threshold_db).abs() > 1e-9
        })
        // Only a ΔTVI on the threshold itself (within 1e-6 dB) has none: it is that class.
        .map_or_else(
            || signed_db(delta_db),
            |(rounded, decimals)| signed_with(rounded, decimals),
        )
}

/// `value` with its sign and `decimals` decimals ("+1.25", "−0.4", "0.0").
fn signed_with(value: f64, decimals: usize) -> String {
    let text = format!("{:.*}", decimals, value);
    match text.strip_prefix('-') {
        Some(magnitude) if magnitude.chars().any(|c| c.is_ascii_digit() && c != '0') => {
            format!("\u{2212}{magnitude}")
        }
        Some(magnitude) => magnitude.to_string(),
        None if text.chars().all(|c| c == '0' || c == '.') => text,
        None => format!("+{text}"),
    }
}

fn confidence_name(confidence: Confidence) -> String {
    serde_name(confidence).replace('_', " ")
}

fn interval(ci95: Option<[f64; 2]>) -> String {
    ci95.map_or("–".into(), |[low, high]| {
        format!("{} to {}", signed_db(low), signed_db(high))
    })
}

/// Standard deviations and 95 % intervals, for the vehicles measured more than once.
fn uncertainty(response: &TviResponse) -> String {
    let measured: Vec<&VehicleResult> = (response.vehicles.iter())
        .filter(|v| v.tvi.count > 1)
        .collect();
    if measured.is_empty() {
        return section(
            "uncertainty",
            "Uncertainty",
            &paragraph("No vehicle was measured more than once: no spread or interval to report."),
        );
    }
    let std = |s: Option<f64>| s.map_or("–".into(), db);
    let table = Table {
        head: [
            "Vehicle",
            "Measurements",
            "Std TVI_1 dB",
            "ΔTVI_1 95 % interval",
            "Confidence, vibration",
            "Std TVI_2 dB",
            "ΔTVI_2 95 % interval",
            "Confidence, noise",
        ]
        .map(String::from)
        .to_vec(),
        rows: (measured.iter())
            .map(|v| {
                vec![
                    Cell::Text(v.id.clone()),
                    Cell::Number(v.tvi.count.to_string()),
                    Cell::Number(std(v.tvi.vibration_std_db)),
                    Cell::Text(interval(v.delta_tvi.vibration_ci95_db)),
                    Cell::Text(confidence_name(v.confidence.vibration)),
                    Cell::Number(std(v.tvi.noise_std_db)),
                    Cell::Text(interval(v.delta_tvi.noise_ci95_db)),
                    Cell::Text(confidence_name(v.confidence.noise)),
                ]
            })
            .collect(),
    };
    let explanation = paragraph(
        "Sample standard deviations of the per-measurement TVIs; Welch's t intervals of the \
         difference to the reference vehicle, when both were measured at least twice.",
    );
    section(
        "uncertainty",
        "Uncertainty",
        &(table.to_html() + &explanation),
    )
}

fn warnings(response: &TviResponse) -> String {
    let warnings: Vec<String> = (response.vehicles.iter())
        .flat_map(|v| v.warnings.iter().map(move |w| (v, w)))
        .map(|(v, w)| format!("{}: {}", v.id, w.in_words()))
        .collect();
    section(
        "warnings",
        "Warnings and notes",
        &(subheading("Warnings")
            + &list(&warnings, "None.")
            + &subheading("Notes")
            + &list(&response.notes, "None.")),
    )
}

#[cfg(test)]
mod tests {
    use super::decisive_delta_db;

    /// A ΔTVI shows the decimals its class is decided by (method §7: lower at ΔTVI ≤ −t,
    /// higher at ≥ +t, comparable between): never a rounded value on or across the threshold.
    #[test]
    fn a_delta_near_its_threshold_keeps_the_decimals_that_decide_its_class() {
        assert_eq!(decisive_delta_db(-1.492, 1.5), "\u{2212}1.49");
        assert_eq!(decisive_delta_db(1.4996, 1.5), "+1.4996");
        assert_eq!(decisive_delta_db(-1.55, 1.5), "\u{2212}1.6");
        // On the threshold itself: lower, and shown as it is.
        assert_eq!(decisive_delta_db(-1.5, 1.5), "\u{2212}1.5");
        assert_eq!(decisive_delta_db(0.96, 1.0), "+0.96");
        assert_eq!(decisive_delta_db(2.34, 1.0), "+2.3");
        assert_eq!(decisive_delta_db(0.0, 1.0), "0.0");
        assert_eq!(decisive_delta_db(-0.04, 1.0), "0.0");
    }
}
