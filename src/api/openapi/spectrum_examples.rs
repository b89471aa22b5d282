//! An example for each use of the shared `Spectrum` schema: one example on the schema itself
//! would show a velocity level (re 5e-8 m/s) where a transfer mobility or a force density is
//! asked for. utoipa's `$ref` carries no example, so they are set on the serialised document
//! (OpenAPI 3.1 lets an `example` stand beside a `$ref`).

use serde_json::{Value, json};

use super::ordered_json::OrderedJson;

/// (schema, property, the property's example): levels at 50, 63 and 80 Hz from the committed
/// examples (`examples/`) and the nominal profile.
fn examples() -> [(&'static str, &'static str, Value); 13] {
    let bands = json!([50, 63, 80]);
    let spectrum = |levels: [f64; 3], reference: &str| json!({"frequencies_hz": bands, "levels_db": levels, "reference": reference});
    // examples/tvi-request.json, T1 at 16 m.
    let velocity = spectrum([60.6, 61.3, 61.4], "5e-8 m/s");
    let line_mobility = spectrum([-140.6, -142.0, -142.7], "1 (m/s)/(N/m^0.5)");
    [
        (
            "MeasurementWithLineMobility",
            "velocity_level",
            velocity.clone(),
        ),
        ("MeasurementWithImpacts", "velocity_level", velocity),
        (
            "MeasurementWithLineMobility",
            "transfer_mobility",
            line_mobility.clone(),
        ),
        (
            "RecordedMeasurementWithLineMobility",
            "transfer_mobility",
            line_mobility,
        ),
        // examples/tvi-request.json, T3.
        (
            "ForceDensityVehicle",
            "force_density",
            spectrum([60.5, 61.6, 58.7], "1 N/m^0.5"),
        ),
        (
            "VehicleResult",
            "force_density",
            spectrum([60.5, 61.6, 58.7], "1 N/m^0.5"),
        ),
        // examples/line-impacts.json, the impact at −30 m.
        (
            "Impact",
            "point_transfer_mobility",
            spectrum([-156.9, -157.9, -159.3], "1 (m/s)/N"),
        ),
        // examples/line-regression.json, the point at 4 m.
        (
            "RegressionPoint",
            "point_transfer_mobility",
            spectrum([-136.4, -134.4, -132.0], "1 (m/s)/N"),
        ),
        // examples/ground-identify.json, at 8 m.
        (
            "MeasuredMobility",
            "line_transfer_mobility",
            spectrum([-137.7, -139.0, -141.3], "1 (m/s)/(N/m^0.5)"),
        ),
        (
            "DistanceMobility",
            "line_transfer_mobility",
            spectrum([-137.7, -139.0, -141.3], "1 (m/s)/(N/m^0.5)"),
        ),
        (
            "LineMobilityResponse",
            "line_transfer_mobility",
            spectrum([-137.7, -139.0, -141.3], "1 (m/s)/(N/m^0.5)"),
        ),
        // The nominal profile's W_F,1 and W_F,2 (GET /profiles/nominal).
        (
            "Weighting",
            "vibration",
            spectrum([-18.7, -22.9, -25.8], "5e-8 (m/s)/(N/m^0.5)"),
        ),
        (
            "Weighting",
            "noise",
            spectrum([-28.8, -26.6, -23.0], "2e-5 Pa/(N/m^0.5)"),
        ),
    ]
}

/// Sets each example on its property; a property that is not a `Spectrum` reference (renamed, or
/// its schema changed) is a bug of this table, and panics (the OpenAPI tests build the document).
pub(crate) fn declare(document: &mut OrderedJson) {
    for (schema, property, example) in examples() {
        let at = format!("/components/schemas/{schema}/properties/{property}");
        let entry = document
            .object_at(&at)
            .unwrap_or_else(|| panic!("{at}: no such property"));
        assert!(
            matches!(entry.get("$ref"), Some(OrderedJson::Scalar(Value::String(r)))
                if r == "#/components/schemas/Spectrum"),
            "{at}: not a Spectrum"
        );
        entry.insert("example".into(), example.into());
    }
}
