//! The `Prefer` request header (RFC 7240 §2): `respond-async` and `wait`.

use std::time::Duration;

use axum::http::HeaderMap;
use axum::http::header::HeaderName;

/// The `Prefer` header.
pub(crate) const PREFER: HeaderName = HeaderName::from_static("prefer");
/// The `Preference-Applied` header (RFC 7240 §3).
pub(crate) const PREFERENCE_APPLIED: HeaderName = HeaderName::from_static("preference-applied");

/// Longest `wait` honoured: a client that would wait longer is better served polling.
pub(crate) const MAX_WAIT: Duration = Duration::from_secs(60);

/// A request's preference for an asynchronous answer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct AsyncPreference {
    /// `wait=<seconds>` (§4.3): answer synchronously if the work ends within it.
    pub wait: Option<Duration>,
}

impl AsyncPreference {
    /// The preference of `headers`, when they ask for `respond-async`. Preferences are
    /// comma-separated, possibly over several `Prefer` headers, names case-insensitive,
    /// parameters after `;` ignored; a `wait` that is not a number of seconds is ignored (§2: a
    /// preference the server does not understand is ignored, not refused).
    pub fn of(headers: &HeaderMap) -> Option<Self> {
        let mut respond_async = false;
        let mut wait = None;
        let preferences = headers
            .get_all(PREFER)
            .iter()
            .filter_map(|value| value.to_str().ok())
            .flat_map(|value| value.split(','));
        for preference in preferences {
            let token = preference.split(';').next().unwrap_or("").trim();
            let (name, value) = match token.split_once('=') {
                Some((name, value)) => (name.trim(), Some(value.trim().trim_matches('"'))),
                None => (token, None),
            };
            if name.eq_ignore_ascii_case("respond-async") {
                respond_async = true;
            } else if name.eq_ignore_ascii_case("wait") {
                wait = value
                    .and_then(|v| v.parse::<u64>().ok())
                    .map(|s| Duration::from_secs(s).min(MAX_WAIT));
            }
        }
        respond_async.then_some(AsyncPreference { wait })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn preference(values: &[&str]) -> Option<AsyncPreference> {
        let mut headers = HeaderMap::new();
        for value in values {
            headers.append(PREFER, value.parse().unwrap());
        }
        AsyncPreference::of(&headers)
    }

    #[test]
    fn respond_async_and_wait_are_read_as_rfc_7240_writes_them() {
        assert_eq!(preference(&[]), None);
        assert_eq!(preference(&["return=minimal"]), None);
        assert_eq!(
            preference(&["respond-async"]),
            Some(AsyncPreference { wait: None })
        );
        let waiting = Some(AsyncPreference {
            wait: Some(Duration::from_secs(10)),
        });
        assert_eq!(preference(&["Respond-Async, wait=10"]), waiting);
        assert_eq!(preference(&["wait=\"10\"", "respond-async; x=y"]), waiting);
        // An unreadable wait is ignored; a long one is capped.
        assert_eq!(
            preference(&["respond-async, wait=soon"]),
            Some(AsyncPreference { wait: None })
        );
        assert_eq!(
            preference(&["respond-async, wait=99999"]).unwrap().wait,
            Some(MAX_WAIT)
        );
    }
}
