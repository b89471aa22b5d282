//! The API-key scheme in the OpenAPI document.

/// The bearer API-key scheme of `--api-keys` (`src/api/http/auth.rs`), on every operation that needs a key
/// when keys are configured, with its 401 and 403 answers: Swagger UI shows *Authorize* and
/// generated clients send the key. A service started without keys asks for none, so the key is
/// optional in the contract (`security: [{bearer: []}, {}]`).
pub(crate) fn declare(document: &mut utoipa::openapi::OpenApi) {
    use utoipa::openapi::security::{
        HttpAuthScheme, HttpBuilder, SecurityRequirement, SecurityScheme,
    };
    document
        .components
        .get_or_insert_with(Default::default)
        .add_security_scheme(
            "bearer",
            SecurityScheme::Http(
                HttpBuilder::new()
                    .scheme(HttpAuthScheme::Bearer)
                    .description(Some(
                        "An API key of the service (`--api-keys`, `--api-keys-file`), as \
                         `Authorization: Bearer <key>`; needed only where the service was started \
                         with keys.",
                    ))
                    .build(),
            ),
        );
    let problem = super::problem_response;
    for (path, item) in document.paths.paths.iter_mut() {
        if crate::api::http::auth::is_public(path) {
            continue;
        }
        let operations = [
            &mut item.get,
            &mut item.post,
            &mut item.put,
            &mut item.delete,
            &mut item.patch,
        ];
        for operation in operations.into_iter().flatten() {
            operation.security = Some(vec![
                SecurityRequirement::new("bearer", Vec::<String>::new()),
                SecurityRequirement::default(),
            ]);
            let responses = &mut operation.responses.responses;
            responses
                .entry("401".into())
                .or_insert_with(|| problem("The service has API keys and the request sent none"));
            responses
                .entry("403".into())
                .or_insert_with(|| problem("The API key is not one the service accepts"));
        }
    }
}
