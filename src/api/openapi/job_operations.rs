//! The jobs in the document: each operation of [`JOB_OPERATIONS`] takes `Prefer:
//! respond-async` and may answer `202 Accepted` with the job's status and `Location`, or 503
//! when every job held is unfinished.

use utoipa::openapi::path::{ParameterBuilder, ParameterIn};
use utoipa::openapi::{
    ContentBuilder, HeaderBuilder, ObjectBuilder, OpenApi, Ref, RefOr, ResponseBuilder, Type,
};

use crate::api::jobs::submit::JOB_OPERATIONS;

pub(crate) fn declare(document: &mut OpenApi) {
    for path in JOB_OPERATIONS {
        let Some(operation) = document
            .paths
            .paths
            .get_mut(path)
            .and_then(|item| item.post.as_mut())
        else {
            panic!("job operation POST {path} is not in the document");
        };
        operation
            .parameters
            .get_or_insert_with(Vec::new)
            .push(RefOr::T(prefer_parameter()));
        operation
            .responses
            .responses
            .insert("202".into(), RefOr::T(accepted()));
        if let Some(RefOr::T(busy)) = operation.responses.responses.get_mut("503") {
            busy.description.push_str(
                "; with `Prefer: respond-async`, also when every job held is unfinished (`--max-jobs`)",
            );
        }
    }
}

fn prefer_parameter() -> utoipa::openapi::path::Parameter {
    ParameterBuilder::new()
        .name("Prefer")
        .parameter_in(ParameterIn::Header)
        .required(utoipa::openapi::Required::False)
        .description(Some(
            "`respond-async` (RFC 7240) runs the request as a job: it is answered `202 Accepted` \
             with the job's `Location` at once, and computed in the background within \
             `--job-time-limit-seconds` (default 600 s) instead of the request timeout. With \
             `wait=<seconds>` as well (at most 60), a job that ends within that time is answered \
             as the synchronous request would have been.",
        ))
        .schema(Some(
            ObjectBuilder::new()
                .schema_type(Type::String)
                .examples(["respond-async, wait=5"]),
        ))
        .build()
}

fn accepted() -> utoipa::openapi::Response {
    let string_header = |description: &str| {
        HeaderBuilder::new()
            .schema(Some(ObjectBuilder::new().schema_type(Type::String)))
            .description(Some(description))
            .build()
    };
    ResponseBuilder::new()
        .description(
            "With `Prefer: respond-async`: the job was made; `GET` its `Location` for its state \
             and progress, and its `result` once it has ended",
        )
        .header("Location", string_header("The job: `/jobs/{id}`"))
        .header(
            "Preference-Applied",
            string_header("`respond-async` (RFC 7240 §3)"),
        )
        .header(
            "Retry-After",
            string_header("Seconds to wait before looking at the job"),
        )
        .content(
            "application/json",
            ContentBuilder::new()
                .schema(Some(Ref::from_schema_name("JobStatus")))
                .example(Some(crate::api::examples::job_status_running()))
                .build(),
        )
        .build()
}
