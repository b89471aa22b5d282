//! Arbitrary bytes as the body of every computing endpoint: parsing and computation must never
//! panic, and a success must never hold NaN or infinity.
#![no_main]

use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use tvi_service::api::limits::RequestLimits;
use tvi_service::api::{line_mobility, third_octave, tvi};
use tvi_service::domain::profile::ProfileCatalog;

fn catalog() -> &'static ProfileCatalog {
    static CATALOG: OnceLock<ProfileCatalog> = OnceLock::new();
    CATALOG.get_or_init(ProfileCatalog::built_in)
}

fn check(result: Result<Vec<u8>, tvi_service::api::problem::ApiError>) {
    if let Ok(json) = result {
        let text = String::from_utf8(json).expect("responses are UTF-8");
        assert!(!text.contains("NaN") && !text.contains("inf"), "{text}");
    }
}

fuzz_target!(|body: &[u8]| {
    check(tvi::compute_json(body, catalog(), RequestLimits::default()));
    check(line_mobility::compute_json(body));
    check(third_octave::compute_json(body));
});
