//! Jobs in the Valkey (or Redis) server that replicas share (`--cache-url`): any replica answers a
//! job's state and result, and a job outlives the replica running it.
//!
//! A job is a hash `tvi:jobs:<id>` (its operation, owner tag, times, progress, the request to
//! run again, then its answer) that expires `retention` after it ends, and, while unfinished,
//! a member of the sorted set `tvi:jobs:leases` scored by when its lease ends (the server's
//! clock, so that replicas' clocks need not agree). The replica running a job renews its lease
//! every second with its progress ([`SharedJobs::heartbeat`]); a replica that dies stops
//! renewing, and once the lease has ended another replica claims the job atomically
//! ([`SharedJobs::claim_orphans`]) and runs its request again — the model cache usually holds
//! part of its work by then — or, after [`MAX_ATTEMPTS`] runs or without a stored request,
//! records it failed with a problem that says why. A job is never lost silently.

use std::collections::HashMap;
use std::sync::Arc;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use axum::body::Bytes;
use axum::http::{HeaderMap, HeaderName, HeaderValue, StatusCode};

use crate::domain::progress::ProgressSnapshot;
use crate::machinery::valkey_connection::{Valkey, ValkeyError, millis};

/// How long a job's lease lasts without renewal: how long a job of a replica that died waits
/// before another takes it over.
pub(crate) const LEASE: Duration = Duration::from_secs(5);
/// Runs of one job at most (the first and one more after its replica died): a request that
/// kills every replica that runs it is then reported failed instead of taking them all down.
pub(crate) const MAX_ATTEMPTS: u32 = 2;
/// Largest request body kept for running a job again elsewhere; a larger job is still shared
/// (its state and answer) but is reported failed if its replica dies.
pub(crate) const MAX_STORED_REQUEST_BYTES: usize = 16 << 20;

const LEASES: &str = "tvi:jobs:leases";

fn job_key(id: &str) -> String {
    format!("tvi:jobs:{id}")
}

/// Creates a job's hash with its lease.
const CREATE: &str = r#"
local now = redis.call('TIME')
local now_ms = tonumber(now[1]) * 1000 + math.floor(tonumber(now[2]) / 1000)
for i = 4, #ARGV, 2 do
  redis.call('HSET', KEYS[1], ARGV[i], ARGV[i + 1])
end
redis.call('PEXPIRE', KEYS[1], ARGV[2])
redis.call('ZADD', KEYS[2], now_ms + tonumber(ARGV[3]), ARGV[1])
return 1
"#;

/// Renews the lease of a job this replica runs and records its progress: 1; 0 when the job
/// was cancelled (through another replica) or another replica runs it now; 2 when the server
/// has no record of it (it restarted empty): the replica publishes it again.
const HEARTBEAT: &str = r#"
if redis.call('EXISTS', KEYS[1]) == 0 then
  return 2
end
if redis.call('HEXISTS', KEYS[1], 'cancelled') == 1
    or redis.call('HGET', KEYS[1], 'instance') ~= ARGV[2] then
  return 0
end
local now = redis.call('TIME')
local now_ms = tonumber(now[1]) * 1000 + math.floor(tonumber(now[2]) / 1000)
redis.call('HSET', KEYS[1], 'began', ARGV[4], 'planned', ARGV[5], 'done', ARGV[6], 'waits', ARGV[7])
redis.call('ZADD', KEYS[2], now_ms + tonumber(ARGV[3]), ARGV[1])
return 1
"#;

/// Records a job's answer and ends its lease: 1; 0 when it was cancelled or has an answer
/// already; 2 when the server has no record of it.
const FINISH: &str = r#"
redis.call('ZREM', KEYS[2], ARGV[1])
if redis.call('EXISTS', KEYS[1]) == 0 then
  return 2
end
if redis.call('HEXISTS', KEYS[1], 'status') == 1 or redis.call('HEXISTS', KEYS[1], 'cancelled') == 1 then
  return 0
end
redis.call('HSET', KEYS[1], 'status', ARGV[3], 'answer_headers', ARGV[4], 'answer_body', ARGV[5],
  'finished_at_ms', ARGV[6], 'began', ARGV[7], 'planned', ARGV[8], 'done', ARGV[9], 'waits', ARGV[10])
redis.call('HDEL', KEYS[1], 'request_body', 'request_head')
redis.call('PEXPIRE', KEYS[1], ARGV[2])
return 1
"#;

