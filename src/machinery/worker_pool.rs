//! A bounded pool for the CPU work of requests: at most `workers` jobs run at once on blocking
//! threads, at most `queue_capacity` more wait; beyond that a job is refused at once, so that
//! overload is answered with 503 rather than queued without bound.
//!
//! Jobs (`Prefer: respond-async`) wait for a place of their own first, the [`JobLane`]: at most
//! `workers − 1` of them run at once (one with a single worker), so that a worker is always left
//! for synchronous requests, and the jobs waiting for it are served one key at a time in turn,
//! so that one caller's backlog delays only that caller. A job waiting there holds no place of
//! the pool's queue.

use std::collections::{BTreeMap, VecDeque};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use tokio::sync::{OwnedSemaphorePermit, Semaphore, oneshot};

use crate::machinery::work_ledger::WorkLedger;

#[derive(Clone, Debug)]
pub struct WorkerPool {
    /// Permits for running and waiting jobs together.
    admission: Arc<Semaphore>,
    /// Permits for running jobs.
    running: Arc<Semaphore>,
    workers: usize,
    queue_capacity: usize,
    refused: Arc<AtomicU64>,
    /// The model work admitted to the pool's jobs, and the machine's pace at it.
    ledger: Arc<WorkLedger>,
    /// The places of jobs.
    job_lane: Arc<JobLane>,
}

/// Whose job waits: the index of its API key (none when keys are off).
pub(crate) type JobOwner = Option<usize>;

/// The places jobs run in, given to waiting jobs one owner at a time in turn (round robin over
/// the owners, first come first served within one).
#[derive(Debug)]
pub(crate) struct JobLane {
    places: usize,
    queue: Mutex<LaneQueue>,
}

#[derive(Debug, Default)]
struct LaneQueue {
    taken: usize,
    waiting: BTreeMap<JobOwner, VecDeque<oneshot::Sender<LanePlace>>>,
    last_served: Option<JobOwner>,
}

impl LaneQueue {
    /// The owner after the last one served that has a job waiting, else the first.
    fn next_owner(&self) -> Option<JobOwner> {
        use std::ops::Bound::{Excluded, Unbounded};
        let after = self
            .last_served
            .and_then(|last| self.waiting.range((Excluded(last), Unbounded)).next());
        after
            .or_else(|| self.waiting.iter().next())
            .map(|(owner, _)| *owner)
    }
}

/// A job's place in the lane, given back (to the next owner's job) when dropped.
#[derive(Debug)]
pub(crate) struct LanePlace {
    lane: Option<Arc<JobLane>>,
}

impl Drop for LanePlace {
    fn drop(&mut self) {
        if let Some(lane) = self.lane.take() {
            lane.hand_over();
        }
    }
}

fn lock<T>(mutex: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    mutex
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

impl JobLane {
    pub fn new(places: usize) -> Arc<Self> {
        Arc::new(Self {
            places: places.max(1),
            queue: Mutex::new(LaneQueue::default()),
        })
    }

    /// A place for a job of `owner`: at once when one is free and nobody waits, else in the
    /// owners' turn. A job that stops waiting (cancelled) gives its turn up.
    pub(crate) async fn acquire(self: &Arc<Self>, owner: JobOwner) -> LanePlace {
        let waiting = {
            let mut queue = lock(&self.queue);
            if queue.taken < self.places && queue.waiting.is_empty() {
                queue.taken += 1;
                queue.last_served = Some(owner);
                return LanePlace {
                    lane: Some(self.clone()),
                };
            }
            let (sender, receiver) = oneshot::channel();
            queue.waiting.entry(owner).or_default().push_back(sender);
            receiver
        };
        // A sender is dropped unanswered only with the lane itself.
        waiting.await.unwrap_or(LanePlace { lane: None })
    }

    /// A place was given back: to the next owner's first job still waiting, else freed.
    fn hand_over(self: &Arc<Self>) {
        let mut queue = lock(&self.queue);
        while let Some(owner) = queue.next_owner() {
            let jobs = queue.waiting.get_mut(&owner).expect("a waiting owner");
            let sender = jobs.pop_front().expect("owners without jobs are removed");
            if jobs.is_empty() {
                queue.waiting.remove(&owner);
            }
            let place = LanePlace {
                lane: Some(self.clone()),
            };
            match sender.send(place) {
                Ok(()) => {
                    queue.last_served = Some(owner);
                    return;
                }
                // That job stopped waiting: the place is not its to give back.
                Err(mut place) => place.lane = None,
            }
        }
        queue.taken -= 1;
    }
}

/// A place in the pool, held from admission until the job has run.
#[derive(Debug)]
pub struct Admission {
    permit: OwnedSemaphorePermit,
    running: Arc<Semaphore>,
    /// A job's place in the job lane, held until its work has run.
    lane: Option<LanePlace>,
}

impl Admission {
    /// Waits for a worker and runs `job` on it; admitted already, it can only fail by panicking.
    pub async fn run<T, F>(self, job: F) -> Result<T, JobPanicked>
    where
        T: Send + 'static,
        F: FnOnce() -> T + Send + 'static,
    {
        let running = self
            .running
            .acquire_owned()
            .await
            .expect("the semaphore is never closed");
        let admitted = (self.permit, self.lane);
        let handle = tokio::task::spawn_blocking(move || {
            let _permits = (admitted, running);
            job()
        });
        handle.await.map_err(|error| {
            let message = match error.try_into_panic() {
                Ok(payload) => panic_message(payload.as_ref()),
                Err(error) => error.to_string(),
            };
            JobPanicked(message)
        })
    }
}

/// The message a panic was raised with.
pub(crate) fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "non-string panic".into())
}

