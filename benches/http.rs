//! End-to-end `POST /tvi` over loopback HTTP: latency of one request at a time, and throughput
//! of 32 concurrent requests. Run: `cargo bench --bench http`.

use std::sync::Arc;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use tvi_service::api::examples::TVI_REQUEST_JSON;
use tvi_service::domain::profile::ProfileCatalogue;
use tvi_service::startup::Application;
use tvi_service::startup::configuration::ServeSettings;

const CONCURRENT: usize = 32;

fn post_tvi(c: &mut Criterion) {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap();
    let url = runtime.block_on(async {
        let settings = ServeSettings::default();
        let app =
            Application::build_with_catalogue(&settings, Arc::new(ProfileCatalogue::built_in()))
                .await
                .unwrap();
        let url = format!("http://{}/tvi", app.local_addr().unwrap());
        tokio::spawn(app.run_until(std::future::pending()));
        url
    });
    let client = reqwest::Client::new();
    let body = TVI_REQUEST_JSON.to_string();
    let send = {
        let (client, url, body) = (client.clone(), url.clone(), body.clone());
        move || {
            let request = client
                .post(&url)
                .header("content-type", "application/json")
                .body(body.clone());
            async move {
                let response = request.send().await.unwrap();
                assert_eq!(response.status(), 200);
                response.bytes().await.unwrap()
            }
        }
    };

    let mut group = c.benchmark_group("http_post_tvi_6_vehicles");
    group.throughput(Throughput::Elements(1));
    group.bench_function("sequential", |b| b.to_async(&runtime).iter(&send));
    group.throughput(Throughput::Elements(CONCURRENT as u64));
    group.bench_function("concurrent_32", |b| {
        b.to_async(&runtime).iter(|| {
            let send = send.clone();
            async move {
                let tasks: Vec<_> = (0..CONCURRENT).map(|_| tokio::spawn(send())).collect();
                for task in tasks {
                    task.await.unwrap();
                }
            }
        })
    });
    group.finish();
}

criterion_group!(benches, post_tvi);
criterion_main!(benches);
