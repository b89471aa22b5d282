//! Jobs: requests computed in the background (`Prefer: respond-async`, RFC 7240), their
//! progress, and their answers, kept for a while after they end.
//!
//! A job is an ordinary request run without the client waiting: it goes through the same
//! handlers, worker pool and limits, with its own time limit instead of the request timeout. At
//! most `max_jobs` are held at once, of every state: a new one makes room by dropping the
//! finished job that ended first, and is refused when all held jobs are unfinished. A finished
//! job's answer is kept for `retention`, then the job is forgotten.
//!
//! With a shared server (`--cache-url`), every job is also published there
//! ([`valkey_records`]): any replica answers its state and result, and a job whose replica died
//! is run again by another.

pub mod valkey_records;

use std::collections::HashMap;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant, SystemTime};

use axum::body::Bytes;
use axum::http::{HeaderMap, StatusCode};
use tokio::sync::watch;
use tokio::task::AbortHandle;

use crate::domain::progress::{ProgressSnapshot, WorkProgress};
use crate::machinery::upload_buffer::{Reservation, UploadBuffer};

/// Default for [`JobSettings::max_jobs`].
pub(crate) const DEFAULT_MAX_JOBS: usize = 16;
/// Default for [`JobSettings::max_jobs_per_key`]: a quarter of the default places.
pub(crate) const DEFAULT_MAX_JOBS_PER_KEY: usize = 4;
/// Default for [`JobSettings::memory_bytes`], MiB.
pub(crate) const DEFAULT_JOB_MEMORY_MIB: usize = 256;
/// Default for [`JobSettings::time_limit`], s.
pub(crate) const DEFAULT_JOB_TIME_LIMIT_SECONDS: f64 = 600.0;
/// Default for [`JobSettings::retention`], s.
pub(crate) const DEFAULT_JOB_RETENTION_SECONDS: f64 = 600.0;
/// Seconds a client is asked to wait before submitting again to a stopping service.
pub(crate) const STOPPING_RETRY_AFTER_SECONDS: u64 = 5;
/// Largest answer a job keeps: held answers are bounded by this times `max_jobs`. A larger one
/// is asked for synchronously, where it is streamed.
pub(crate) const MAX_JOB_ANSWER_BYTES: usize = 64 << 20;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JobSettings {
    /// Jobs held at once, unfinished and finished together.
    pub max_jobs: usize,
    /// Unfinished jobs of one key at once.
    pub max_jobs_per_key: usize,
    /// Bytes the jobs hold together: bodies of unfinished ones, answers of finished ones.
    pub memory_bytes: usize,
    /// Longest a job may take from its submission, waiting for a worker included.
    pub time_limit: Duration,
    /// How long a finished job and its answer are kept.
    pub retention: Duration,
}

impl Default for JobSettings {
    fn default() -> Self {
        Self {
            max_jobs: DEFAULT_MAX_JOBS,
            max_jobs_per_key: DEFAULT_MAX_JOBS_PER_KEY,
            memory_bytes: DEFAULT_JOB_MEMORY_MIB << 20,
            time_limit: Duration::from_secs_f64(DEFAULT_JOB_TIME_LIMIT_SECONDS),
            retention: Duration::from_secs_f64(DEFAULT_JOB_RETENTION_SECONDS),
        }
    }
}

/// A request marked as run by a job (a request extension): its handlers take the job's time
/// limit for the request timeout, wait for a worker rather than being refused, and count their
/// work into the job's progress.
#[derive(Clone, Debug)]
pub(crate) struct JobContext {
    pub time_limit: Duration,
    /// The index of the API key that submitted it: its work waits in that key's turn.
    pub owner: Option<usize>,
}

/// A request run again for a job another replica started (a request extension, set by this
/// process only): it belongs to the job's owner, and it is that job's run, not a new job.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ResumedJob {
    pub owner: Option<usize>,
}

/// What a job answered: the status, headers (media type, `Retry-After`, …) and body its request
/// would have had.
#[derive(Clone, Debug)]
pub struct JobAnswer {
    pub status: StatusCode,
    pub headers: HeaderMap,
    pub body: Bytes,
    finished: Instant,
    pub finished_at: SystemTime,
}

impl JobAnswer {
    pub fn new(status: StatusCode, headers: HeaderMap, body: Bytes) -> Self {
        Self {
            status,
            headers,
            body,
            finished: Instant::now(),
            finished_at: SystemTime::now(),
        }
    }

