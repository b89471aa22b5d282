//! A bounded pool for the CPU work of requests: at most `workers` jobs run at once on blocking
//! threads, at most `queue_capacity` more wait; beyond that a job is refused at once, so that
//! overload is answered with 503 rather than queued without bound.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use tokio::sync::{OwnedSemaphorePermit, Semaphore};

use crate::work_ledger::WorkLedger;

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
}

/// A place in the pool, held from admission until the job has run.
#[derive(Debug)]
pub struct Admission {
    permit: OwnedSemaphorePermit,
    running: Arc<Semaphore>,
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
        let admitted = self.permit;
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
pub fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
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
    pub fn has_room(&self) -> bool {
        self.admission.available_permits() > 0
    }

    /// Takes a place among the running and waiting jobs, or refuses at once.
    pub fn try_admit(&self) -> Result<Admission, PoolError> {
        match self.admission.clone().try_acquire_owned() {
            Ok(permit) => Ok(Admission {
                permit,
                running: self.running.clone(),
            }),
            Err(_) => {
                self.refused.fetch_add(1, Ordering::Relaxed);
                Err(PoolError::Saturated)
            }
        }
    }

    /// Takes a place among the running and waiting jobs, waiting for one when there is none (a
    /// job's request waits where a synchronous one is refused). The semaphore is fair: waiters
    /// are served in turn, and requests refused meanwhile do not jump the line.
    pub async fn admit(&self) -> Admission {
        let permit = self
            .admission
            .clone()
            .acquire_owned()
            .await
            .expect("the semaphore is never closed");
        Admission {
            permit,
            running: self.running.clone(),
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

    #[tokio::test]
    async fn a_panicking_job_is_an_error_not_a_crash() {
        let pool = WorkerPool::new(1, 0);
        let result: Result<(), _> = pool.run(|| panic!("boom")).await;
        assert_eq!(result, Err(PoolError::Panicked("boom".into())));
        assert_eq!(pool.run(|| 3).await, Ok(3));
    }
}
