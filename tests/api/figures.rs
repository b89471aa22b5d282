//! SVG figures: `Accept: image/svg+xml` on `POST /tvi` and `GET /profiles/{id}`; the two
//! docs/api.md shows are committed under `docs/figures/` and must stay what the service draws
//! (`UPDATE_FIGURES=1 cargo test --release figures` rewrites them).

use crate::helpers::{example_request, spawn_app};

async fn svg(response: reqwest::Response) -> String {
    assert_eq!(response.status(), 200);
    assert_eq!(response.headers()["content-type"], "image/svg+xml");
    response.text().await.unwrap()
}

fn assert_committed(path: &str, drawn: &str) {
    let full = format!("{}/{path}", env!("CARGO_MANIFEST_DIR"));
    if std::env::var_os("UPDATE_FIGURES").is_some() {
        std::fs::write(&full, drawn).unwrap();
    }
    let committed = std::fs::read_to_string(&full).unwrap_or_default();
    assert!(
        committed == drawn,
        "{path} is not what the service draws; rerun with UPDATE_FIGURES=1 and commit it"
    );
}

#[tokio::test]
async fn the_tvi_figure_shows_every_vehicles_weighted_force_density() {
    let app = spawn_app().await;
    let response = app
        .client
        .post(app.url("/tvi"))
        .header("accept", "image/svg+xml")
        .json(&example_request())
        .send()
        .await
        .unwrap();
    let drawn = svg(response).await;
    assert!(drawn.starts_with("<svg"));
    for text in ["L_F + W_F,1", "L_F + W_F,2", "Frequency (Hz)", "T1", "T6"] {
        assert!(drawn.contains(text), "{text} missing");
    }
    assert_committed("docs/figures/tvi-example.svg", &drawn);
}

#[tokio::test]
async fn the_profile_figure_shows_both_weightings() {
    let app = spawn_app().await;
    let response = app
        .client
        .get(app.url("/profiles/nominal@4"))
        .header("accept", "image/svg+xml")
        .send()
        .await
        .unwrap();
    let drawn = svg(response).await;
    for text in ["W_F,1 (vibration)", "W_F,2 (noise)", "nominal@4"] {
        assert!(drawn.contains(text), "{text} missing");
    }
    assert_committed("docs/figures/profile-nominal-4.svg", &drawn);
    // JSON stays the default.
    let json = app.get("/profiles/nominal@4").await;
    assert!(
        json.headers()["content-type"]
            .to_str()
            .unwrap()
            .contains("json")
    );
}

/// `?figure=weightings` draws the weightings a request's vehicles were weighted with: a named
/// profile's are the figure of `GET /profiles/{id}`, and a site profile's or a custom
/// weighting's, which no `GET` knows, are drawn from the request.
#[tokio::test]
async fn the_weightings_of_a_request_are_drawn_from_its_own_profile() {
    let app = spawn_app().await;
    let post = |body: serde_json::Value, query: &'static str, accept: &'static str| {
        let app = &app;
        async move {
            app.client
                .post(app.url(&format!("/tvi{query}")))
                .header("accept", accept)
                .json(&body)
                .send()
                .await
                .unwrap()
        }
    };
    let named = svg(post(example_request(), "?figure=weightings", "image/svg+xml").await).await;
    let profile = svg(app
        .client
        .get(app.url("/profiles/nominal@4"))
        .header("accept", "image/svg+xml")
        .send()
        .await
        .unwrap())
    .await;
    assert_eq!(named, profile);

    let mut site = example_request();
    site.as_object_mut().unwrap().remove("profile");
    site["site"] = serde_json::json!({"track": {"type": "slab"}, "band_averaging": "centre",
        "ground": {"s_wave_m_s": 181, "p_wave_m_s": 362}, "distance_m": 16});
    let drawn = svg(post(site.clone(), "?figure=weightings", "image/svg+xml").await).await;
    for text in ["W_F,1 (vibration)", "W_F,2 (noise)", "site@"] {
        assert!(drawn.contains(text), "{text} missing");
    }
    assert_ne!(drawn, profile, "the site's own weightings");
    // The default figure stays the weighted force densities.
    let default = svg(post(site.clone(), "", "image/svg+xml").await).await;
    assert!(default.contains("L_F + W_F,1"));
    // The choice of picture needs a picture.
    let problem = crate::helpers::problem(
        post(site, "?figure=weightings", "application/json").await,
        400,
    )
    .await;
    assert_eq!(problem["errors"][0]["pointer"], "/query/figure");
}

#[tokio::test]
async fn a_figure_of_a_bad_request_is_the_usual_problem() {
    let app = spawn_app().await;
    let response = app
        .client
        .post(app.url("/tvi"))
        .header("accept", "image/svg+xml")
        .json(&serde_json::json!({"vehicles": []}))
        .send()
        .await
        .unwrap();
    let problem = crate::helpers::problem(response, 422).await;
    assert_eq!(crate::helpers::pointers(&problem), ["/vehicles"]);
}
