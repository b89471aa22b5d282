//! The printable report of `POST /levels` (`Accept: text/html`): the inputs in brief, each
//! situation's site and building with the building's provenance, the levels per situation,
//! distance and vehicle with their differences to the reference vehicle, a figure per
//! situation, the criteria's sources and the warnings; framed by
//! [`crate::api::http::html_report`].

use crate::domain::building;
use crate::domain::profile::SITE_MODEL_VERSION;

use crate::api::http::canonical_request::CanonicalRequest;
use crate::api::http::html_report::{
    Cell, ReportPage, Table, db, definitions, figure, list, paragraph, parameters, render_page,
    section, serde_name, signed_db, subheading,
};
use crate::api::http::problem::ApiError;
use crate::api::http::svg::{Panel, Series, render_svg};
use crate::api::input::spectrum::Spectrum;
use crate::api::input::vehicle_source::source_in_words;
use crate::api::input::warning::Warning;
use crate::api::levels::dto::{DinVerdict, LevelsRequest, LevelsResponse, SituationLevels};

/// The whole HTML document.
pub(crate) fn levels_report(
    request: &LevelsRequest,
    response: &LevelsResponse,
    canonical: &CanonicalRequest,
) -> Result<String, ApiError> {
    let summary = format!(
        "Floor vibration and ground-borne noise of {} vehicles in {} situations, with their \
         differences to the reference vehicle {} (the paper's Table 6).",
        request.vehicles.len(),
        response.situations.len(),
        response.reference_vehicle
    );
    let mut sections = vec![inputs(request, response)];
    sections.extend(response.situations.iter().enumerate().map(situation));
    sections.push(figures(response)?);
    sections.push(warnings(response));
    Ok(render_page(&ReportPage {
        title: "Building levels: report",
        summary: &summary,
        sections,
        canonical,
        computed_at: std::time::SystemTime::now(),
        project: Vec::new(),
    }))
}

fn inputs(request: &LevelsRequest, response: &LevelsResponse) -> String {
    let vehicles = Table {
        head: ["Vehicle", "Label", "Source of the force density"]
            .map(String::from)
            .to_vec(),
        rows: (request.vehicles.iter())
            .map(|v| {
                vec![
                    Cell::Text(v.id.clone()),
                    Cell::Text(v.label.clone().unwrap_or_default()),
                    Cell::Text(source_in_words(v)),
                ]
            })
            .collect(),
    };
    let mut options = vec![
        ("Reference vehicle", response.reference_vehicle.clone()),
        (
            "Model vehicles predicted on",
            serde_name(response.model_force_density),
        ),
        (
            "W_m convention of the vibration levels",
            serde_name(response.vibration_weighting),
        ),
        ("Band policy", serde_name(request.band_policy)),
        ("Mean of several measurements", serde_name(request.mean)),
        (
            "Transfer mobilities",
            format!(
                "the 2.5-D track–ground model, site model version {SITE_MODEL_VERSION}, one \
                 per situation and distance"
            ),
        ),
    ];
    let criteria =
        (response.criteria_sources.iter()).map(|c| (c.criterion.as_str(), c.source.clone()));
    options.extend(criteria);
    section(
        "inputs",
        "Inputs",
        &(vehicles.to_html() + &subheading("Options") + &definitions(&options)),
    )
}

/// The provenance of a catalogue building's terms; a building given in the request has none.
fn building_provenance(id: &str) -> String {
    let Some(catalogued) = building::building(id) else {
        return paragraph("Terms given in the request: the service knows nothing of their source.");
    };
    let mut rows: Vec<Vec<Cell>> = (catalogued.components.iter())
        .map(|c| {
            vec![
                Cell::Text(format!("C_b^vib: {}", c.name)),
                Cell::Text(c.source.into()),
            ]
        })
        .collect();
    rows.push(vec![
        Cell::Text("C_b4".into()),
        Cell::Text(catalogued.room_radiation_source.into()),
    ]);
    paragraph(&format!("{}: {}", catalogued.name, catalogued.description))
        + &Table {
            head: ["Term", "Source"].map(String::from).to_vec(),
            rows,
        }
        .to_html()
}