    /// An answer that ended at `finished_at` (as another replica recorded it).
    pub(crate) fn ended_at(
        status: StatusCode,
        headers: HeaderMap,
        body: Bytes,
        finished_at: SystemTime,
    ) -> Self {
        let ago = SystemTime::now()
            .duration_since(finished_at)
            .unwrap_or_default();
        Self {
            status,
            headers,
            body,
            finished: Instant::now().checked_sub(ago).unwrap_or_else(Instant::now),
            finished_at,
        }
    }
}

/// What is seen of a job at one moment, held here or by another replica.
#[derive(Clone, Debug)]
pub struct JobView {
    pub id: String,
    pub operation: String,
    pub state: JobState,
    pub progress: ProgressSnapshot,
    pub submitted_at: SystemTime,
    pub age: Duration,
    pub expires_at: SystemTime,
    pub answer: Option<Arc<JobAnswer>>,
}

impl JobView {
    /// A job as the shared server holds it.
    pub(crate) fn of_record(record: valkey_records::JobRecord) -> Self {
        let answer = record.answer.map(|(status, headers, body, finished_at)| {
            Arc::new(JobAnswer::ended_at(status, headers, body, finished_at))
        });
        let state = match &answer {
            Some(answer) if answer.status.is_success() => JobState::Succeeded,
            Some(_) => JobState::Failed,
            None if record.progress.began => JobState::Running,
            None => JobState::Queued,
        };
        let expires_at = match &answer {
            Some(answer) => answer.finished_at + record.retention,
            None => record.submitted_at + record.time_limit + record.retention,
        };
        Self {
            id: record.id,
            operation: record.operation,
            state,
            progress: record.progress,
            age: SystemTime::now()
                .duration_since(record.submitted_at)
                .unwrap_or_default(),
            submitted_at: record.submitted_at,
            expires_at,
            answer,
        }
    }
}

/// Where a job stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JobState {
    /// Waiting for a worker.
    Queued,
    Running,
    /// Ended with a success (2xx) answer.
    Succeeded,
    /// Ended with a problem (its answer is the problem its request would have had).
    Failed,
}

/// One job.
#[derive(Debug)]
pub struct Job {
    pub id: String,
    /// The operation, as `POST /levels`.
    pub operation: String,
    /// The index of the API key that submitted it; another key does not see it.
    owner: Option<usize>,
    pub submitted_at: SystemTime,
    submitted: Instant,
    pub progress: Arc<WorkProgress>,
    answer: watch::Sender<Option<Arc<JobAnswer>>>,
    task: Mutex<Option<AbortHandle>>,
    retention: Duration,
    time_limit: Duration,
    /// Whether the shared server holds its record (it may not have answered at submission).
    published: std::sync::atomic::AtomicBool,
    /// Its request, kept while it is unfinished to publish it (again) with its record.
    request: Mutex<Option<valkey_records::StoredRequest>>,
    /// Whether the shared server holds its answer: until it does, this replica keeps its lease
    /// (another would take it for an orphan and run it again) and tries again.
    answer_recorded: std::sync::atomic::AtomicBool,
    /// Times recording its answer in the shared server failed: given up after a few.
    record_failures: std::sync::atomic::AtomicU32,
    /// Its room in the jobs' byte budget: its body while unfinished, then its answer.
    memory: Mutex<Option<Reservation>>,
}

fn lock<T>(mutex: &Mutex<T>) -> MutexGuard<'_, T> {
    mutex
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

impl Job {
    pub fn state(&self) -> JobState {
        match self.answer() {
            Some(answer) if answer.status.is_success() => JobState::Succeeded,
            Some(_) => JobState::Failed,
            None if self.progress.snapshot().began => JobState::Running,
            None => JobState::Queued,
        }
    }

    pub fn progress(&self) -> ProgressSnapshot {
        self.progress.snapshot()
    }

    pub(crate) fn view(&self) -> JobView {
        JobView {
            id: self.id.clone(),
            operation: self.operation.clone(),
            state: self.state(),
            progress: self.progress(),
            submitted_at: self.submitted_at,
            age: self.age(),
            expires_at: self.expires_at(),
            answer: self.answer(),
        }
    }

    /// Keeps its request for publishing (a job of a shared server).
    pub(crate) fn keep_request(&self, request: valkey_records::StoredRequest) {
        if self.answer().is_none() {
            *lock(&self.request) = Some(request);
        }
    }

