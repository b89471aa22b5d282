//! Arbitrary bytes as the body of every computing endpoint: parsing and computation must never
//! panic, and a success must never hold NaN or infinity.
#![no_main]

use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use tvi_service::api::http::limits::RequestLimits;
use tvi_service::api::spectra::dto::TimeHistoryQuery;
use tvi_service::api::spectra::time_history::BodyFormat;
use tvi_service::api::spectra::time_history::compute_body;
use tvi_service::api::force_density::compute as force_density;
use tvi_service::api::transfer_mobility::predict;
use tvi_service::api::levels::compute as levels;
use tvi_service::api::spectra::third_octave;
use tvi_service::api::transfer_mobility::line as line_mobility;
use tvi_service::api::tvi::compute as tvi;
use tvi_service::api::model_runs::ProfileSources;
use tvi_service::domain::profile::ProfileCatalogue;
use tvi_service::machinery::model_cache::ModelCache;

fn catalogue() -> &'static ProfileCatalogue {
    static CATALOG: OnceLock<ProfileCatalogue> = OnceLock::new();
    CATALOG.get_or_init(ProfileCatalogue::built_in)
}

fn check(result: Result<Vec<u8>, tvi_service::api::http::problem::ApiError>) {
    if let Ok(json) = result {
        let text = String::from_utf8(json).expect("responses are UTF-8");
        assert!(!text.contains("NaN") && !text.contains("inf"), "{text}");
    }
}

fuzz_target!(|body: &[u8]| {
    static MODEL_CACHE: OnceLock<ModelCache> = OnceLock::new();
    let unlimited = tvi_service::machinery::model_budget::ModelBudget::unlimited();
    let sources = ProfileSources {
        catalogue: catalogue(),
        model_cache: MODEL_CACHE.get_or_init(ModelCache::default),
        model_budget: &unlimited,
    };
    check(tvi::compute_json(body, sources, RequestLimits::default()));
    check(line_mobility::compute_json(body));
    check(third_octave::compute_json(body));
    // A time history as JSON, as CSV (a time_s,value table; one column at 1 kHz) and as WAV.
    let no_query = TimeHistoryQuery::default();
    let at_1_khz = TimeHistoryQuery {
        sampling_rate_hz: Some(1000.0),
        ..TimeHistoryQuery::default()
    };
    check(compute_body(body, BodyFormat::Json, &no_query, false, &unlimited));
    check(compute_body(body, BodyFormat::Csv, &no_query, false, &unlimited));
    check(compute_body(body, BodyFormat::Csv, &at_1_khz, false, &unlimited));
    check(compute_body(body, BodyFormat::Wav, &no_query, false, &unlimited));
    // The track–ground model with a short time limit: costly sites are refused up front, the rest
    // computed without the cache, so every accepted site is exercised.
    static NO_CACHE: OnceLock<ModelCache> = OnceLock::new();
    // A ledger of its own per run: no work is ever ahead, so only the estimate refuses.
    let budget = tvi_service::machinery::model_budget::ModelBudget::new(
        1,
        Some(std::time::Duration::from_secs(2)),
        Default::default(),
    );
    check(predict::compute_json(body, NO_CACHE.get_or_init(|| ModelCache::new(0)), &budget));
    // The vehicle model on the sites the shared cache holds (the nominal one after the first
    // run), others refused or stopped by the same short limit.
    check(force_density::compute_json(body, MODEL_CACHE.get_or_init(ModelCache::default), &budget));
    // Building levels under the same short limit.
    check(levels::compute_json(
        body,
        catalogue(),
        MODEL_CACHE.get_or_init(ModelCache::default),
        &budget,
        RequestLimits::default(),
    ));
});
