//! Request ids (`x-request-id`): a client's own, when it is usable, or a new UUID v4, carried
//! by the request to the handlers and the log lines, and by its answer back to the client.

use std::cell::Cell;
use std::future::Future;
use std::pin::Pin;
use std::task::{Context, Poll, ready};

use axum::http::{HeaderName, HeaderValue, Request, Response};
use tower::{Layer, Service};

/// The header that carries a request's id, both ways.
pub(crate) const REQUEST_ID: &str = "x-request-id";

/// Longest request id taken from a client; longer ones (or ones with other characters than
/// letters, digits and `-_.:`) are replaced by a generated one, so that ids cannot bloat logs.
pub(crate) const MAX_REQUEST_ID_BYTES: usize = 128;

/// Removes a client's `x-request-id` that is empty, too long or not of a plain character set.
pub(crate) fn drop_unusable_request_id<B>(mut request: Request<B>) -> Request<B> {
    let usable = |value: &axum::http::HeaderValue| {
        let bytes = value.as_bytes();
        !bytes.is_empty()
            && bytes.len() <= MAX_REQUEST_ID_BYTES
            && bytes
                .iter()
                .all(|b| b.is_ascii_alphanumeric() || b"-_.:".contains(b))
    };
    let headers = request.headers_mut();
    let mut values = headers.get_all(REQUEST_ID).iter();
    let keep = match (values.next(), values.next()) {
        (Some(only), None) => usable(only),
        (None, _) => true,
        _ => false,
    };
    if !keep {
        headers.remove(REQUEST_ID);
    }
    request
}

/// The request-id layer, what tower-http's `MapRequest`, `SetRequestId` and `PropagateRequestId`
/// layers did in one step and without their request and answer extensions (nothing reads them):
/// a client's unusable id is dropped ([`drop_unusable_request_id`]), a request without one is
/// given a new UUID v4 ([`new_request_id`]), and an answer without one carries the request's.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct RequestIdLayer;

impl<S> Layer<S> for RequestIdLayer {
    type Service = WithRequestId<S>;

    fn layer(&self, inner: S) -> Self::Service {
        WithRequestId { inner }
    }
}

/// The service of [`RequestIdLayer`].
#[derive(Clone, Debug)]
pub(crate) struct WithRequestId<S> {
    inner: S,
}

static HEADER: HeaderName = HeaderName::from_static(REQUEST_ID);

impl<S, B, A> Service<Request<B>> for WithRequestId<S>
where
    S: Service<Request<B>, Response = Response<A>>,
{
    type Response = Response<A>;
    type Error = S::Error;
    type Future = AnswerWithRequestId<S::Future>;

    fn poll_ready(&mut self, cx: &mut Context<'_>) -> Poll<Result<(), Self::Error>> {
        self.inner.poll_ready(cx)
    }

    fn call(&mut self, request: Request<B>) -> Self::Future {
        let mut request = drop_unusable_request_id(request);
        let id = match request.headers().get(&HEADER) {
            Some(id) => id.clone(),
            None => {
                let id = new_request_id();
                request.headers_mut().insert(HEADER.clone(), id.clone());
                id
            }
        };
        AnswerWithRequestId {
            inner: self.inner.call(request),
            id: Some(id),
        }
    }
}

pin_project_lite::pin_project! {
    /// The answer of [`WithRequestId`]: the request's id is put in when the answer has none.
    pub(crate) struct AnswerWithRequestId<F> {
        #[pin]
        inner: F,
        id: Option<HeaderValue>,
    }
}

impl<F, A, E> Future for AnswerWithRequestId<F>
where
    F: Future<Output = Result<Response<A>, E>>,
{
    type Output = F::Output;

    fn poll(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<Self::Output> {
        let this = self.project();
        let mut response = ready!(this.inner.poll(cx))?;
        if let Some(id) = this.id.take()
            && !response.headers().contains_key(&HEADER)
        {
            response.headers_mut().insert(HEADER.clone(), id);
        }
        Poll::Ready(Ok(response))
    }
}

/// A UUID v4 from a generator of each thread's own, seeded from the operating system once:
/// tower-http's `MakeRequestUuid` asks the operating system for every id (a `getrandom` system
/// call per request). An id needs to be unique, not secret.
pub(crate) fn new_request_id() -> HeaderValue {
    let bytes = [next_random(), next_random()];
    let mut random = [0u8; 16];
    random[..8].copy_from_slice(&bytes[0].to_le_bytes());
    random[8..].copy_from_slice(&bytes[1].to_le_bytes());
    let uuid = uuid::Builder::from_random_bytes(random).into_uuid();
    let mut text = [0u8; uuid::fmt::Hyphenated::LENGTH];
    let text = uuid.hyphenated().encode_lower(&mut text);
    HeaderValue::from_str(text).expect("a UUID is a valid header value")
}

thread_local! {
    /// SplitMix64's state: 0 until the thread's first id.
    static STATE: Cell<u64> = const { Cell::new(0) };
}

/// The next output of this thread's SplitMix64 generator (Steele, Lea and Flood 2014), seeded
/// from the operating system (or, should it fail, the clock and the thread) at its first use.
fn next_random() -> u64 {
    STATE.with(|state| {
        let mut seed = state.get();
        if seed == 0 {
            seed = getrandom::u64().unwrap_or_else(|_| fallback_seed()) | 1;
        }
        seed = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
        state.set(seed);
        let mut z = seed;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    })
}

fn fallback_seed() -> u64 {
    use std::hash::{BuildHasher, Hash, Hasher};
    let mut hasher = std::collections::hash_map::RandomState::new().build_hasher();
    std::time::SystemTime::now().hash(&mut hasher);
    std::thread::current().id().hash(&mut hasher);
    hasher.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kept(values: &[&str]) -> Vec<String> {
        let mut request = Request::new(());
        for value in values {
            request
                .headers_mut()
                .append(REQUEST_ID, HeaderValue::from_str(value).unwrap());
        }
        let request = drop_unusable_request_id(request);
        request
            .headers()
            .get_all(REQUEST_ID)
            .iter()
            .map(|v| v.to_str().unwrap().to_string())
            .collect()
    }

    // A client's one plain id is kept; two ids, an empty one, one too long or of other
    // characters are dropped (a new one is made).
    #[test]
    fn only_one_plain_id_of_a_client_is_kept() {
        assert_eq!(kept(&["order-17.a:b_c"]), ["order-17.a:b_c"]);
        assert!(kept(&[]).is_empty());
        assert!(kept(&["a", "b"]).is_empty());
        assert!(kept(&[""]).is_empty());
        assert!(kept(&["with space"]).is_empty());
        assert!(kept(&[&"x".repeat(MAX_REQUEST_ID_BYTES + 1)]).is_empty());
        assert_eq!(kept(&[&"x".repeat(MAX_REQUEST_ID_BYTES)]).len(), 1);
    }

    // Every id is a UUID version 4 of the RFC 9562 variant, and none repeats.
    #[test]
    fn ids_are_distinct_uuids_of_version_4() {
        let mut seen = std::collections::HashSet::new();
        for _ in 0..10_000 {
            let id = new_request_id();
            let text = id.to_str().unwrap().to_string();
            let uuid = uuid::Uuid::parse_str(&text).unwrap();
            assert_eq!(uuid.get_version_num(), 4, "{text}");
            assert_eq!(uuid.get_variant(), uuid::Variant::RFC4122, "{text}");
            assert!(seen.insert(text));
        }
    }
}