    /// Its record for the shared server, its owner given as a tag.
    pub fn record(&self, owner_tag: String) -> valkey_records::JobRecord {
        valkey_records::JobRecord {
            id: self.id.clone(),
            operation: self.operation.clone(),
            owner_tag,
            submitted_at: self.submitted_at,
            time_limit: self.time_limit,
            retention: self.retention,
            progress: self.progress(),
            // Published from the replica running it: this run is its first as far as the
            // server knows (a server that restarted empty forgets earlier ones).
            attempts: 1,
            answer: None,
            request: lock(&self.request).clone(),
        }
    }

    /// Whether the shared server holds its record.
    pub(crate) fn is_published(&self) -> bool {
        self.published.load(std::sync::atomic::Ordering::Acquire)
    }

    /// Whether the shared server holds its answer.
    pub(crate) fn is_answer_recorded(&self) -> bool {
        self.answer_recorded
            .load(std::sync::atomic::Ordering::Acquire)
    }

    /// Counts a failed attempt at recording its answer; the count so far.
    pub(crate) fn record_failed(&self) -> u32 {
        self.record_failures
            .fetch_add(1, std::sync::atomic::Ordering::AcqRel)
            + 1
    }

    pub(crate) fn mark_answer_recorded(&self) {
        self.answer_recorded
            .store(true, std::sync::atomic::Ordering::Release);
    }

    pub(crate) fn mark_published(&self) {
        self.published
            .store(true, std::sync::atomic::Ordering::Release);
    }

    pub fn retention(&self) -> Duration {
        self.retention
    }

    pub(crate) fn time_limit(&self) -> Duration {
        self.time_limit
    }

    /// The index of the key that submitted it.
    pub(crate) fn owner(&self) -> Option<usize> {
        self.owner
    }

    /// How long it may still take: its time limit less its age (a job taken over from another
    /// replica keeps its submission time).
    pub(crate) fn remaining_time(&self) -> Duration {
        self.time_limit.saturating_sub(self.age())
    }

    pub fn answer(&self) -> Option<Arc<JobAnswer>> {
        self.answer.borrow().clone()
    }

    /// The context its request runs with.
    pub(crate) fn context(&self) -> JobContext {
        JobContext {
            time_limit: self.remaining_time(),
            owner: self.owner,
        }
    }

    /// Records its answer (the first one only) and wakes those waiting for it.
    pub fn finish(&self, answer: JobAnswer) {
        self.answer.send_if_modified(|held| {
            if held.is_some() {
                return false;
            }
            *held = Some(Arc::new(answer));
            true
        });
        lock(&self.task).take();
        lock(&self.request).take();
    }

    /// The task computing it, aborted when the job is cancelled.
    pub(crate) fn attach(&self, task: AbortHandle) {
        if self.answer().is_none() {
            *lock(&self.task) = Some(task);
        }
    }

    /// Its answer, once it has one, or `None` after `wait`.
    pub(crate) async fn answer_within(&self, wait: Duration) -> Option<Arc<JobAnswer>> {
        let mut receiver = self.answer.subscribe();
        let ended = tokio::time::timeout(wait, receiver.wait_for(Option::is_some)).await;
        match ended {
            Ok(Ok(answer)) => answer.clone(),
            _ => None,
        }
    }

    /// Stops its work: the task is aborted and the computation stops before its next frequency.
    fn cancel(&self) {
        self.progress.cancel();
        if let Some(task) = lock(&self.task).take() {
            task.abort();
        }
    }

    /// When it will be forgotten: `retention` after it ends (an unfinished job ends by its time
    /// limit at the latest).
    pub(crate) fn expires_at(&self) -> SystemTime {
        match self.answer() {
            Some(answer) => answer.finished_at + self.retention,
            None => self.submitted_at + self.time_limit + self.retention,
        }
    }

    fn has_expired(&self, now: Instant) -> bool {
        self.answer()
            .is_some_and(|answer| now.duration_since(answer.finished) >= self.retention)
    }

    /// How long since it was submitted.
    pub(crate) fn age(&self) -> Duration {
        self.submitted.elapsed()
    }
}

