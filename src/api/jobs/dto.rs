//! What `GET /jobs/{id}` answers (and `202 Accepted` on submission).

use serde::Serialize;
use utoipa::ToSchema;

use crate::machinery::jobs::{JobState, JobView};

/// Where a job stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub(crate) enum JobStateName {
    /// Waiting for a worker.
    Queued,
    Running,
    /// Ended with a success answer: `GET` its `result`.
    Succeeded,
    /// Ended with a problem (the one its request would have had): `GET` its `result`.
    Failed,
}

impl From<JobState> for JobStateName {
    fn from(state: JobState) -> Self {
        match state {
            JobState::Queued => JobStateName::Queued,
            JobState::Running => JobStateName::Running,
            JobState::Succeeded => JobStateName::Succeeded,
            JobState::Failed => JobStateName::Failed,
        }
    }
}

/// How far a job's model computations have got, in frequencies of the track–ground and vehicle
/// models (results already cached cost none).
#[derive(Clone, Debug, PartialEq, Serialize, ToSchema)]
pub(crate) struct JobProgress {
    /// Frequencies computed.
    #[schema(example = 120)]
    pub frequencies_done: u64,
    /// Frequencies planned: announced whole before the first computation starts (`POST /tvi`,
    /// `POST /studies/robustness`), so that it never grows under a watcher; a level's situations
    /// still add theirs as each starts.
    #[schema(example = 336)]
    pub frequencies_planned: u64,
    /// `frequencies_done / frequencies_planned`: 0 before any model computation has started (or
    /// while a job has none), 1 once the job has ended.
    #[schema(example = 0.357)]
    pub fraction: f64,
}

/// A job: a request computed in the background.
#[derive(Clone, Debug, PartialEq, Serialize, ToSchema)]
pub(crate) struct JobStatus {
    /// Its id: the job is at `/jobs/{id}`.
    #[schema(example = "9f2c4d0e5b7a4c1d8e3f6a2b1c0d9e8f")]
    pub id: String,
    /// The request it computes.
    #[schema(example = "POST /levels")]
    pub operation: String,
    pub state: JobStateName,
    pub progress: JobProgress,
    /// When it was submitted (RFC 3339, UTC).
    #[schema(example = "2026-12-18T17:05:00Z")]
    pub submitted_at: String,
    /// Seconds since it was submitted.
    #[schema(example = 4.2)]
    pub elapsed_seconds: f64,
    /// When it is forgotten (RFC 3339): `--job-retention-seconds` after it ends; an unfinished
    /// job ends by its time limit at the latest.
    #[schema(example = "2026-12-18T17:25:00Z")]
    pub expires_at: String,
    /// Once it has ended: where its answer is, with the status, media type and body its request
    /// would have had synchronously.
    #[schema(example = "/jobs/9f2c4d0e5b7a4c1d8e3f6a2b1c0d9e8f/result")]
    pub result: Option<String>,
    /// Once it has ended: the HTTP status of its answer.
    #[schema(example = 200)]
    pub result_status: Option<u16>,
}

/// The path of job `id`.
pub(crate) fn job_path(id: &str) -> String {
    format!("/jobs/{id}")
}

impl JobStatus {
    pub fn of(job: &JobView) -> Self {
        let progress = job.progress;
        let answer = &job.answer;
        let fraction = match (&answer, progress.planned_frequencies) {
            (Some(_), _) => 1.0,
            (None, 0) => 0.0,
            (None, planned) => (progress.done_frequencies as f64 / planned as f64).min(1.0),
        };
        JobStatus {
            id: job.id.clone(),
            operation: job.operation.clone(),
            state: job.state.into(),
            progress: JobProgress {
                frequencies_done: progress.done_frequencies,
                frequencies_planned: progress.planned_frequencies,
                fraction,
            },
            submitted_at: humantime::format_rfc3339_seconds(job.submitted_at).to_string(),
            elapsed_seconds: (job.age.as_secs_f64() * 1e3).round() / 1e3,
            expires_at: humantime::format_rfc3339_seconds(job.expires_at).to_string(),
            result: answer
                .as_ref()
                .map(|_| format!("{}/result", job_path(&job.id))),
            result_status: answer.as_ref().map(|a| a.status.as_u16()),
        }
    }
}

/// The JSON answer of a finished job: what its operation (the job's `operation`) answers
/// synchronously. Named by the schemas of those operations' answers rather than imported, since
/// an endpoint never imports another; `tests/api/openapi.rs` checks that every `$ref` of the
/// document resolves.
pub struct JobAnswer;

/// The operations that run as jobs, with the schema of their JSON answer.
pub(crate) const JOB_ANSWER_SCHEMAS: [(&str, &str); 6] = [
    ("POST /tvi", "TviAnswer"),
    ("POST /levels", "LevelsResponse"),
    ("POST /studies/robustness", "RobustnessResponse"),
    ("POST /ground/identify", "IdentifyResponse"),
    ("POST /transfer-mobility/predict", "PredictResponse"),
    ("POST /force-density/predict", "ForceDensityResponse"),
];

impl utoipa::PartialSchema for JobAnswer {
    fn schema() -> utoipa::openapi::RefOr<utoipa::openapi::schema::Schema> {
        let description = JOB_ANSWER_SCHEMAS
            .iter()
            .map(|(operation, schema)| format!("`{operation}`: {schema}"))
            .collect::<Vec<_>>()
            .join("; ");
        let mut one_of = utoipa::openapi::schema::OneOfBuilder::new().description(Some(format!(
            "The JSON answer of a finished job, as its operation (the job's `operation`) \
             answers it synchronously: {description}."
        )));
        for (_, schema) in JOB_ANSWER_SCHEMAS {
            one_of = one_of.item(utoipa::openapi::Ref::from_schema_name(schema));
        }
        utoipa::openapi::RefOr::T(one_of.into())
    }
}

impl ToSchema for JobAnswer {}
