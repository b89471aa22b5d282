//! What the service answers to the example requests, shown as the response examples of the
//! OpenAPI document. Each file in `openapi/examples/` is the service's own answer, written and
//! kept current by `tests/api/openapi_examples.rs` (`UPDATE_EXAMPLES=1 cargo test --release
//! openapi_examples` rewrites them), so no example can drift from what the service does.

/// A JSON answer in `openapi/examples/`.
macro_rules! json_answer {
    ($(#[$doc:meta])* $name:ident = $file:literal) => {
        $(#[$doc])*
        pub fn $name() -> serde_json::Value {
            serde_json::from_str(include_str!(concat!("../../../openapi/examples/", $file)))
                .expect(concat!("openapi/examples/", $file, " is valid JSON"))
        }
    };
}

json_answer!(
    /// `POST /tvi` with `examples/tvi-request.json`.
    tvi = "tvi.json"
);
json_answer!(
    /// `POST /tvi?detail=summary` with `examples/tvi-request.json`.
    tvi_summary = "tvi-summary.json"
);
/// `POST /tvi` with `examples/tvi-request.json` and `Accept: text/csv`.
pub(crate) const TVI_CSV: &str = include_str!("../../../openapi/examples/tvi.csv");
/// `POST /tvi` with `examples/tvi-request.json` and `Accept: image/svg+xml` (the figure in docs/api.md).
pub(crate) const TVI_SVG: &str = include_str!("../../../docs/figures/tvi-example.svg");
/// `POST /tvi` with `examples/tvi-request.json` and `Accept: text/html`: the printable report
/// (kept current by `tests/api/report.rs`).
pub(crate) const TVI_REPORT: &str = include_str!("../../../docs/report-example.html");

json_answer!(
    /// `POST /transfer-mobility/line` with `examples/line-impacts.json`.
    line_impacts = "line-impacts.json"
);
json_answer!(
    /// `POST /transfer-mobility/line` with `examples/line-regression.json`.
    line_regression = "line-regression.json"
);
/// `POST /transfer-mobility/line` with `examples/line-impacts.json` and `Accept: text/csv`.
pub(crate) const LINE_IMPACTS_CSV: &str =
    include_str!("../../../openapi/examples/line-impacts.csv");

json_answer!(
    /// `POST /ground/identify` with `examples/ground-identify.json`.
    ground_identify = "ground-identify.json"
);
json_answer!(
    /// `POST /transfer-mobility/predict` with `examples/predict-ballasted.json`.
    predict_ballasted = "predict-ballasted.json"
);
json_answer!(
    /// `POST /transfer-mobility/predict` with `examples/predict-layered.json`.
    predict_layered = "predict-layered.json"
);
/// `POST /transfer-mobility/predict` with `examples/predict-layered.json` and `Accept: text/csv`.
pub(crate) const PREDICT_LAYERED_CSV: &str =
    include_str!("../../../openapi/examples/predict-layered.csv");

json_answer!(
    /// `POST /spectra/third-octave` with `examples/third-octave-psd.json`.
    third_octave = "third-octave.json"
);
/// `POST /spectra/third-octave` with `examples/third-octave-psd.json` and `Accept: text/csv`.
pub(crate) const THIRD_OCTAVE_CSV: &str =
    include_str!("../../../openapi/examples/third-octave.csv");

json_answer!(
    /// `POST /spectra/time-history` with `examples/time-history-passage.json`.
    time_history = "time-history.json"
);
/// `POST /spectra/time-history` with `examples/time-history.csv` and `Accept: text/csv`.
pub(crate) const TIME_HISTORY_CSV: &str =
    include_str!("../../../openapi/examples/time-history.csv");

json_answer!(
    /// `POST /force-density/predict` with `examples/force-density-intercity.json`.
    force_density_intercity = "force-density-intercity.json"
);
json_answer!(
    /// `POST /force-density/predict` with `examples/force-density-soft-pads.json`.
    force_density_soft_pads = "force-density-soft-pads.json"
);

json_answer!(
    /// `POST /studies/robustness` with `examples/paper-table-5.json`.
    robustness_table_5 = "robustness-table-5.json"
);

json_answer!(
    /// `POST /levels` with `examples/levels-nominal-and-soft-soil.json`.
    levels = "levels.json"
);
/// `POST /levels` with `examples/levels-nominal-and-soft-soil.json` and `Accept: text/html`: the
/// printable report (kept current by `tests/api/report.rs`).
pub(crate) const LEVELS_REPORT: &str = include_str!("../../../docs/report-levels-example.html");

json_answer!(
    /// `GET /buildings`.
    buildings = "buildings.json"
);
json_answer!(
    /// `GET /buildings/nominal`.
    building_nominal = "building-nominal.json"
);
json_answer!(
    /// `GET /profiles`.
    profiles = "profiles.json"
);
json_answer!(
    /// `GET /profiles/nominal`.
    profile_nominal = "profile-nominal.json"
);
/// `GET /profiles/nominal@4` with `Accept: image/svg+xml` (the figure in docs/api.md).
pub(crate) const PROFILE_SVG: &str = include_str!("../../../docs/figures/profile-nominal-4.svg");
json_answer!(
    /// `GET /vehicles/presets`.
    vehicle_presets = "vehicle-presets.json"
);
json_answer!(
    /// `GET /vehicles/presets/intercity`.
    vehicle_preset_intercity = "vehicle-preset-intercity.json"
);

json_answer!(
    /// `GET /problems`.
    problems = "problems.json"
);
json_answer!(
    /// `GET /problems/invalid-input`.
    problem_type = "problem-type.json"
);
json_answer!(
    /// `GET /healthz`.
    healthz = "healthz.json"
);
json_answer!(
    /// `GET /readyz` once the profiles are computed.
    readyz = "readyz.json"
);
/// `GET /metrics` of a fresh service after one `GET /healthz`.
pub(crate) const METRICS: &str = include_str!("../../../openapi/examples/metrics.txt");

json_answer!(
    /// `POST /tvi` with a frequency that is no band and a duplicate id: a 422 problem (the
    /// example of the `Problem` schema).
    problem = "problem.json"
);