/// Forgets the finished job that ended first, its room in the jobs' budget with it; `false`
/// when no job has finished.
fn forget_oldest_finished(jobs: &mut HashMap<String, Arc<Job>>) -> bool {
    let oldest = jobs
        .values()
        .filter_map(|job| job.answer().map(|answer| (answer.finished, job.id.clone())))
        .min()
        .map(|(_, id)| id);
    // Its room is given back at once, whoever still holds the job (a poll being answered).
    oldest
        .and_then(|id| jobs.remove(&id))
        .map(|job| lock(&job.memory).take())
        .is_some()
}

/// Why a job is not taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum JobsFull {
    #[error("{max_jobs} jobs are held, none of them finished")]
    Service { max_jobs: usize },
    #[error("this key holds {per_key} unfinished jobs")]
    Key { per_key: usize },
    #[error("the jobs hold their {limit_bytes} bytes already")]
    Memory { limit_bytes: usize },
    #[error("the service is stopping")]
    Stopping,
}

/// Why a job's answer is not kept.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum AnswerRoom {
    /// Larger than the whole budget: never kept.
    TooLarge { limit_bytes: usize },
    /// The unfinished jobs' bodies and the answers held take the budget now.
    Full { limit_bytes: usize },
}

/// The jobs held by one service.
#[derive(Debug)]
pub struct JobRegistry {
    settings: JobSettings,
    jobs: Mutex<HashMap<String, Arc<Job>>>,
    /// The server the replicas share jobs in, if any.
    shared: Option<Arc<valkey_records::SharedJobs>>,
    /// Jobs cancelled here while the shared server did not answer.
    pending_cancellations: Mutex<Vec<String>>,
    /// What the jobs hold together: bodies and answers.
    memory: UploadBuffer,
    /// SIGTERM was received: no new job is taken.
    stopping: std::sync::atomic::AtomicBool,
}

impl JobRegistry {
    pub fn new(settings: JobSettings) -> Self {
        Self {
            settings,
            jobs: Mutex::new(HashMap::new()),
            shared: None,
            pending_cancellations: Mutex::new(Vec::new()),
            memory: UploadBuffer::new(settings.memory_bytes),
            stopping: std::sync::atomic::AtomicBool::new(false),
        }
    }

    /// Jobs held here and published in `shared`.
    pub(crate) fn with_shared(
        settings: JobSettings,
        shared: Arc<valkey_records::SharedJobs>,
    ) -> Self {
        Self {
            shared: Some(shared),
            ..Self::new(settings)
        }
    }

    pub fn shared(&self) -> Option<&Arc<valkey_records::SharedJobs>> {
        self.shared.as_ref()
    }

    pub fn settings(&self) -> JobSettings {
        self.settings
    }

    /// A new job for `operation` by the key `owner`, making room by forgetting the finished job
    /// that ended first, or refused when every held job is unfinished.
    pub fn submit(
        &self,
        owner: Option<usize>,
        operation: String,
        body_bytes: usize,
    ) -> Result<Arc<Job>, JobsFull> {
        let id = uuid::Uuid::new_v4().simple().to_string();
        // One guard for the checks and the insert: concurrent submissions of one key cannot
        // pass its share together, nor one pass the stopping check after the drain looked.
        let mut jobs = self.held();
        if self.is_stopping() {
            return Err(JobsFull::Stopping);
        }
        let owners_unfinished = jobs
            .values()
            .filter(|job| job.owner == owner && job.answer().is_none())
            .count();
        if owners_unfinished >= self.settings.max_jobs_per_key {
            return Err(JobsFull::Key {
                per_key: self.settings.max_jobs_per_key,
            });
        }
        let room = self
            .reserve_evicting(&mut jobs, body_bytes)
            .map_err(|_| JobsFull::Memory {
                limit_bytes: self.settings.memory_bytes,
            })?;
        let job = self.hold_in(&mut jobs, id, owner, operation, SystemTime::now())?;
        *lock(&job.memory) = Some(room);
        Ok(job)
    }

    /// Room for `bytes` in the jobs' budget, forgetting the finished jobs that ended first
    /// while there is none (as a new job makes room among `--max-jobs`).
    fn reserve_evicting(
        &self,
        jobs: &mut HashMap<String, Arc<Job>>,
        bytes: usize,
    ) -> Result<Reservation, AnswerRoom> {
        let limit_bytes = self.settings.memory_bytes;
        // Unlike a body being received, what a job holds may not take more than the budget.
        if bytes > self.memory.capacity_bytes() {
            return Err(AnswerRoom::TooLarge { limit_bytes });
        }
        loop {
            if let Some(room) = self.memory.try_reserve(bytes) {
                return Ok(room);
            }
            if !forget_oldest_finished(jobs) {
                return Err(AnswerRoom::Full { limit_bytes });
            }
        }
    }