fn din_name(verdict: Option<DinVerdict>) -> String {
    verdict.map_or(String::new(), |v| serde_name(v).replace('_', " "))
}

fn situation((index, situation): (usize, &SituationLevels)) -> String {
    let site = serde_json::to_value(&situation.site).unwrap_or_default();
    let mut about: Vec<(String, String)> = (parameters(&site).into_iter())
        .map(|(name, value)| (format!("Site: {name}"), value))
        .collect();
    about.push(("Building".into(), situation.building.id.clone()));
    about.push((
        "C_b4 (floor velocity to room noise)".into(),
        format!("{} dB", db(situation.building.room_radiation_db)),
    ));
    let about = definitions(&about);
    let head = [
        "Distance m",
        "Vehicle",
        "Vibration dB(W_m)",
        "Δ vibration dB",
        "Noise dB(A)",
        "Δ noise dB",
        "Criteria exceeded",
        "DIN 4150-2",
    ];
    let rows = (situation.distances.iter())
        .flat_map(|d| d.vehicles.iter().map(move |v| (d.distance_m, v)))
        .map(|(distance_m, v)| {
            vec![
                Cell::Number(distance_m.to_string()),
                Cell::Text(v.id.clone()),
                Cell::Number(db(v.vibration_db)),
                Cell::Number(signed_db(v.delta_vibration_db)),
                Cell::Number(db(v.noise_dba)),
                Cell::Number(signed_db(v.delta_noise_db)),
                Cell::Text(v.exceeds.join(", ")),
                Cell::Text(din_name(v.din_4150_2)),
            ]
        })
        .collect();
    let table = Table {
        head: head.map(String::from).to_vec(),
        rows,
    };
    section(
        &format!("situation-{index}"),
        &format!("Situation {}", situation.id),
        &(about
            + &table.to_html()
            + &paragraph(
                "Overall levels: floor vibration W_m-weighted over 1–80 Hz (re 5e-8 m/s), room \
                 noise A-weighted over 1–250 Hz (re 2e-5 Pa), rounded to 0.1 dB; Δ is the \
                 difference to the reference vehicle at the same situation and distance.",
            )
            + &subheading("Building provenance")
            + &building_provenance(&situation.building.id)),
    )
}

fn points(spectrum: &Spectrum) -> Vec<(f64, f64)> {
    (spectrum.frequencies_hz.iter().copied())
        .zip(spectrum.levels_db.iter().copied())
        .collect()
}

/// Per situation, at its first distance: each vehicle's weighted floor velocity and room noise
/// per band (their energetic sums are the overall levels of the table).
fn figures(response: &LevelsResponse) -> Result<String, ApiError> {
    let mut html = String::new();
    for situation in &response.situations {
        let Some(first) = situation.distances.first() else {
            continue;
        };
        let series = |spectrum: fn(&_) -> &Spectrum| {
            (first.vehicles.iter())
                .map(|v| Series {
                    name: v.id.clone(),
                    points: points(spectrum(v)),
                })
                .collect()
        };
        let panels = [
            Panel {
                title: format!(
                    "{} at {} m: floor vibration",
                    situation.id, first.distance_m
                ),
                y_label: "dB(W_m) re 5e-8 m/s".into(),
                series: series(|v| &v.weighted_floor_velocity),
            },
            Panel {
                title: format!("{} at {} m: room noise", situation.id, first.distance_m),
                y_label: "dB(A) re 2e-5 Pa".into(),
                series: series(|v| &v.weighted_room_noise),
            },
        ];
        let svg = render_svg(&panels)
            .map_err(|e| ApiError::Internal(format!("drawing the figure: {e}")))?;
        html += &figure(
            &svg,
            &format!(
                "Situation {} at {} m: W_m-weighted floor velocity (left) and A-weighted room \
                 noise (right) of each vehicle per one-third-octave band.",
                situation.id, first.distance_m
            ),
        );
    }
    Ok(section("figures", "Figures", &html))
}

fn warnings(response: &LevelsResponse) -> String {
    let warnings: Vec<String> = response.warnings.iter().map(Warning::in_words).collect();
    section("warnings", "Warnings", &list(&warnings, "None."))
}