/// Replaces a job's record by the mark that it was cancelled; 1 when there was a job.
const CANCEL: &str = r#"
redis.call('ZREM', KEYS[2], ARGV[1])
if redis.call('EXISTS', KEYS[1]) == 0 or redis.call('HEXISTS', KEYS[1], 'cancelled') == 1 then
  return 0
end
redis.call('DEL', KEYS[1])
redis.call('HSET', KEYS[1], 'cancelled', 1)
redis.call('PEXPIRE', KEYS[1], ARGV[2])
return 1
"#;

/// Claims up to ARGV[1] jobs whose lease has ended, for ARGV[3]: their leases renewed; the ids
/// claimed. A claimed job's run is counted once it is adopted ([`SharedJobs::begin_run`]): a
/// claim that comes to nothing (no room, a lost answer) costs the job no run, its lease just
/// ends again.
const CLAIM_ORPHANS: &str = r#"
local now = redis.call('TIME')
local now_ms = tonumber(now[1]) * 1000 + math.floor(tonumber(now[2]) / 1000)
local ids = redis.call('ZRANGEBYSCORE', KEYS[1], '-inf', now_ms, 'LIMIT', 0, tonumber(ARGV[1]))
local claimed = {}
for _, id in ipairs(ids) do
  local job = ARGV[4] .. id
  if redis.call('EXISTS', job) == 0 or redis.call('HEXISTS', job, 'status') == 1
      or redis.call('HEXISTS', job, 'cancelled') == 1 then
    redis.call('ZREM', KEYS[1], id)
  else
    redis.call('ZADD', KEYS[1], now_ms + tonumber(ARGV[2]), id)
    redis.call('HSET', job, 'instance', ARGV[3])
    table.insert(claimed, id)
  end
end
return claimed
"#;

/// The request of a job as it is kept for running it again: its method, path and query, the
/// headers that shape its answer (never its credentials) and its body.
#[derive(Clone, Debug, PartialEq)]
pub struct StoredRequest {
    pub method: String,
    pub uri: String,
    pub headers: Vec<(String, String)>,
    pub body: Bytes,
}

/// The headers a job's request is run again with: those that shape how its body is read and
/// what its answer is. Nothing else is kept — no credentials (the owner is kept as a tag), no
/// `Accept-Encoding` (a job's answer is kept whole and uncompressed, whoever reads it), no
/// `Origin`.
const KEPT_HEADERS: [&str; 4] = [
    "content-type",
    "content-encoding",
    "accept",
    "accept-language",
];

impl StoredRequest {
    pub fn new(method: &str, uri: &str, headers: &HeaderMap, body: Bytes) -> Self {
        let headers = headers
            .iter()
            .filter(|(name, _)| KEPT_HEADERS.contains(&name.as_str()))
            .filter_map(|(name, value)| Some((name.to_string(), value.to_str().ok()?.to_string())))
            .collect();
        Self {
            method: method.to_string(),
            uri: uri.to_string(),
            headers,
            body,
        }
    }
}

/// A job as the shared server holds it.
#[derive(Clone, Debug, PartialEq)]
pub struct JobRecord {
    pub id: String,
    pub operation: String,
    /// Who may see it: the owner tag of the API key that submitted it (empty with keys off).
    pub owner_tag: String,
    pub submitted_at: SystemTime,
    pub time_limit: Duration,
    pub retention: Duration,
    pub progress: ProgressSnapshot,
    /// Runs so far (1 for a job that never changed replicas).
    pub attempts: u32,
    /// Its answer, once it has ended: status, headers, body, when.
    pub answer: Option<(StatusCode, HeaderMap, Bytes, SystemTime)>,
    /// The request, while unfinished (and not too large to keep).
    pub request: Option<StoredRequest>,
}

fn unix_ms(time: SystemTime) -> u64 {
    time.duration_since(UNIX_EPOCH)
        .map_or(0, |since| since.as_millis() as u64)
}

fn from_unix_ms(ms: u64) -> SystemTime {
    UNIX_EPOCH + Duration::from_millis(ms)
}

fn encode_headers(headers: &HeaderMap) -> String {
    let pairs: Vec<(&str, &str)> = headers
        .iter()
        .filter_map(|(name, value)| Some((name.as_str(), value.to_str().ok()?)))
        .collect();
    serde_json::to_string(&pairs).expect("header pairs serialise")
}

fn decode_headers(text: &[u8]) -> HeaderMap {
    let pairs: Vec<(String, String)> = serde_json::from_slice(text).unwrap_or_default();
    pairs
        .into_iter()
        .filter_map(|(name, value)| {
            Some((
                HeaderName::try_from(name).ok()?,
                HeaderValue::try_from(value).ok()?,
            ))
        })
        .collect()
}

