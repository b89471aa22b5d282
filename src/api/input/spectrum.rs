//! One-third-octave spectra as they cross the API.

use crate::api::http::csv::json_number;
use crate::domain::bands::Band;
use crate::domain::reference::Quantity;
use crate::domain::reference::Reference;
use crate::domain::spectrum::BandSpectrum;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// Levels per one-third-octave band. Bands are named by nominal label (e.g. 31.5) or exact centre
/// (e.g. 31.6228) between 1 and 315 Hz, each at most once, in any order.
// No example here: each property that holds one has its own, in its quantity's reference
// (src/api/openapi/spectrum_examples.rs).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Spectrum {
    /// Band centre frequencies in Hz.
    #[serde(deserialize_with = "band_values")]
    pub frequencies_hz: Vec<f64>,
    /// Levels in dB re `reference`, one per frequency.
    #[serde(deserialize_with = "band_values")]
    pub levels_db: Vec<f64>,
    /// Reference of the levels. Optional on input, where it defaults to the paper's reference for
    /// the quantity; always present on output. Accepted: velocity level `5e-8 m/s` (default),
    /// `1e-9 m/s`, `1 uin/s` (VdB); line transfer mobility `1 (m/s)/(N/m^0.5)` (default),
    /// `1 (uin/s)/(lbf/in^0.5)`; force density `1 N/m^0.5` (default), `1 lbf/in^0.5`; W_F,1
    /// `5e-8 (m/s)/(N/m^0.5)`; W_F,2 `2e-5 Pa/(N/m^0.5)`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(schema_with = reference_schema)]
    pub reference: Option<String>,
}

/// Values that arrive with a spectrum, read with one allocation of their exact length: serde_json
/// gives a sequence no length, and a `Vec` grown from empty is moved four times on its way to the
/// 26 bands of a spectrum. Up to [`BANDS_ON_THE_STACK`] values wait on the stack; more (which a
/// valid spectrum never has, but the parse reports) grow as a `Vec` does.
fn band_values<'de, D: serde::Deserializer<'de>>(deserializer: D) -> Result<Vec<f64>, D::Error> {
    struct Values;
    impl<'de> serde::de::Visitor<'de> for Values {
        type Value = Vec<f64>;
        // serde's own word for a `Vec`, so that a wrong type reads as it did.
        fn expecting(&self, formatter: &mut std::fmt::Formatter) -> std::fmt::Result {
            formatter.write_str("a sequence")
        }
        fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<f64>, A::Error> {
            let mut head = [0.0; BANDS_ON_THE_STACK];
            for (len, slot) in head.iter_mut().enumerate() {
                match seq.next_element()? {
                    Some(value) => *slot = value,
                    None => return Ok(head[..len].to_vec()),
                }
            }
            let mut values = head.to_vec();
            while let Some(value) = seq.next_element()? {
                values.push(value);
            }
            Ok(values)
        }
    }
    deserializer.deserialize_seq(Values)
}

/// More than the 27 bands from 1 to 315 Hz.
const BANDS_ON_THE_STACK: usize = 32;

/// References that only answers carry: the axle forces, receptances and unevenness of
/// `POST /force-density/predict` (`api::force_density`).
pub(crate) const ANSWER_ONLY_REFERENCES: [&str; 3] = ["1 N", "1 m/N", "1 um"];

/// `reference` as the enum of every label the domain accepts (`domain::reference`), so that the
/// document cannot drift from what is parsed, and of those only answers carry.
fn reference_schema() -> utoipa::openapi::Object {
    let mut labels = crate::domain::reference::all_reference_labels();
    labels.extend(ANSWER_ONLY_REFERENCES);
    // Names for generated clients, whose own would be VALUE_0 … VALUE_14 (the labels are no
    // identifiers), one per label in its order.
    let names: Vec<String> = labels.iter().map(|label| enum_name(label)).collect();
    // null is accepted as "not given", as for any optional field.
    let values = labels
        .into_iter()
        .map(serde_json::Value::from)
        .chain([serde_json::Value::Null]);
    use utoipa::openapi::schema::{SchemaType, Type};
    utoipa::openapi::ObjectBuilder::new()
        .title(Some("Reference"))
        .extensions(Some(
            utoipa::openapi::extensions::ExtensionsBuilder::new()
                .add("x-enum-varnames", names)
                .build(),
        ))
        .schema_type(SchemaType::from_iter([Type::String, Type::Null]))
        .description(Some(
            "Reference of the levels. Optional on input, where it defaults to the paper's \
             reference for the quantity; always present on output. Accepted: velocity level \
             `5e-8 m/s` (default), `1e-9 m/s`, `1 uin/s` (VdB); line transfer mobility \
             `1 (m/s)/(N/m^0.5)` (default), `1 (uin/s)/(lbf/in^0.5)`; point transfer mobility \
             `1 (m/s)/N`, `1 (uin/s)/lbf`; force density `1 N/m^0.5` (default), `1 lbf/in^0.5`; \
             W_F,1 `5e-8 (m/s)/(N/m^0.5)`; W_F,2 `2e-5 Pa/(N/m^0.5)`; sound pressure `2e-5 Pa`. \
             Answers of the vehicle model also carry `1 N`, `1 m/N` and `1 um`.",
        ))
        .enum_values(Some(values))
        .build()
}