    /// Takes room for `job`'s answer of `bytes` in place of its body's, forgetting the finished
    /// jobs that ended first while there is none.
    pub(crate) fn hold_answer(&self, job: &Job, bytes: usize) -> Result<(), AnswerRoom> {
        let mut jobs = self.held();
        lock(&job.memory).take();
        let room = self.reserve_evicting(&mut jobs, bytes)?;
        *lock(&job.memory) = Some(room);
        Ok(())
    }

    /// Bytes the jobs hold now (bodies and answers).
    pub fn memory_bytes(&self) -> usize {
        self.memory.reserved_bytes()
    }

    /// A job another replica started and stopped running (`record`), to run here under its id
    /// and submission time.
    pub(crate) fn adopt(
        &self,
        record: &valkey_records::JobRecord,
        owner: Option<usize>,
    ) -> Result<Arc<Job>, JobsFull> {
        self.hold(
            record.id.clone(),
            owner,
            record.operation.clone(),
            record.submitted_at,
        )
    }

    /// Jobs held here whose state the shared server does not have in full: unfinished ones,
    /// and finished ones whose answer it has not recorded yet.
    pub(crate) fn unsettled(&self) -> Vec<Arc<Job>> {
        self.held()
            .values()
            .filter(|job| job.answer().is_none() || !job.is_answer_recorded())
            .cloned()
            .collect()
    }

    /// Whether job `id` is held here.
    pub fn holds(&self, id: &str) -> bool {
        self.held().contains_key(id)
    }

    /// Keeps job `id`'s cancellation to pass on to the shared server, which did not answer.
    pub(crate) fn cancel_later(&self, id: String) {
        lock(&self.pending_cancellations).push(id);
    }

    /// The cancellations the shared server has not had yet, taken.
    pub(crate) fn take_pending_cancellations(&self) -> Vec<String> {
        std::mem::take(&mut *lock(&self.pending_cancellations))
    }

    /// How many more unfinished jobs this replica can take.
    pub(crate) fn free_places(&self) -> usize {
        let unfinished = self
            .held()
            .values()
            .filter(|job| job.answer().is_none())
            .count();
        self.settings.max_jobs.saturating_sub(unfinished)
    }

    fn hold(
        &self,
        id: String,
        owner: Option<usize>,
        operation: String,
        submitted_at: SystemTime,
    ) -> Result<Arc<Job>, JobsFull> {
        self.hold_in(&mut self.held(), id, owner, operation, submitted_at)
    }

    fn hold_in(
        &self,
        jobs: &mut HashMap<String, Arc<Job>>,
        id: String,
        owner: Option<usize>,
        operation: String,
        submitted_at: SystemTime,
    ) -> Result<Arc<Job>, JobsFull> {
        if jobs.len() >= self.settings.max_jobs && !forget_oldest_finished(jobs) {
            return Err(JobsFull::Service {
                max_jobs: self.settings.max_jobs,
            });
        }
        let age = SystemTime::now()
            .duration_since(submitted_at)
            .unwrap_or_default();
        let job = Arc::new(Job {
            id,
            operation,
            owner,
            submitted_at,
            submitted: Instant::now().checked_sub(age).unwrap_or_else(Instant::now),
            progress: Arc::new(WorkProgress::default()),
            answer: watch::Sender::new(None),
            task: Mutex::new(None),
            retention: self.settings.retention,
            time_limit: self.settings.time_limit,
            published: std::sync::atomic::AtomicBool::new(false),
            request: Mutex::new(None),
            answer_recorded: std::sync::atomic::AtomicBool::new(false),
            record_failures: std::sync::atomic::AtomicU32::new(0),
            memory: Mutex::new(None),
        });
        jobs.insert(job.id.clone(), job.clone());
        Ok(job)
    }

    /// The job `id` if `owner` submitted it and it has not expired.
    pub fn get(&self, id: &str, owner: Option<usize>) -> Option<Arc<Job>> {
        self.held()
            .get(id)
            .filter(|job| job.owner == owner)
            .cloned()
    }