/// A job's panic message.
#[derive(Debug, PartialEq, Eq, thiserror::Error)]
#[error("the job panicked: {0}")]
pub struct JobPanicked(pub String);

/// Why a job did not produce a value.
#[derive(Debug, PartialEq, Eq, thiserror::Error)]
pub enum PoolError {
    #[error("all workers are busy and the queue is full")]
    Saturated,
    #[error("the job panicked: {0}")]
    Panicked(String),
}

impl WorkerPool {
    /// `workers` ≥ 1 concurrent jobs and room for `queue_capacity` waiting ones.
    pub fn new(workers: usize, queue_capacity: usize) -> Self {
        // Semaphores hold at most MAX_PERMITS; the configuration caps both far below.
        let workers = workers.clamp(1, Semaphore::MAX_PERMITS / 2);
        let queue_capacity = queue_capacity.min(Semaphore::MAX_PERMITS / 2);
        Self {
            admission: Arc::new(Semaphore::new(workers + queue_capacity)),
            running: Arc::new(Semaphore::new(workers)),
            workers,
            queue_capacity,
            refused: Arc::new(AtomicU64::new(0)),
            ledger: Arc::new(WorkLedger::default()),
            job_lane: JobLane::new(workers.saturating_sub(1)),
        }
    }

    /// Runs `job` on a worker thread, or refuses it when the pool and its queue are full.
    pub async fn run<T, F>(&self, job: F) -> Result<T, PoolError>
    where
        T: Send + 'static,
        F: FnOnce() -> T + Send + 'static,
    {
        let admission = self.try_admit()?;
        admission
            .run(job)
            .await
            .map_err(|JobPanicked(message)| PoolError::Panicked(message))
    }

    /// Whether a job could be admitted now: a request checks it before reading its body, so that
    /// shedding stays cheap under overload, and takes its place only once the body has arrived,
    /// so that slow uploads cannot hold places.
    pub(crate) fn has_room(&self) -> bool {
        self.admission.available_permits() > 0
    }

    /// Takes a place among the running and waiting jobs, or refuses at once.
    pub(crate) fn try_admit(&self) -> Result<Admission, PoolError> {
        match self.admission.clone().try_acquire_owned() {
            Ok(permit) => Ok(Admission {
                permit,
                running: self.running.clone(),
                lane: None,
            }),
            Err(_) => {
                self.refused.fetch_add(1, Ordering::Relaxed);
                Err(PoolError::Saturated)
            }
        }
    }

    /// A job's place: first one of the job lane, in its owner's turn, then one among the running
    /// and waiting work, waited for when there is none (a job's request waits where a
    /// synchronous one is refused). The semaphore is fair: waiters are served in turn, and
    /// requests refused meanwhile do not jump the line.
    pub(crate) async fn admit_job(&self, owner: JobOwner) -> Admission {
        let lane = self.job_lane.acquire(owner).await;
        let permit = self
            .admission
            .clone()
            .acquire_owned()
            .await
            .expect("the semaphore is never closed");
        Admission {
            permit,
            running: self.running.clone(),
            lane: Some(lane),
        }
    }

    pub fn ledger(&self) -> &Arc<WorkLedger> {
        &self.ledger
    }

    pub fn workers(&self) -> usize {
        self.workers
    }

    pub fn queue_capacity(&self) -> usize {
        self.queue_capacity
    }

    /// Jobs running now.
    pub fn running_jobs(&self) -> usize {
        self.workers - self.running.available_permits()
    }

