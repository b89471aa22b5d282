//! Optional access control: with API keys configured, every endpoint but health, readiness,
//! documentation and problem descriptions requires `Authorization: Bearer <key>`.

use std::sync::Arc;

use axum::extract::Request;
use axum::http::header;
use axum::response::{IntoResponse, Response};
use subtle::ConstantTimeEq;

use crate::api::http::problem::ApiError;

/// The accepted keys; empty means access control is off.
#[derive(Clone, Debug, Default)]
pub struct ApiKeys(Arc<Vec<Vec<u8>>>);

impl ApiKeys {
    pub fn new(keys: impl IntoIterator<Item = String>) -> Self {
        Self(Arc::new(
            keys.into_iter()
                .map(String::into_bytes)
                .filter(|k| !k.is_empty())
                .collect(),
        ))
    }

    pub(crate) fn is_enabled(&self) -> bool {
        !self.0.is_empty()
    }

    /// Compares with every key in constant time (per key; only the key lengths can leak).
    pub fn accepts(&self, candidate: &[u8]) -> bool {
        self.matching(candidate).is_some()
    }

    /// A tag for the key `index` that replicas sharing jobs agree on whatever the order of their
    /// keys: the first 16 bytes of the key's SHA-256, in hex ("" with keys off). Never the key.
    pub(crate) fn owner_tag(&self, index: Option<usize>) -> String {
        use sha2::{Digest, Sha256};
        let Some(key) = index.and_then(|i| self.0.get(i)) else {
            return String::new();
        };
        let digest: [u8; 32] = Sha256::digest(key).into();
        digest[..16].iter().map(|b| format!("{b:02x}")).collect()
    }

    /// The index of the key whose [`ApiKeys::owner_tag`] is `tag`: `Some(None)` for the tag
    /// of no key with keys off, `None` when no key of this replica has it.
    pub(crate) fn index_of_tag(&self, tag: &str) -> Option<Option<usize>> {
        if !self.is_enabled() {
            return tag.is_empty().then_some(None);
        }
        (0..self.0.len())
            .find(|&index| self.owner_tag(Some(index)) == tag)
            .map(Some)
    }

    /// The index of the (first) key equal to `candidate`, compared with every key in constant
    /// time as in [`ApiKeys::accepts`].
    fn matching(&self, candidate: &[u8]) -> Option<usize> {
        self.0.iter().enumerate().fold(None, |found, (index, key)| {
            let equal = bool::from(key.as_slice().ct_eq(candidate));
            found.or(equal.then_some(index))
        })
    }
}

/// Which configured key a request came with (a request extension; `None` with keys off): the
/// jobs a key submits are seen by that key only.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct CallerKey(pub Option<usize>);

/// Keys from a comma-separated list and from a file of one key per line (`#` comments). Fails
/// closed: when a list or a file is given but holds no key, that is an error, never open access.
pub(crate) fn load_keys(
    list: Option<&str>,
    file: Option<&std::path::Path>,
) -> std::io::Result<ApiKeys> {
    let mut keys: Vec<String> = list
        .into_iter()
        .flat_map(|l| l.split(','))
        .map(|k| k.trim().to_string())
        .filter(|k| !k.is_empty())
        .collect();
    if let Some(path) = file {
        let text = std::fs::read_to_string(path)?;
        keys.extend(
            text.lines()
                .map(str::trim)
                .filter(|l| !l.is_empty() && !l.starts_with('#'))
                .map(String::from),
        );
    }
    if (list.is_some() || file.is_some()) && keys.is_empty() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "API keys were configured (--api-keys or --api-keys-file) but none could be read; refusing to start without access control",
        ));
    }
    Ok(ApiKeys::new(keys))
}

/// Paths open without a key. The page's script and style are among them: a browser sends no
/// `Authorization` header when it loads them; the page's own API calls carry the key.
pub(crate) fn is_public(path: &str) -> bool {
    matches!(
        path,
        "/" | "/assets/page.js"
            | "/assets/page.css"
            | "/healthz"
            | "/readyz"
            | "/openapi.json"
            | "/docs"
            | "/problems"
    ) || path.starts_with("/docs/")
        || path.starts_with("/problems/")
}

