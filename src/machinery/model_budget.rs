//! What the model work of one request may use (threads, the request's deadline) and its
//! admission against the work admitted before it ([`crate::machinery::work_ledger`]): a request
//! that would run into its timeout after burning its CPU is refused before any work.

use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::machinery::work_ledger::{Lane, WorkClaim, WorkLedger};

/// What the track–ground computation of one request may use.
#[derive(Clone, Debug)]
pub struct ModelBudget {
    pub threads: usize,
    /// The request timeout, counted from `started`.
    pub time_limit: Option<Duration>,
    /// When the request arrived: reading its body and waiting for a worker count against its
    /// timeout like its computation.
    pub started: Instant,
    /// The model work admitted before this request, and the machine's pace; none: nothing is
    /// accounted (no time limit).
    pub ledger: Option<Arc<WorkLedger>>,
    /// The request runs as a job: `time_limit` is the job time limit.
    pub job: bool,
}

/// Why a computation is not started.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum BudgetRefusal {
    /// It would outlast the request timeout even on an idle machine (a 422: ask for less).
    TooLong(String),
    /// Behind the model work admitted before it, it would end after its deadline (a 503: retry).
    Busy {
        detail: String,
        retry_after_seconds: u64,
    },
}

impl ModelBudget {
    /// A request arriving now with `threads` and the request timeout, accounted in `ledger`.
    pub fn new(threads: usize, time_limit: Option<Duration>, ledger: Arc<WorkLedger>) -> Self {
        Self {
            threads,
            time_limit,
            started: Instant::now(),
            ledger: Some(ledger),
            job: false,
        }
    }

    /// All the machine's cores, no time limit (the `compute` command, benches).
    pub fn unlimited() -> Self {
        Self {
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
            time_limit: None,
            started: Instant::now(),
            ledger: None,
            job: false,
        }
    }

    /// This budget for the stages of a request whose whole work was admitted already: the same
    /// deadline, and nothing more to account or refuse.
    pub fn admitted(&self) -> Self {
        Self {
            ledger: None,
            ..self.clone()
        }
    }

    /// When the request's time is up: one timeout bounds all its stages together.
    pub fn deadline(&self) -> Option<Instant> {
        self.time_limit.map(|limit| self.started + limit)
    }

    /// Admits a computation estimated at `single_thread_seconds` (on an idle machine), or says
    /// why not: longer than the request timeout even on an idle machine (422: a property of the
    /// request), or ending after the deadline behind the work admitted before it at the pace the
    /// machine has shown (503: a property of the moment). The claim counts the work as admitted
    /// until it is dropped.
    pub(crate) fn admit(&self, single_thread_seconds: f64) -> Result<WorkClaim, BudgetRefusal> {
        let (Some(limit), Some(ledger)) = (self.time_limit, &self.ledger) else {
            return Ok(WorkClaim::unaccounted());
        };
        // Nothing to compute (every result cached): nothing to wait for, nothing to refuse.
        if single_thread_seconds <= 0.0 || single_thread_seconds.is_nan() {
            return Ok(WorkClaim::unaccounted());
        }
        let lane = if self.job {
            Lane::Job
        } else {
            Lane::Synchronous
        };
        let threads = self.threads.max(1);
        let limit_s = limit.as_secs_f64();
        let idle_s = single_thread_seconds / threads as f64;
        if idle_s > limit_s {
            let (limit_name, as_job) = if self.job {
                ("the job time limit", "")
            } else {
                (
                    "the request timeout",
                    ", or send it as a job (`Prefer: respond-async`), whose time limit is longer",
                )
            };
            return Err(BudgetRefusal::TooLong(format!(
                "this site would take about {idle_s:.0} s on {threads} worker thread(s), more \
                 than the {limit_s:.0} s of {limit_name}; ask for fewer bands, frequencies per \
                 band or distances, nearer receivers, a stiffer or more damped ground, or a \
                 smaller wave-speed contrast{as_job}"
            )));
        }
        let left_s = limit.saturating_sub(self.started.elapsed()).as_secs_f64();
        let forecast = ledger.forecast(single_thread_seconds, threads, lane);
        if forecast.own_s + forecast.ahead_s > left_s {
            return Err(BudgetRefusal::Busy {
                detail: format!(
                    "behind the model work admitted before it (about {:.0} s), this request \
                     (about {:.0} s at the pace the machine has shown, {:.2}× the estimates on \
                     {threads} worker thread(s)) would end after the {left_s:.0} s left of its \
                     request timeout; retry after Retry-After seconds",
                    forecast.ahead_s,
                    forecast.own_s,
                    ledger.pace()
                ),
                retry_after_seconds: forecast.ahead_s.ceil().clamp(1.0, 3600.0) as u64,
            });
        }
        Ok(ledger.claim(single_thread_seconds, forecast, lane))
    }

    /// Why a time-history analysis estimated at `single_thread_seconds` does not fit, if it does
    /// not: an analysis runs on one thread, whatever the budget's threads, and must end within
    /// what is left of the request timeout.
    pub(crate) fn analysis_refusal(&self, single_thread_seconds: f64) -> Option<String> {
        let left = self
            .time_limit?
            .saturating_sub(self.started.elapsed())
            .as_secs_f64();
        (single_thread_seconds > left).then(|| {
            format!(
                "analysing this record would take about {single_thread_seconds:.1} s on one worker \
                 thread, more than the {left:.1} s left of the request timeout; send a shorter \
                 record, one at a lower sampling rate, or a window other than passage (which \
                 filters the record twice)"
            )
        })
    }
}