/// The shared jobs of one replica (`instance`).
#[derive(Debug)]
pub struct SharedJobs {
    valkey: Arc<Valkey>,
    instance: String,
    create: redis::Script,
    heartbeat: redis::Script,
    finish: redis::Script,
    cancel: redis::Script,
    claim_orphans: redis::Script,
    since: redis::Script,
}

/// What the server holds under a job's id.
#[derive(Debug)]
pub(crate) enum Lookup {
    Found(Box<JobRecord>),
    /// A mark that it was cancelled (or an unreadable record): no job.
    Ended,
    /// Nothing: never submitted, expired, or lost with the server's records.
    Absent,
}

/// What a heartbeat found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lease {
    Renewed,
    /// Cancelled through another replica, or run by another replica now: stop it here.
    Ended,
    /// The server has no record of it (it restarted empty): publish it again.
    Unknown,
}

impl SharedJobs {
    pub fn new(valkey: Arc<Valkey>) -> Self {
        Self {
            valkey,
            instance: uuid::Uuid::new_v4().simple().to_string(),
            create: redis::Script::new(CREATE),
            heartbeat: redis::Script::new(HEARTBEAT),
            finish: redis::Script::new(FINISH),
            cancel: redis::Script::new(CANCEL),
            claim_orphans: redis::Script::new(CLAIM_ORPHANS),
            since: redis::Script::new(SINCE_SCRIPT),
        }
    }

    /// Publishes a new job run by this replica, with its request when that is small enough to
    /// keep.
    pub(crate) fn create(&self, record: &JobRecord) -> Result<(), ValkeyError> {
        let mut fields: Vec<(&str, Vec<u8>)> = vec![
            ("operation", record.operation.clone().into_bytes()),
            ("owner", record.owner_tag.clone().into_bytes()),
            (
                "submitted_at_ms",
                unix_ms(record.submitted_at).to_string().into_bytes(),
            ),
            (
                "time_limit_ms",
                millis(record.time_limit).to_string().into_bytes(),
            ),
            (
                "retention_ms",
                millis(record.retention).to_string().into_bytes(),
            ),
            ("instance", self.instance.clone().into_bytes()),
            ("attempts", record.attempts.to_string().into_bytes()),
        ];
        // A request too large to keep (or for the server to hold) is not stored: the job is
        // shared, but reported lost if its replica dies.
        if let Some(request) = record.request.as_ref().filter(|request| {
            request.body.len() <= MAX_STORED_REQUEST_BYTES
                && self.valkey.check_value_size(request.body.len()).is_ok()
        }) {
            let head = serde_json::json!({
                "method": request.method, "uri": request.uri, "headers": request.headers,
            });
            fields.push(("request_head", head.to_string().into_bytes()));
            fields.push(("request_body", request.body.to_vec()));
        }
        let ttl = record.time_limit + record.retention;
        let key = job_key(&record.id);
        self.valkey.run(|connection| {
            let mut invocation = self.create.key(&key);
            invocation
                .key(LEASES)
                .arg(&record.id)
                .arg(millis(ttl))
                .arg(millis(LEASE));
            for (name, value) in &fields {
                invocation.arg(*name).arg(value.as_slice());
            }
            invocation.invoke::<u64>(connection)
        })?;
        Ok(())
    }

    /// Renews the lease of job `id` with its progress.
    pub fn heartbeat(&self, id: &str, progress: ProgressSnapshot) -> Result<Lease, ValkeyError> {
        let key = job_key(id);
        let kept: u64 = self.valkey.run(|connection| {
            self.heartbeat
                .key(&key)
                .key(LEASES)
                .arg(id)
                .arg(&self.instance)
                .arg(millis(LEASE))
                .arg(u8::from(progress.began))
                .arg(progress.planned_frequencies)
                .arg(progress.done_frequencies)
                .arg(u8::from(progress.waits_for_shared))
                .invoke(connection)
        })?;
        Ok(match kept {
            1 => Lease::Renewed,
            2 => Lease::Unknown,
            _ => Lease::Ended,
        })
    }

