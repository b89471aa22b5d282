//! The answers of `route_rules` in the document: every operation may answer 400 for a query
//! parameter it does not declare and 406 for an `Accept` that admits none of its media types.

use utoipa::openapi::OpenApi;

use super::problem_response as problem;

pub(crate) fn declare(document: &mut OpenApi) {
    for item in document.paths.paths.values_mut() {
        let operations = [
            &mut item.get,
            &mut item.post,
            &mut item.put,
            &mut item.delete,
            &mut item.patch,
        ];
        for operation in operations.into_iter().flatten() {
            let responses = &mut operation.responses.responses;
            responses.entry("400".into()).or_insert_with(|| {
                problem("A query parameter the operation does not take (`errors` points at `/query/{name}`)")
            });
            responses.entry("406".into()).or_insert_with(|| {
                problem("The `Accept` header admits none of the media types of the answer")
            });
        }
    }
}
