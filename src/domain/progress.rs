//! How far a computation has got, and whether it is to stop early: what a job reports while it
//! runs, what a cancelled job stops on, and what a timed-out request says of the work it leaves.
//!
//! The model computations count their frequencies (the unit of work of the track–ground and
//! vehicle models, [`crate::domain::track_ground`]) into the progress of the thread that runs
//! them, set with [`reporting_to`]. It is carried by the thread rather than passed down every
//! signature so that the many stages of a request (sites, receptances, vehicles, each cached)
//! need not know of it; a stage's worker threads are given it by the stage.

use std::cell::RefCell;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// The progress of one request's computations, shared between the threads that compute and the
/// ones that watch.
#[derive(Debug, Default)]
pub struct WorkProgress {
    began: AtomicBool,
    planned_frequencies: AtomicU64,
    done_frequencies: AtomicU64,
    cancelled: AtomicBool,
    waits_for_shared: AtomicBool,
    /// Computations inside one whose whole plan was announced: their own plans are in it.
    within_announced: AtomicU64,
}

/// What a watcher sees of a [`WorkProgress`] at one moment.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ProgressSnapshot {
    /// The work has started on a worker (it is no longer waiting for one).
    pub began: bool,
    /// Model frequencies of the computations started so far: a request whose stages start one
    /// after another (a study's sites) sees this grow as each starts.
    pub planned_frequencies: u64,
    /// Model frequencies computed.
    pub done_frequencies: u64,
    /// Part of the work is a computation another request started (or the start-up's warm-up),
    /// which this one waits for: it goes on if this request gives up.
    pub waits_for_shared: bool,
}

impl WorkProgress {
    pub fn snapshot(&self) -> ProgressSnapshot {
        ProgressSnapshot {
            began: self.began.load(Ordering::Acquire),
            planned_frequencies: self.planned_frequencies.load(Ordering::Acquire),
            done_frequencies: self.done_frequencies.load(Ordering::Acquire),
            waits_for_shared: self.waits_for_shared.load(Ordering::Acquire),
        }
    }

    /// Asks the computations to stop before their next frequency.
    pub fn cancel(&self) {
        self.cancelled.store(true, Ordering::Release);
    }

    pub fn is_cancelled(&self) -> bool {
        self.cancelled.load(Ordering::Acquire)
    }

    /// A computation of `frequencies` starts (already counted inside [`Self::announced`]).
    pub fn plan(&self, frequencies: usize) {
        if self.within_announced.load(Ordering::Acquire) > 0 {
            return;
        }
        self.planned_frequencies
            .fetch_add(frequencies as u64, Ordering::AcqRel);
    }

    /// Runs `work`, a computation whose stages start one after another, with its whole plan of
    /// `frequencies` announced at its start: the stages' own plans are not counted again, so
    /// that what a watcher sees planned never grows under it and the fraction done never falls.
    pub fn announced<R>(&self, frequencies: usize, work: impl FnOnce() -> R) -> R {
        struct Leave<'a>(&'a AtomicU64);
        impl Drop for Leave<'_> {
            fn drop(&mut self) {
                self.0.fetch_sub(1, Ordering::AcqRel);
            }
        }
        self.plan(frequencies);
        self.within_announced.fetch_add(1, Ordering::AcqRel);
        let _leave = Leave(&self.within_announced);
        work()
    }

    /// One frequency is computed.
    pub fn frequency_done(&self) {
        self.done_frequencies.fetch_add(1, Ordering::AcqRel);
    }

    /// The work waits for a computation that someone else runs.
    pub fn waits_for_shared(&self) {
        self.waits_for_shared.store(true, Ordering::Release);
    }
}

thread_local! {
    static CURRENT: RefCell<Option<Arc<WorkProgress>>> = const { RefCell::new(None) };
}