    /// Records the answer of job `id`, kept for `retention`: `Ok(false)` when the server has no
    /// record of it (publish it, then finish again).
    pub fn finish(
        &self,
        id: &str,
        answer: (StatusCode, &HeaderMap, &[u8], SystemTime),
        progress: ProgressSnapshot,
        retention: Duration,
    ) -> Result<bool, ValkeyError> {
        let (status, headers, body, finished_at) = answer;
        self.valkey.check_value_size(body.len())?;
        let key = job_key(id);
        let headers = encode_headers(headers);
        self.valkey
            .run(|connection| {
                self.finish
                    .key(&key)
                    .key(LEASES)
                    .arg(id)
                    .arg(millis(retention))
                    .arg(status.as_u16())
                    .arg(&headers)
                    .arg(body)
                    .arg(unix_ms(finished_at))
                    .arg(u8::from(progress.began))
                    .arg(progress.planned_frequencies)
                    .arg(progress.done_frequencies)
                    .arg(u8::from(progress.waits_for_shared))
                    .invoke::<u64>(connection)
            })
            .map(|kept| kept != 2)
    }

    /// The connection, for what the callers need to know of it (sizes, refusals).
    pub fn valkey(&self) -> &Valkey {
        &self.valkey
    }

    /// Job `id` as the server holds it, `Ok(None)` when it has none.
    pub fn get(&self, id: &str) -> Result<Option<JobRecord>, ValkeyError> {
        Ok(match self.lookup(id)? {
            Lookup::Found(record) => Some(*record),
            Lookup::Ended | Lookup::Absent => None,
        })
    }

    /// What the server holds under job `id`.
    pub(crate) fn lookup(&self, id: &str) -> Result<Lookup, ValkeyError> {
        let key = job_key(id);
        let fields: HashMap<String, Vec<u8>> = self
            .valkey
            .run(|connection| redis::cmd("HGETALL").arg(&key).query(connection))?;
        Ok(match record_of(id, &fields) {
            Some(record) => Lookup::Found(Box::new(record)),
            None if fields.is_empty() => Lookup::Absent,
            None => Lookup::Ended,
        })
    }

    /// Whether job `id` was cancelled (through any replica).
    pub(crate) fn is_cancelled(&self, id: &str) -> Result<bool, ValkeyError> {
        let key = job_key(id);
        self.valkey.run(|connection| {
            redis::cmd("HEXISTS")
                .arg(&key)
                .arg("cancelled")
                .query::<bool>(connection)
        })
    }

    /// Cancels job `id`: its record becomes a mark that it was cancelled (kept `retention`),
    /// which the replica running it sees at its next heartbeat, and stops. `Ok(false)` when
    /// there was no such job.
    pub fn cancel(&self, id: &str, retention: Duration) -> Result<bool, ValkeyError> {
        let key = job_key(id);
        let existed: u64 = self.valkey.run(|connection| {
            self.cancel
                .key(&key)
                .key(LEASES)
                .arg(id)
                .arg(millis(retention))
                .invoke(connection)
        })?;
        Ok(existed == 1)
    }

    /// Claims up to `at_most` unfinished jobs whose replica stopped renewing them, for this one;
    /// the records that could be read (the others' leases end again).
    pub(crate) fn claim_orphans(&self, at_most: usize) -> Result<Vec<JobRecord>, ValkeyError> {
        if at_most == 0 {
            return Ok(Vec::new());
        }
        let ids: Vec<String> = self.valkey.run(|connection| {
            self.claim_orphans
                .key(LEASES)
                .arg(at_most)
                .arg(millis(LEASE))
                .arg(&self.instance)
                .arg("tvi:jobs:")
                .invoke(connection)
        })?;
        Ok(ids
            .iter()
            .filter_map(|id| self.get(id).ok().flatten())
            .collect())
    }

    /// Counts a run of job `id` (one this replica adopted): the runs so far, this one included.
    pub(crate) fn begin_run(&self, id: &str) -> Result<u32, ValkeyError> {
        let key = job_key(id);
        self.valkey.run(|connection| {
            redis::cmd("HINCRBY")
                .arg(&key)
                .arg("attempts")
                .arg(1)
                .query::<u32>(connection)
        })
    }

    /// Whether the server may have lost jobs lately (it restarted empty, was flushed, or
    /// evicted): its mark `tvi:jobs:since` is missing (then set, by the server's clock) or was
    /// set less than [`REPUBLISH_WINDOW`] ago. Within that window the replicas running jobs
    /// publish them again, so a job the server does not hold may still be alive.
    pub(crate) fn recently_emptied(&self) -> Result<bool, ValkeyError> {
        let fresh: u64 = self.valkey.run(|connection| {
            self.since
                .key(SINCE)
                .arg(millis(REPUBLISH_WINDOW))
                .invoke(connection)
        })?;
        Ok(fresh == 1)
    }
}

