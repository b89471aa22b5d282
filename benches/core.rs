//! The core computation per vehicle, the nominal profile, and what the worker pool adds to a
//! small request. Run: `cargo bench --bench core`.

use std::hint::black_box;
use std::sync::Arc;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use tvi_service::api::examples::TVI_REQUEST_JSON;
use tvi_service::api::http::limits::RequestLimits;
use tvi_service::api::model_runs::ProfileSources;
use tvi_service::api::tvi::compute as tvi;
use tvi_service::domain::profile::{ProfileCatalogue, nominal_v1, nominal_v2};
use tvi_service::machinery::model_cache::ModelCache;
use tvi_service::machinery::worker_pool::WorkerPool;

/// `POST /tvi`'s body-to-body computation against the built-in profiles.
fn compute_json(
    body: &[u8],
    catalogue: &ProfileCatalogue,
    limits: RequestLimits,
) -> Option<Vec<u8>> {
    let model_cache = ModelCache::new(0);
    let sources = ProfileSources {
        catalogue,
        model_cache: &model_cache,
        model_budget: &tvi_service::machinery::model_budget::ModelBudget::unlimited(),
    };
    tvi::compute_json(body, sources, limits).ok()
}

/// A request of `count` vehicles, each with one measurement over 1–250 Hz.
fn request_with_vehicles(count: usize) -> Vec<u8> {
    let example: serde_json::Value = serde_json::from_str(TVI_REQUEST_JSON).unwrap();
    let template = example["vehicles"][1].clone();
    let vehicles: Vec<serde_json::Value> = (0..count)
        .map(|i| {
            let mut v = template.clone();
            v["id"] = format!("V{i}").into();
            v
        })
        .collect();
    serde_json::to_vec(&serde_json::json!({"vehicles": vehicles})).unwrap()
}

fn per_vehicle(c: &mut Criterion) {
    let catalogue = ProfileCatalogue::built_in();
    let mut group = c.benchmark_group("post_tvi_body_to_body");
    for count in [1usize, 10, 100, 1000] {
        let body = request_with_vehicles(count);
        group.throughput(Throughput::Elements(count as u64));
        group.bench_with_input(BenchmarkId::from_parameter(count), &body, |b, body| {
            b.iter(|| compute_json(black_box(body), &catalogue, RequestLimits::default()).unwrap())
        });
    }
    group.finish();
}

fn nominal_profile(c: &mut Criterion) {
    let mut group = c.benchmark_group("nominal_profile");
    group.sample_size(10);
    group.bench_function("v1", |b| b.iter(nominal_v1));
    group.bench_function("v2", |b| b.iter(nominal_v2));
    group.finish();
}

/// The example request (6 vehicles) computed inline and through the pool, side by side.
fn worker_pool_overhead(c: &mut Criterion) {
    let catalogue = Arc::new(ProfileCatalogue::built_in());
    let body = Arc::new(TVI_REQUEST_JSON.as_bytes().to_vec());
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap();
    let pool = WorkerPool::new(2, 64);
    let mut group = c.benchmark_group("small_request_6_vehicles");
    group.bench_function("inline", |b| {
        b.iter(|| compute_json(black_box(&body), &catalogue, RequestLimits::default()).unwrap())
    });
    group.bench_function("worker_pool", |b| {
        b.to_async(&runtime).iter(|| {
            let (catalogue, body) = (catalogue.clone(), body.clone());
            let pool = pool.clone();
            async move {
                pool.run(move || compute_json(&body, &catalogue, RequestLimits::default()).unwrap())
                    .await
                    .unwrap()
            }
        })
    });
    group.finish();
}

/// The vehicle model once the nominal site's rail receptance is known: one vehicle's forces over
/// 25 bands (125 frequencies) per model, and the paper's six cases through `POST /tvi`.
fn vehicle_model(c: &mut Criterion) {
    use tvi_service::domain::interaction::predict_forces;
    use tvi_service::domain::track_ground::Discretisation;
    use tvi_service::domain::unevenness::track_preset;
    use tvi_service::domain::vehicle::VehicleModel;
    use tvi_service::domain::vehicle::presets::{Preset, preset};

    let site = tvi_service::domain::profile::nominal_v2_site();
    let table = site
        .site
        .rail_receptance_table(
            &tvi_service::domain::profile::profile_bands(),
            site.averaging,
            &Discretisation::default(),
            2,
            None,
        )
        .unwrap()
        .unwrap();
    let unevenness = track_preset("ballasted-normal").unwrap();
    let mut group = c.benchmark_group("vehicle_forces_25_bands");
    for model in VehicleModel::ALL {
        let vehicle = tvi_service::domain::vehicle::VehicleParameters {
            model,
            ..preset(Preset::Intercity).parameters
        };
        group.bench_function(model.name(), |b| {
            b.iter(|| predict_forces(black_box(&vehicle), 27.78, &unevenness, &table).unwrap())
        });
    }
    group.finish();

    let catalogue = ProfileCatalogue::built_in();
    let model_cache = ModelCache::default();
    let sources = ProfileSources {
        catalogue: &catalogue,
        model_cache: &model_cache,
        model_budget: &tvi_service::machinery::model_budget::ModelBudget::unlimited(),
    };
    let body = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/paper-table-3.json"
    ))
    .unwrap();
    // The first computes the nominal site's receptance; the benchmark measures the cached case.
    tvi::compute_json(&body, sources, RequestLimits::default()).unwrap();
    let mut group = c.benchmark_group("post_tvi_six_model_vehicles_cached_site");
    group.bench_function("paper_table_3", |b| {
        b.iter(|| tvi::compute_json(black_box(&body), sources, RequestLimits::default()).unwrap())
    });
    group.finish();
}

criterion_group!(
    benches,
    per_vehicle,
    nominal_profile,
    worker_pool_overhead,
    vehicle_model
);
criterion_main!(benches);
