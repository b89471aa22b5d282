//! Example bodies shown in the OpenAPI document: the same files the curl examples of the README and docs/api.md send
//! (`examples/`), and in [`answers`] what the service answers to them (`openapi/examples/`).

pub mod answers;

/// `examples/tvi-request.json`: the paper's test cases T1–T6 as the service's model gives them on
/// the nominal site, T1 and T2 as measured passages, T3–T6 as force densities
/// (`tests/api/example_data.rs` recomputes it).
pub const TVI_REQUEST_JSON: &str = include_str!("../../../examples/tvi-request.json");

/// `examples/tvi-request.csv`: the same six vehicles as CSV (`POST /tvi` with
/// `Content-Type: text/csv`).
pub(crate) const TVI_REQUEST_CSV: &str = include_str!("../../../examples/tvi-request.csv");

pub fn tvi_request() -> serde_json::Value {
    serde_json::from_str(TVI_REQUEST_JSON).expect("the example request is valid JSON")
}

/// `examples/line-impacts.json`: nine impacts at uneven positions along the track, receiver at 16 m.
pub(crate) const LINE_IMPACTS_JSON: &str = include_str!("../../../examples/line-impacts.json");

/// `examples/line-regression.json`: TM_P at seven distances, degree-2 fit, 100 m line at 16 m.
pub(crate) const LINE_REGRESSION_JSON: &str =
    include_str!("../../../examples/line-regression.json");

pub(crate) fn line_impacts_request() -> serde_json::Value {
    serde_json::from_str(LINE_IMPACTS_JSON).expect("the example is valid JSON")
}

pub(crate) fn line_regression_request() -> serde_json::Value {
    serde_json::from_str(LINE_REGRESSION_JSON).expect("the example is valid JSON")
}

/// `examples/predict-ballasted.json`: the ballasted track of Table 2 on the medium soil at 8, 16
/// and 32 m, 1–250 Hz.
pub(crate) const PREDICT_JSON: &str = include_str!("../../../examples/predict-ballasted.json");

/// `examples/predict-layered.json`: a slab track with soft fasteners on a soft 3 m layer over
/// stiffer ground, 10–80 Hz at the band centres.
pub(crate) const PREDICT_LAYERED_JSON: &str =
    include_str!("../../../examples/predict-layered.json");

/// `examples/ground-identify.json`: TM_L at 8, 16 and 32 m, 6.3–100 Hz, of a soft soil under the
/// Table 2 track, to 0.1 dB (predicted for 150 m/s, Poisson's ratio 0.3, 4 % damping).
pub(crate) const GROUND_IDENTIFY_JSON: &str =
    include_str!("../../../examples/ground-identify.json");

pub(crate) fn ground_identify_request() -> serde_json::Value {
    serde_json::from_str(GROUND_IDENTIFY_JSON).expect("the example is valid JSON")
}

pub(crate) fn predict_request() -> serde_json::Value {
    serde_json::from_str(PREDICT_JSON).expect("the example is valid JSON")
}

pub(crate) fn predict_layered_request() -> serde_json::Value {
    serde_json::from_str(PREDICT_LAYERED_JSON).expect("the example is valid JSON")
}

/// `examples/force-density-intercity.json`: the paper's T1, an intercity coach at 100 km/h over
/// normally maintained ballasted track, on the nominal site.
pub(crate) const FORCE_DENSITY_JSON: &str =
    include_str!("../../../examples/force-density-intercity.json");

/// `examples/force-density-soft-pads.json`: the paper's T3 (1800 kg wheelsets) on site S2 (soft
/// rail pads), with the passage's velocity level at 16 m.
pub(crate) const FORCE_DENSITY_SOFT_PADS_JSON: &str =
    include_str!("../../../examples/force-density-soft-pads.json");

pub(crate) fn force_density_request() -> serde_json::Value {
    serde_json::from_str(FORCE_DENSITY_JSON).expect("the example is valid JSON")
}

pub(crate) fn force_density_soft_pads_request() -> serde_json::Value {
    serde_json::from_str(FORCE_DENSITY_SOFT_PADS_JSON).expect("the example is valid JSON")
}

/// `examples/paper-table-5.json`: the paper's T1–T6 as model vehicles at its sites S1–S6.
pub(crate) const PAPER_TABLE_5_JSON: &str = include_str!("../../../examples/paper-table-5.json");

pub(crate) fn paper_table_5_request() -> serde_json::Value {
    serde_json::from_str(PAPER_TABLE_5_JSON).expect("the example is valid JSON")
}

pub(crate) const PAPER_TABLE_6_JSON: &str = include_str!("../../../examples/paper-table-6.json");

pub(crate) fn paper_table_6_request() -> serde_json::Value {
    serde_json::from_str(PAPER_TABLE_6_JSON).expect("the example is valid JSON")
}

/// `examples/levels-nominal-and-soft-soil.json`: T1 and T6 as model vehicles at 16 m on the
/// nominal site and on the soft soil, with the FTA and DIN 4150-2 criteria.
pub(crate) const LEVELS_JSON: &str =
    include_str!("../../../examples/levels-nominal-and-soft-soil.json");

pub(crate) fn levels_request() -> serde_json::Value {
    serde_json::from_str(LEVELS_JSON).expect("the example is valid JSON")
}

/// `examples/third-octave-psd.json`: a velocity PSD over 8–12 Hz, which resolves the 10 Hz band.
pub(crate) const THIRD_OCTAVE_JSON: &str = include_str!("../../../examples/third-octave-psd.json");

pub(crate) fn third_octave_request() -> serde_json::Value {
    serde_json::from_str(THIRD_OCTAVE_JSON).expect("the example is valid JSON")
}

/// `examples/time-history-passage.json`: 8 s at 256 Hz of a passage of about 5 s (12.5, 31.5
/// and 63 Hz under a smooth envelope) in mm/s, analysed over the passage with Fast weighting.
pub(crate) const TIME_HISTORY_JSON: &str =
    include_str!("../../../examples/time-history-passage.json");

pub(crate) fn time_history_request() -> serde_json::Value {
    serde_json::from_str(TIME_HISTORY_JSON).expect("the example is valid JSON")
}

/// `examples/time-history.csv`: 2 s at 512 Hz as a `time_s,value` table in m/s.
pub(crate) const TIME_HISTORY_CSV: &str = include_str!("../../../examples/time-history.csv");

/// A job's status as `GET /jobs/{id}` (and the 202 of its submission) answers it while the job
/// runs. Ids and times differ from one job to the next, so this one is written out rather than
/// recorded; `tests/api/openapi_examples.rs` checks it against its schema.
pub(crate) fn job_status_running() -> serde_json::Value {
    serde_json::json!({
        "id": "5640b57cf78c42eb9b4f14570b239a2e",
        "operation": "POST /levels",
        "state": "running",
        "progress": {"frequencies_done": 67, "frequencies_planned": 125, "fraction": 0.536},
        "submitted_at": "2026-12-18T17:12:15Z",
        "elapsed_seconds": 1.912,
        "expires_at": "2026-12-18T17:32:15Z",
        "result": null,
        "result_status": null
    })
}
