//! Example bodies shown in the OpenAPI document: the same file the README's curl example sends.

/// `examples/tvi-request.json`: six vehicles after the paper's test cases T1–T6, two of them
/// with measured passages at one site, four with force densities.
pub const TVI_REQUEST_JSON: &str = include_str!("../../examples/tvi-request.json");

pub fn tvi_request() -> serde_json::Value {
    serde_json::from_str(TVI_REQUEST_JSON).expect("the example request is valid JSON")
}
