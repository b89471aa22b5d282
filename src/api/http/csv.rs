//! Numbers in CSV answers, written as JSON writes them.

/// A number as the JSON answer spells it.
pub(crate) fn json_number(value: f64) -> String {
    serde_json::to_string(&value).expect("a number serialises")
}
