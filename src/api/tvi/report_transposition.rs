//! The report's section on a transposition: the sites (grounds given or identified, with the
//! fit), and per measured vehicle its ΔTVI as measured beside the transposed one.

use crate::api::http::html_report::{Cell, Table, db, section, signed_db};
use crate::api::input::site::dto::GroundInput;
use crate::api::tvi::csv_answer::class_name;
use crate::api::tvi::dto::response::{TranspositionSite, TviResponse};

fn ground_in_words(ground: &GroundInput) -> String {
    let material = |s: Option<f64>, p: Option<f64>, zeta: Option<f64>| {
        format!(
            "c_s {:.0} m/s, c_p {:.0} m/s, damping {:.3}",
            s.unwrap_or(f64::NAN),
            p.unwrap_or(f64::NAN),
            zeta.unwrap_or(f64::NAN)
        )
    };
    match (&ground.layers, &ground.halfspace) {
        (Some(layers), Some(halfspace)) => {
            let layers: Vec<String> = layers
                .iter()
                .map(|l| {
                    format!(
                        "{:.1} m of {}",
                        l.thickness_m,
                        material(l.s_wave_m_s, l.p_wave_m_s, l.damping_ratio)
                    )
                })
                .collect();
            format!(
                "{} over {}",
                layers.join(", "),
                material(
                    halfspace.s_wave_m_s,
                    halfspace.p_wave_m_s,
                    halfspace.damping_ratio
                )
            )
        }
        _ => material(ground.s_wave_m_s, ground.p_wave_m_s, ground.damping_ratio),
    }
}

fn site_row(id: &str, site: &TranspositionSite) -> Vec<Cell> {
    let (how, misfit) = match &site.identification {
        Some(found) => (
            format!(
                "identified from its TM_L ({} evaluations)",
                found.evaluations
            ),
            db(found.rms_misfit_db),
        ),
        None => ("given".to_string(), String::new()),
    };
    vec![
        Cell::Text(id.to_string()),
        Cell::Text(
            serde_json::to_value(site.track.kind)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default(),
        ),
        Cell::Text(ground_in_words(&site.ground)),
        Cell::Text(how),
        Cell::Number(misfit),
    ]
}

/// The section, when the answer has a transposition.
pub(crate) fn transposition_section(response: &TviResponse) -> Option<String> {
    let transposition = response.transposition.as_ref()?;
    let mut sites: Vec<Vec<Cell>> = transposition
        .sites
        .iter()
        .map(|(id, site)| site_row(id, site))
        .collect();
    if let Some(target) = &transposition.target_site {
        sites.push(site_row(&format!("{} (target)", transposition.to), target));
    }
    let sites = Table {
        head: ["Site", "Track", "Ground", "Ground from", "rms misfit dB"]
            .map(String::from)
            .to_vec(),
        rows: sites,
    };
    let vehicles = Table {
        head: [
            "Vehicle",
            "Measured at",
            "ΔTVI_1 as measured",
            "ΔTVI_1 transposed",
            "ΔTVI_2 as measured",
            "ΔTVI_2 transposed",
            "Class, noise, as measured → transposed",
        ]
        .map(String::from)
        .to_vec(),
        rows: transposition
            .vehicles
            .iter()
            .filter_map(|t| {
                let result = response.vehicles.iter().find(|v| v.id == t.id)?;
                let mut measured_at: Vec<&str> =
                    t.measurements.iter().map(|m| m.site.as_str()).collect();
                measured_at.dedup();
                Some(vec![
                    Cell::Text(t.id.clone()),
                    Cell::Text(measured_at.join(", ")),
                    Cell::Number(signed_db(t.as_measured.delta_tvi.vibration_db)),
                    Cell::Number(signed_db(result.delta_tvi.vibration_db)),
                    Cell::Number(signed_db(t.as_measured.delta_tvi.noise_db)),
                    Cell::Number(signed_db(result.delta_tvi.noise_db)),
                    Cell::Text(format!(
                        "{} → {}",
                        class_name(t.as_measured.class.noise),
                        class_name(result.class.noise)
                    )),
                ])
            })
            .collect(),
    };
    let text = format!(
        "<p>Each measured force density was transposed to the site <strong>{}</strong> \
         (method §6): corrected band by band by L_F,model(target) − L_F,model(its site) of its \
         vehicle's model. The TVIs, classes and ranks of this report are the transposed ones; the \
         sites' grounds not given were identified from their own TM_L.</p>\n{}{}",
        crate::api::http::html_report::escape(&transposition.to),
        sites.to_html(),
        vehicles.to_html()
    );
    Some(section("transposition", "Sites and transposition", &text))
}