    /// Jobs admitted but not yet running.
    pub fn queue_depth(&self) -> usize {
        let admitted = self.workers + self.queue_capacity - self.admission.available_permits();
        admitted.saturating_sub(self.running_jobs())
    }

    /// Jobs refused since the pool was made.
    pub fn refused(&self) -> u64 {
        self.refused.load(Ordering::Relaxed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::mpsc;
    use std::time::Duration;

    #[tokio::test]
    async fn runs_jobs_and_returns_their_values() {
        let pool = WorkerPool::new(2, 2);
        assert_eq!(pool.run(|| 6 * 7).await, Ok(42));
    }

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn refuses_jobs_beyond_workers_plus_queue() {
        let pool = WorkerPool::new(1, 1);
        let (release, wait) = mpsc::channel::<()>();
        let wait = Arc::new(std::sync::Mutex::new(wait));
        let blocker = {
            let pool = pool.clone();
            let wait = wait.clone();
            tokio::spawn(
                async move { pool.run(move || wait.lock().unwrap().recv().unwrap()).await },
            )
        };
        // Let the first job start, then queue a second.
        while pool.running.available_permits() > 0 {
            tokio::time::sleep(Duration::from_millis(1)).await;
        }
        let queued = {
            let pool = pool.clone();
            tokio::spawn(async move { pool.run(|| 1).await })
        };
        while pool.queue_depth() == 0 {
            tokio::time::sleep(Duration::from_millis(1)).await;
        }
        assert_eq!(pool.run(|| 2).await, Err(PoolError::Saturated));
        assert_eq!(pool.refused(), 1);
        release.send(()).unwrap();
        assert_eq!(blocker.await.unwrap(), Ok(()));
        assert_eq!(queued.await.unwrap(), Ok(1));
        assert_eq!(pool.queue_depth(), 0);
    }

    // Owner 1 queues three jobs before owner 2 queues one: owner 2's job gets the second place
    // that frees, not the fourth (round robin over owners).
    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn the_job_lane_serves_owners_in_turn() {
        let lane = JobLane::new(1);
        let first = lane.acquire(Some(1)).await;
        let order = Arc::new(Mutex::new(Vec::new()));
        let mut waiting = Vec::new();
        for (owner, label) in [
            (Some(1), "1b"),
            (Some(1), "1c"),
            (Some(1), "1d"),
            (Some(2), "2a"),
        ] {
            let (shared_lane, order) = (lane.clone(), order.clone());
            waiting.push(tokio::spawn(async move {
                let place = shared_lane.acquire(owner).await;
                order.lock().unwrap().push(label);
                tokio::time::sleep(Duration::from_millis(5)).await;
                drop(place);
            }));
            // Queued in this order.
            while lock(&lane.queue)
                .waiting
                .values()
                .map(VecDeque::len)
                .sum::<usize>()
                < waiting.len()
            {
                tokio::time::sleep(Duration::from_millis(1)).await;
            }
        }
        drop(first);
        for task in waiting {
            task.await.unwrap();
        }
        assert_eq!(*order.lock().unwrap(), ["2a", "1b", "1c", "1d"]);
        assert_eq!(lock(&lane.queue).taken, 0);
    }

    // A job that stops waiting gives its turn up, and the place goes to the next.
    #[tokio::test]
    async fn a_job_that_stops_waiting_gives_its_turn_up() {
        let lane = JobLane::new(1);
        let first = lane.acquire(None).await;
        let gone = {
            let lane = lane.clone();
            tokio::spawn(async move { lane.acquire(Some(7)).await })
        };
        while lock(&lane.queue).waiting.is_empty() {
            tokio::time::sleep(Duration::from_millis(1)).await;
        }
        gone.abort();
        let _ = gone.await;
        drop(first);
        let next = tokio::time::timeout(Duration::from_secs(5), lane.acquire(Some(8))).await;
        assert!(next.is_ok(), "the place was lost");
    }

    #[test]
    fn jobs_leave_a_worker_for_synchronous_requests() {
        assert_eq!(WorkerPool::new(1, 4).job_lane.places, 1);
        assert_eq!(WorkerPool::new(2, 4).job_lane.places, 1);
        assert_eq!(WorkerPool::new(8, 4).job_lane.places, 7);
    }

    #[tokio::test]
    async fn a_panicking_job_is_an_error_not_a_crash() {
        let pool = WorkerPool::new(1, 0);
        let result: Result<(), _> = pool.run(|| panic!("boom")).await;
        assert_eq!(result, Err(PoolError::Panicked("boom".into())));
        assert_eq!(pool.run(|| 3).await, Ok(3));
    }
}