/// Runs `work` on this thread with its computations counted into `progress` (none: not
/// counted), marking the work begun; the thread's previous progress is restored afterwards, also
/// when `work` panics.
pub fn reporting_to<R>(progress: Option<Arc<WorkProgress>>, work: impl FnOnce() -> R) -> R {
    struct Restore(Option<Arc<WorkProgress>>);
    impl Drop for Restore {
        fn drop(&mut self) {
            let previous = self.0.take();
            CURRENT.with(|current| *current.borrow_mut() = previous);
        }
    }
    if let Some(progress) = &progress {
        progress.began.store(true, Ordering::Release);
    }
    let _restore = Restore(CURRENT.with(|current| current.replace(progress)));
    work()
}

/// Runs `work` with its whole plan of `frequencies` announced in this thread's progress, if it
/// has one ([`WorkProgress::announced`]); just runs it otherwise.
pub fn announced<R>(frequencies: usize, work: impl FnOnce() -> R) -> R {
    match current() {
        Some(progress) if frequencies > 0 => progress.announced(frequencies, work),
        _ => work(),
    }
}

/// The progress this thread's computations count into, if any.
pub fn current() -> Option<Arc<WorkProgress>> {
    CURRENT.with(|current| current.borrow().clone())
}

/// The environment variable of the test hold: a file's path.
pub const TEST_HOLD_VARIABLE: &str = "TVI_TEST_HOLD_MODEL_WORK";

/// For tests of processes: while the file named by [`TEST_HOLD_VARIABLE`] exists, every model
/// computation waits at its start (planned, begun, holding its worker), until the file is
/// removed, its deadline passes or it is cancelled (`Err`). A test that kills, stops or times out
/// a process mid-computation removes the file when it is ready instead of betting on how long
/// the computation takes: the model keeps getting faster. In every build, so that the test
/// command runs on the run command's build (`cargo test --release`): the variable is read once,
/// and a process started without it never looks at a file. `false`: the computation is not to go
/// on.
pub fn held_for_tests(
    deadline: Option<std::time::Instant>,
    progress: Option<&WorkProgress>,
) -> bool {
    static HOLD_FILE: std::sync::OnceLock<Option<std::path::PathBuf>> = std::sync::OnceLock::new();
    let hold_file = HOLD_FILE
        .get_or_init(|| std::env::var_os(TEST_HOLD_VARIABLE).map(std::path::PathBuf::from));
    let Some(path) = hold_file else {
        return true;
    };
    while path.exists() {
        if deadline.is_some_and(|d| std::time::Instant::now() > d)
            || progress.is_some_and(WorkProgress::is_cancelled)
        {
            return false;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_progress_is_the_threads_only_while_reporting_and_is_restored_after_a_panic() {
        assert!(current().is_none());
        let progress = Arc::new(WorkProgress::default());
        reporting_to(Some(progress.clone()), || {
            let here = current().expect("set while reporting");
            here.plan(3);
            here.frequency_done();
            // Another thread does not see it unless given it.
            assert!(std::thread::spawn(|| current().is_none()).join().unwrap());
        });
        assert!(current().is_none());
        let snapshot = progress.snapshot();
        assert!(snapshot.began);
        assert_eq!(
            (snapshot.done_frequencies, snapshot.planned_frequencies),
            (1, 3)
        );
        let outcome = std::panic::catch_unwind(|| {
            reporting_to(Some(Arc::new(WorkProgress::default())), || panic!("boom"))
        });
        assert!(outcome.is_err());
        assert!(current().is_none());
    }

    #[test]
    fn an_announced_plan_is_not_counted_again_by_its_stages() {
        let progress = WorkProgress::default();
        progress.announced(10, || {
            progress.plan(4);
            progress.plan(6);
        });
        assert_eq!(progress.snapshot().planned_frequencies, 10);
        progress.plan(3);
        assert_eq!(progress.snapshot().planned_frequencies, 13);
    }

    #[test]
    fn cancelling_is_seen_by_every_holder() {
        let progress = Arc::new(WorkProgress::default());
        let held = progress.clone();
        assert!(!held.is_cancelled());
        progress.cancel();
        assert!(held.is_cancelled());
    }
}