    /// Cancels the job `id` of `owner` (if unfinished) and forgets it.
    pub fn remove(&self, id: &str, owner: Option<usize>) -> Option<Arc<Job>> {
        let mut jobs = self.held();
        if jobs.get(id).is_none_or(|job| job.owner != owner) {
            return None;
        }
        let job = jobs.remove(id)?;
        job.cancel();
        Some(job)
    }

    /// Cancels and forgets job `id` held here, whoever owns it (it was cancelled through another
    /// replica, or another replica runs it now).
    pub(crate) fn forget(&self, id: &str) {
        if let Some(job) = self.held().remove(id) {
            job.cancel();
        }
    }

    /// From now on no new job is taken (the service is stopping): set under the jobs' lock, so
    /// that every job submitted before is among those the drain then looks at.
    pub(crate) fn begin_stopping(&self) {
        let _jobs = lock(&self.jobs);
        self.stopping
            .store(true, std::sync::atomic::Ordering::Release);
    }

    pub(crate) fn is_stopping(&self) -> bool {
        self.stopping.load(std::sync::atomic::Ordering::Acquire)
    }

    /// The unfinished jobs held here, queued ones and running ones.
    pub fn unfinished(&self) -> (Vec<Arc<Job>>, Vec<Arc<Job>>) {
        self.held()
            .values()
            .filter(|job| job.answer().is_none())
            .cloned()
            .partition(|job| job.state() == JobState::Queued)
    }

    /// Stops job `id`'s work and gives it `answer` (what a client polling it meanwhile sees);
    /// with a shared server, forgets it instead, so that another replica takes it over.
    pub(crate) fn abandon(&self, job: &Job, answer: JobAnswer) {
        if self.shared.is_some() {
            self.forget(&job.id);
        } else {
            job.cancel();
            job.finish(answer);
        }
    }

    /// Jobs held now per state: queued, running, finished.
    pub fn counts(&self) -> (usize, usize, usize) {
        self.held()
            .values()
            .fold((0, 0, 0), |(queued, running, finished), job| {
                match job.state() {
                    JobState::Queued => (queued + 1, running, finished),
                    JobState::Running => (queued, running + 1, finished),
                    JobState::Succeeded | JobState::Failed => (queued, running, finished + 1),
                }
            })
    }

    /// The held jobs, the expired ones forgotten first.
    fn held(&self) -> MutexGuard<'_, HashMap<String, Arc<Job>>> {
        let mut jobs = lock(&self.jobs);
        let now = Instant::now();
        jobs.retain(|_, job| !job.has_expired(now));
        jobs
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn registry(max_jobs: usize, retention_s: f64) -> JobRegistry {
        JobRegistry::new(JobSettings {
            max_jobs,
            max_jobs_per_key: usize::MAX,
            retention: Duration::from_secs_f64(retention_s),
            ..JobSettings::default()
        })
    }

    fn answer(status: u16) -> JobAnswer {
        JobAnswer::new(
            StatusCode::from_u16(status).unwrap(),
            HeaderMap::new(),
            Bytes::from_static(b"{}"),
        )
    }

    #[test]
    fn a_full_registry_forgets_the_oldest_finished_job_and_refuses_when_none_is() {
        let jobs = registry(2, 600.0);
        let first = jobs.submit(None, "POST /levels".into(), 0).unwrap();
        let second = jobs.submit(None, "POST /levels".into(), 0).unwrap();
        assert_eq!(
            jobs.submit(None, "POST /levels".into(), 0).unwrap_err(),
            JobsFull::Service { max_jobs: 2 }
        );
        second.finish(answer(200));
        first.finish(answer(422));
        assert_eq!(first.state(), JobState::Failed);
        let third = jobs.submit(None, "POST /levels".into(), 0).unwrap();
        // The second ended first: it made room.
        assert!(jobs.get(&second.id, None).is_none());
        assert!(jobs.get(&first.id, None).is_some());
        assert_eq!(third.state(), JobState::Queued);
    }

    // One key's unfinished jobs are bounded: another key still has places, and a finished job
    // frees its key's place.
    #[test]
    fn a_key_holds_at_most_its_share_of_unfinished_jobs() {
        let jobs = JobRegistry::new(JobSettings {
            max_jobs: 8,
            max_jobs_per_key: 2,
            ..JobSettings::default()
        });
        let first = jobs.submit(Some(1), "POST /tvi".into(), 0).unwrap();
        jobs.submit(Some(1), "POST /tvi".into(), 0).unwrap();
        assert_eq!(
            jobs.submit(Some(1), "POST /tvi".into(), 0).unwrap_err(),
            JobsFull::Key { per_key: 2 }
        );
        assert!(jobs.submit(Some(2), "POST /tvi".into(), 0).is_ok());
        first.finish(answer(200));
        assert!(jobs.submit(Some(1), "POST /tvi".into(), 0).is_ok());
    }