/// The mark of how long the server has held the jobs' records.
const SINCE: &str = "tvi:jobs:since";

/// How long after the server lost its records a job it does not hold may still be alive: a
/// lease and two heartbeats, within which every replica publishes its jobs again.
pub(crate) const REPUBLISH_WINDOW: Duration = Duration::from_secs(LEASE.as_secs() + 2);

/// Sets the mark if it is missing; 1 when it is younger than ARGV[1] ms.
const SINCE_SCRIPT: &str = r#"
local now = redis.call('TIME')
local now_ms = tonumber(now[1]) * 1000 + math.floor(tonumber(now[2]) / 1000)
local since = redis.call('GET', KEYS[1])
if not since then
  redis.call('SET', KEYS[1], now_ms)
  return 1
end
if now_ms - tonumber(since) < tonumber(ARGV[1]) then
  return 1
end
return 0
"#;

/// A record from its hash's fields; `None` for an empty (absent) or unreadable one.
fn record_of(id: &str, fields: &HashMap<String, Vec<u8>>) -> Option<JobRecord> {
    if fields.contains_key("cancelled") {
        return None;
    }
    let text = |name: &str| fields.get(name).and_then(|v| std::str::from_utf8(v).ok());
    let number = |name: &str| text(name).and_then(|v| v.parse::<u64>().ok());
    let answer = match (number("status"), fields.get("answer_body")) {
        (Some(status), Some(body)) => Some((
            StatusCode::from_u16(u16::try_from(status).ok()?).ok()?,
            decode_headers(fields.get("answer_headers").map_or(&b"[]"[..], |v| v)),
            Bytes::from(body.clone()),
            from_unix_ms(number("finished_at_ms")?),
        )),
        _ => None,
    };
    let request = text("request_head")
        .and_then(|head| serde_json::from_str::<serde_json::Value>(head).ok())
        .and_then(|head| {
            Some(StoredRequest {
                method: head["method"].as_str()?.to_string(),
                uri: head["uri"].as_str()?.to_string(),
                headers: serde_json::from_value(head["headers"].clone()).ok()?,
                body: Bytes::from(fields.get("request_body")?.clone()),
            })
        });
    Some(JobRecord {
        id: id.to_string(),
        operation: text("operation")?.to_string(),
        owner_tag: text("owner")?.to_string(),
        submitted_at: from_unix_ms(number("submitted_at_ms")?),
        time_limit: Duration::from_millis(number("time_limit_ms")?),
        retention: Duration::from_millis(number("retention_ms")?),
        progress: ProgressSnapshot {
            began: number("began") == Some(1),
            planned_frequencies: number("planned").unwrap_or(0),
            done_frequencies: number("done").unwrap_or(0),
            waits_for_shared: number("waits") == Some(1),
        },
        attempts: number("attempts").unwrap_or(1) as u32,
        answer,
        request,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    // What is kept to run a job again elsewhere: how to read its body and what to answer in,
    // never a credential, and no `Accept-Encoding` (the kept answer is read by any client).
    #[test]
    fn a_stored_request_keeps_the_headers_that_shape_its_answer_only() {
        let mut headers = HeaderMap::new();
        for (name, value) in [
            ("content-type", "application/json"),
            ("accept", "text/csv"),
            ("authorization", "Bearer secret"),
            ("proxy-authorization", "Basic c2VjcmV0"),
            ("x-api-key", "secret"),
            ("cookie", "session=secret"),
            ("accept-encoding", "br"),
            ("origin", "https://portal.example"),
            ("prefer", "respond-async"),
        ] {
            headers.insert(
                HeaderName::from_static(name),
                HeaderValue::from_static(value),
            );
        }
        let stored = StoredRequest::new("POST", "/levels", &headers, Bytes::from_static(b"{}"));
        let mut kept: Vec<&str> = stored.headers.iter().map(|(n, _)| n.as_str()).collect();
        kept.sort_unstable();
        assert_eq!(kept, ["accept", "content-type"]);
    }

    #[test]
    fn answer_headers_survive_their_encoding() {
        let mut headers = HeaderMap::new();
        headers.insert("content-type", HeaderValue::from_static("text/csv"));
        headers.insert("retry-after", HeaderValue::from_static("5"));
        assert_eq!(decode_headers(encode_headers(&headers).as_bytes()), headers);
        assert!(decode_headers(b"not json").is_empty());
    }
}
