//! Where a vehicle's force density comes from, in words: the inputs of a report (`POST /tvi`
//! and `POST /levels` with `Accept: text/html`).

use crate::api::input::vehicles::Vehicle;

/// "measured: 2 passage(s), … at 16 m", "force density given" or "predicted from …".
pub(crate) fn source_in_words(vehicle: &Vehicle) -> String {
    if let Some(measurements) = &vehicle.measurements {
        let time_histories = measurements
            .iter()
            .filter(|m| m.velocity_time_history.is_some())
            .count();
        let impact_lines = measurements
            .iter()
            .filter(|m| m.point_transfer_mobilities.is_some())
            .count();
        let mut distances: Vec<f64> = measurements.iter().filter_map(|m| m.distance_m).collect();
        distances.sort_by(f64::total_cmp);
        distances.dedup();
        let mut text = format!(
            "measured: {} passage(s), velocity level and line transfer mobility",
            measurements.len()
        );
        if !distances.is_empty() {
            let shown: Vec<String> = distances.iter().map(|d| d.to_string()).collect();
            text += &format!(" at {} m", shown.join(", "));
        }
        if time_histories > 0 {
            text += &format!("; {time_histories} velocity level(s) from recorded time histories");
        }
        if impact_lines > 0 {
            text += &format!("; {impact_lines} transfer mobility(ies) from hammer impacts");
        }
        text
    } else if let Some(model) = &vehicle.model {
        // No preset named is the default one (VehicleInput::preset).
        let preset = model.vehicle.preset.as_deref().unwrap_or("intercity");
        format!(
            "predicted from the vehicle's parameters: preset {preset}, {} km/h",
            model.speed_km_h
        )
    } else {
        "force density given".into()
    }
}