    // The jobs' bodies and answers share one budget: a body that does not fit is refused, an
    // answer takes its body's room, and a finished job forgotten gives its room back.
    #[test]
    fn bodies_and_answers_share_one_budget() {
        let jobs = JobRegistry::new(JobSettings {
            memory_bytes: 1 << 20,
            ..JobSettings::default()
        });
        let first = jobs.submit(None, "POST /tvi".into(), 700 << 10).unwrap();
        assert_eq!(
            jobs.submit(None, "POST /tvi".into(), 400 << 10)
                .unwrap_err(),
            JobsFull::Memory {
                limit_bytes: 1 << 20
            }
        );
        // Its answer takes the body's place; one over the whole budget is never kept.
        assert_eq!(
            jobs.hold_answer(&first, 2 << 20),
            Err(AnswerRoom::TooLarge {
                limit_bytes: 1 << 20
            })
        );
        assert_eq!(jobs.hold_answer(&first, 100 << 10), Ok(()));
        first.finish(answer(200));
        let second = jobs.submit(None, "POST /tvi".into(), 400 << 10).unwrap();
        assert_eq!(jobs.memory_bytes(), 576 << 10);
        // No room beside them: the finished job that ended first is forgotten to make it.
        let third = jobs.submit(None, "POST /tvi".into(), 500 << 10).unwrap();
        assert!(jobs.get(&first.id, None).is_none());
        drop(first);
        // Unfinished jobs are never forgotten for room: an answer that does not fit now is
        // refused as the budget being full, not as too large.
        assert_eq!(
            jobs.hold_answer(&second, 700 << 10),
            Err(AnswerRoom::Full {
                limit_bytes: 1 << 20
            })
        );
        drop((second, third));
    }

    // A submission after the stop began is refused (the drain has looked at the jobs then).
    #[test]
    fn no_job_is_taken_once_stopping() {
        let jobs = registry(4, 600.0);
        jobs.begin_stopping();
        assert_eq!(
            jobs.submit(None, "POST /tvi".into(), 0).unwrap_err(),
            JobsFull::Stopping
        );
    }

    #[test]
    fn a_job_is_seen_by_its_owner_only_and_forgotten_after_its_retention() {
        let jobs = registry(4, 0.05);
        let job = jobs.submit(Some(1), "POST /tvi".into(), 0).unwrap();
        assert!(jobs.get(&job.id, Some(0)).is_none());
        assert!(jobs.get(&job.id, None).is_none());
        assert!(jobs.remove(&job.id, Some(0)).is_none());
        assert!(jobs.get(&job.id, Some(1)).is_some());
        job.finish(answer(200));
        assert_eq!(jobs.counts(), (0, 0, 1));
        std::thread::sleep(Duration::from_millis(80));
        assert!(jobs.get(&job.id, Some(1)).is_none());
        assert_eq!(jobs.counts(), (0, 0, 0));
    }

    #[test]
    fn removing_an_unfinished_job_cancels_its_work() {
        let jobs = registry(4, 600.0);
        let job = jobs.submit(None, "POST /levels".into(), 0).unwrap();
        let progress = job.progress.clone();
        assert!(jobs.remove(&job.id, None).is_some());
        assert!(progress.is_cancelled());
        assert!(jobs.get(&job.id, None).is_none());
    }

    #[tokio::test]
    async fn waiting_for_an_answer_ends_when_it_comes_or_when_the_wait_is_over() {
        let jobs = registry(4, 600.0);
        let job = jobs.submit(None, "POST /levels".into(), 0).unwrap();
        assert!(job.answer_within(Duration::from_millis(10)).await.is_none());
        let finisher = job.clone();
        tokio::spawn(async move { finisher.finish(answer(200)) });
        let first = job.answer_within(Duration::from_secs(5)).await.unwrap();
        assert_eq!(first.status, StatusCode::OK);
        // A second answer does not replace the first.
        job.finish(answer(500));
        assert_eq!(job.answer().unwrap().status, StatusCode::OK);
    }
}