/// The credentials of an `Authorization` value with the Bearer scheme, whose name is
/// case-insensitive (RFC 9110 §11.1; RFC 6750 §2.1): `Bearer k`, `bearer k`, `BEARER  k`.
fn bearer_credentials(value: &str) -> Option<&str> {
    let (scheme, credentials) = value.trim_start().split_once(' ')?;
    scheme
        .eq_ignore_ascii_case("bearer")
        .then(|| credentials.trim())
}

/// The request with the caller's key noted (a [`CallerKey`] extension), or its refusal: 401
/// without a key (with `WWW-Authenticate: Bearer`), 403 with one this service does not know.
pub(crate) fn admit(keys: &ApiKeys, mut request: Request) -> Result<Request, Response> {
    if !keys.is_enabled() || is_public(request.uri().path()) {
        request.extensions_mut().insert(CallerKey(None));
        return Ok(request);
    }
    // A job taken over from another replica, run again here: its owner was checked when it was
    // submitted (an extension, never from the network).
    if let Some(resumed) = request
        .extensions()
        .get::<crate::machinery::jobs::ResumedJob>()
    {
        let owner = resumed.owner;
        request.extensions_mut().insert(CallerKey(owner));
        return Ok(request);
    }
    let presented = request
        .headers()
        .get(header::AUTHORIZATION)
        .and_then(|v| v.to_str().ok())
        .and_then(bearer_credentials);
    match presented {
        None => {
            let mut response = ApiError::Unauthorized.into_response();
            response.headers_mut().insert(
                header::WWW_AUTHENTICATE,
                header::HeaderValue::from_static("Bearer"),
            );
            Err(response)
        }
        Some(key) => match keys.matching(key.as_bytes()) {
            Some(index) => {
                request.extensions_mut().insert(CallerKey(Some(index)));
                Ok(request)
            }
            None => Err(ApiError::Forbidden.into_response()),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bearer_scheme_is_matched_without_regard_to_case() {
        for value in ["Bearer k1", "bearer k1", "BEARER k1", "Bearer   k1 "] {
            assert_eq!(bearer_credentials(value), Some("k1"), "{value}");
        }
        assert_eq!(bearer_credentials("Basic k1"), None);
        assert_eq!(bearer_credentials("Bearerk1"), None);
        assert_eq!(bearer_credentials("Bearer"), None);
    }

    #[test]
    fn keys_are_matched_exactly() {
        let keys = ApiKeys::new(["alpha".to_string(), "beta-2".to_string()]);
        assert!(keys.accepts(b"alpha") && keys.accepts(b"beta-2"));
        assert!(!keys.accepts(b"alph") && !keys.accepts(b"alphaa") && !keys.accepts(b""));
        assert_eq!(
            (keys.matching(b"alpha"), keys.matching(b"beta-2")),
            (Some(0), Some(1))
        );
        assert!(!ApiKeys::default().is_enabled());
    }

    #[test]
    fn owner_tags_name_a_key_whatever_its_place_in_the_list() {
        let one = ApiKeys::new(["alpha".to_string(), "beta-2".to_string()]);
        let other = ApiKeys::new(["beta-2".to_string(), "alpha".to_string()]);
        let tag = one.owner_tag(Some(1));
        assert_eq!(tag.len(), 32);
        assert_eq!(other.owner_tag(Some(0)), tag);
        assert_eq!(other.index_of_tag(&tag), Some(Some(0)));
        assert_eq!(one.index_of_tag("00"), None);
        assert_eq!(ApiKeys::default().owner_tag(None), "");
        assert_eq!(ApiKeys::default().index_of_tag(""), Some(None));
        assert_eq!(ApiKeys::default().index_of_tag(&tag), None);
    }

    #[test]
    fn keys_load_from_a_list_and_a_file() {
        let path = std::env::temp_dir().join(format!("tvi-keys-{}", std::process::id()));
        std::fs::write(&path, "# portal keys\nfile-key\n\n").unwrap();
        let keys = load_keys(Some("a, b"), Some(&path)).unwrap();
        std::fs::remove_file(&path).unwrap();
        assert!(keys.accepts(b"a") && keys.accepts(b"b") && keys.accepts(b"file-key"));
        assert!(!keys.accepts(b"# portal keys"));
    }

    #[test]
    fn configured_but_empty_keys_fail_closed() {
        assert!(load_keys(Some(" , "), None).is_err());
        assert!(!load_keys(None, None).unwrap().is_enabled());
    }
}