/// A reference's name as an identifier: `5e-8 m/s` is `RE_5E_8_M_PER_S`, `1 (m/s)/(N/m^0.5)`
/// is `RE_1_M_PER_S_PER_N_PER_M_SQRT`.
fn enum_name(label: &str) -> String {
    let words = label
        .replace("^0.5", " SQRT")
        .replace('/', " PER ")
        .replace(['(', ')'], " ")
        .replace(['-', '.'], " ")
        .to_uppercase();
    std::iter::once("RE")
        .chain(words.split_whitespace())
        .collect::<Vec<_>>()
        .join("_")
}

#[derive(Clone, Debug, Deserialize, Serialize, ToSchema)]
pub struct DroppedBand {
    pub frequency_hz: f64,
    /// `partial_impacts`, `too_few_points`, `not_covered`, `too_coarse`.
    pub reason: String,
    pub detail: String,
}

pub fn nominal_hz(bands: &[Band]) -> Vec<f64> {
    bands.iter().map(|b| b.nominal_hz()).collect()
}

/// A spectrum re the canonical reference of its quantity, bands by nominal label.
pub fn spectrum<Q: Quantity>(spectrum: &BandSpectrum<Q>) -> Spectrum {
    spectrum_re(spectrum, Q::canonical_reference())
}

/// A spectrum re `reference`, bands by nominal label.
pub(crate) fn spectrum_re<Q: Quantity>(
    spectrum: &BandSpectrum<Q>,
    reference: Reference,
) -> Spectrum {
    let (frequencies_hz, levels_db) = spectrum
        .levels_re(reference)
        .map(|(b, l)| (b.nominal_hz(), l))
        .unzip();
    Spectrum {
        frequencies_hz,
        levels_db,
        reference: Some(reference.label.to_string()),
    }
}

/// Spectra as a long table: the `keys` columns (e.g. `distance_m`), then
/// `frequency_hz,level_db,reference`, one row per band of each spectrum, as `POST /tvi` takes
/// them in.
pub(crate) fn spectra_csv(keys: &[&str], spectra: &[(Vec<String>, &Spectrum)]) -> String {
    let mut writer = csv::Writer::from_writer(Vec::new());
    let header: Vec<&str> = keys
        .iter()
        .copied()
        .chain(["frequency_hz", "level_db", "reference"])
        .collect();
    writer.write_record(&header).expect("writes to memory");
    for (key_values, spectrum) in spectra {
        let reference = spectrum.reference.clone().unwrap_or_default();
        for (frequency, level) in spectrum.frequencies_hz.iter().zip(&spectrum.levels_db) {
            let mut record = key_values.clone();
            record.extend([
                json_number(*frequency),
                json_number(*level),
                reference.clone(),
            ]);
            writer.write_record(&record).expect("writes to memory");
        }
    }
    String::from_utf8(writer.into_inner().expect("writes to memory")).expect("CSV of UTF-8 fields")
}

#[cfg(test)]
mod tests {
    use super::enum_name;

    /// Every reference a spectrum may carry has a name of its own for generated clients.
    #[test]
    fn every_reference_has_a_distinct_identifier() {
        assert_eq!(enum_name("5e-8 m/s"), "RE_5E_8_M_PER_S");
        assert_eq!(
            enum_name("1 (m/s)/(N/m^0.5)"),
            "RE_1_M_PER_S_PER_N_PER_M_SQRT"
        );
        let mut labels = crate::domain::reference::all_reference_labels();
        labels.extend(super::ANSWER_ONLY_REFERENCES);
        let mut names: Vec<String> = labels.iter().map(|l| enum_name(l)).collect();
        assert!(
            names
                .iter()
                .all(|n| n.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'))
        );
        names.sort();
        names.dedup();
        assert_eq!(names.len(), labels.len());
    }

    // A spectrum's values arrive in their order whatever their count (past the ones held on the
    // stack too), with a capacity of their count, and a wrong type says what a list says.
    #[test]
    fn band_values_keep_their_order_and_length() {
        for count in [0, 1, 26, 32, 33, 100] {
            let values: Vec<f64> = (0..count).map(|i| i as f64 * 0.5 - 3.0).collect();
            let json = serde_json::json!({"frequencies_hz": values, "levels_db": values});
            let spectrum: super::Spectrum = serde_json::from_value(json).unwrap();
            assert_eq!(spectrum.frequencies_hz, values, "{count}");
            assert_eq!(spectrum.levels_db, values, "{count}");
            if count <= super::BANDS_ON_THE_STACK {
                assert_eq!(spectrum.levels_db.capacity(), count, "{count}");
            }
        }
        let wrong = serde_json::json!({"frequencies_hz": 3, "levels_db": []});
        let error = serde_json::from_value::<super::Spectrum>(wrong).unwrap_err();
        assert!(error.to_string().contains("expected a sequence"), "{error}");
    }
}
