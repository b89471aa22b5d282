//! The model work a service has admitted and not yet finished, in estimated single-thread
//! seconds, and how fast the machine has been getting through such work.
//!
//! A model request is admitted only when the work ahead of it and its own, at the pace the
//! machine has shown, end before its deadline: a request that would run into the timeout after
//! burning its CPU is refused at once instead (503 with the wait, or 422 when it could not fit
//! even on an idle machine). The pace is learnt from finished computations: estimates are
//! calibrated on an idle machine, and a busy or slower one delivers less.
//!
//! Jobs' work is accounted apart ([`Lane::Job`]): jobs run on their own share of the workers
//! ([`crate::machinery::worker_pool`]), so a synchronous request waits in the queue only for the
//! synchronous work admitted before it, whatever the jobs hold; but a model computation spreads
//! over every core, so while jobs compute, a synchronous request's own work and the work ahead
//! of it go at a share of the machine: one part in 1 + (jobs computing). A job waits for both
//! accounts.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// Estimated seconds are held in microseconds.
const MICROS: f64 = 1e6;

/// The pace is a factor on the estimates, kept within these bounds, stored ×1000.
const PACE_RANGE: (f64, f64) = (0.5, 8.0);

/// Weight of the newest observation in the pace's running (geometric) mean.
const PACE_WEIGHT: f64 = 0.3;

/// Computations predicted to take less than this say little about the pace (start-up costs
/// and timer resolution dominate), s.
const PACE_MIN_PREDICTED_S: f64 = 0.5;

/// Whose work a claim is: a synchronous request's or a job's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lane {
    Synchronous,
    Job,
}

#[derive(Debug)]
pub struct WorkLedger {
    /// Synchronous requests' work.
    committed_micros: AtomicU64,
    /// Jobs' work.
    job_micros: AtomicU64,
    /// Job claims alive: jobs computing (or admitted to), each taking its share of the cores.
    job_claims: AtomicU64,
    pace_milli: AtomicU64,
    /// Claims made so far: a computation overlapped by a later one ran slower than forecast
    /// for a reason the pace should not learn.
    claims: AtomicU64,
}

impl Default for WorkLedger {
    fn default() -> Self {
        Self {
            committed_micros: AtomicU64::new(0),
            job_micros: AtomicU64::new(0),
            job_claims: AtomicU64::new(0),
            pace_milli: AtomicU64::new(1000),
            claims: AtomicU64::new(0),
        }
    }
}

/// What admitting a computation estimated at some single-thread seconds means now.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Forecast {
    /// Its own wall-clock seconds at the machine's pace on the threads it has.
    pub own_s: f64,
    /// Wall-clock seconds of the work admitted before it, shared over the same threads.
    pub ahead_s: f64,
}

impl WorkLedger {
    /// Estimated single-thread seconds admitted and not yet finished, that work of `lane` waits
    /// behind: the synchronous work for a synchronous request, all of it for a job.
    pub fn committed_seconds(&self, lane: Lane) -> f64 {
        let synchronous = self.committed_micros.load(Ordering::Acquire);
        let micros = match lane {
            Lane::Synchronous => synchronous,
            Lane::Job => synchronous.saturating_add(self.job_micros.load(Ordering::Acquire)),
        };
        micros as f64 / MICROS
    }

    fn account(&self, lane: Lane) -> &AtomicU64 {
        match lane {
            Lane::Synchronous => &self.committed_micros,
            Lane::Job => &self.job_micros,
        }
    }

    /// The factor the machine's actual wall-clock time has been over the estimates.
    pub fn pace(&self) -> f64 {
        self.pace_milli.load(Ordering::Relaxed) as f64 / 1000.0
    }

    /// The forecast for `single_thread_s` of work of `lane` on `threads` threads, behind what
    /// it waits for.
    pub fn forecast(&self, single_thread_s: f64, threads: usize, lane: Lane) -> Forecast {
        let share = match lane {
            Lane::Synchronous => 1.0 + self.job_claims.load(Ordering::Acquire) as f64,
            Lane::Job => 1.0,
        };
        let per_thread = share * self.pace() / threads.max(1) as f64;
        Forecast {
            own_s: single_thread_s * per_thread,
            ahead_s: self.committed_seconds(lane) * per_thread,
        }
    }

    /// Records `single_thread_s` of admitted work of `lane` until the claim is dropped.
    pub fn claim(
        self: &Arc<Self>,
        single_thread_s: f64,
        forecast: Forecast,
        lane: Lane,
    ) -> WorkClaim {
        let micros = (single_thread_s.max(0.0) * MICROS).min(u64::MAX as f64 / 4.0) as u64;
        self.account(lane).fetch_add(micros, Ordering::AcqRel);
        if lane == Lane::Job {
            self.job_claims.fetch_add(1, Ordering::AcqRel);
        }
        let claim_number = self.claims.fetch_add(1, Ordering::AcqRel) + 1;
        WorkClaim {
            ledger: Some(self.clone()),
            lane,
            micros,
            claim_number,
            predicted_s: forecast.own_s + forecast.ahead_s,
            admitted: Instant::now(),
        }
    }

    /// Folds one finished computation into the pace: it took `actual_s` where `predicted_s`
    /// was forecast at the pace then (the warm-up at start-up teaches it before any request).
    pub(crate) fn observe(&self, predicted_s: f64, actual_s: f64) {
        if predicted_s < PACE_MIN_PREDICTED_S {
            return;
        }
        let ratio = (actual_s / predicted_s).clamp(0.25, 4.0);
        let old = self.pace();
        let new = (old.ln() * (1.0 - PACE_WEIGHT) + (old * ratio).ln() * PACE_WEIGHT)
            .exp()
            .clamp(PACE_RANGE.0, PACE_RANGE.1);
        self.pace_milli
            .store((new * 1000.0).round() as u64, Ordering::Relaxed);
    }
}

/// Admitted work, counted in the ledger until dropped.
#[derive(Debug)]
pub struct WorkClaim {
    ledger: Option<Arc<WorkLedger>>,
    lane: Lane,
    micros: u64,
    claim_number: u64,
    predicted_s: f64,
    admitted: Instant,
}

impl WorkClaim {
    /// A claim on no ledger (no time limit: the `compute` command, benches).
    pub(crate) fn unaccounted() -> Self {
        Self {
            ledger: None,
            lane: Lane::Synchronous,
            micros: 0,
            claim_number: 0,
            predicted_s: 0.0,
            admitted: Instant::now(),
        }
    }

    /// The computation ran to its end (not cached, not cut short): its time teaches the pace,
    /// unless a later claim shared the machine with it, or (for a synchronous one) jobs compute
    /// beside it.
    pub fn completed(self) {
        if let Some(ledger) = &self.ledger
            && ledger.claims.load(Ordering::Acquire) == self.claim_number
            && (self.lane == Lane::Job || ledger.job_claims.load(Ordering::Acquire) == 0)
        {
            ledger.observe(self.predicted_s, self.admitted.elapsed().as_secs_f64());
        }
    }
}

impl Drop for WorkClaim {
    fn drop(&mut self) {
        if let Some(ledger) = &self.ledger {
            ledger
                .account(self.lane)
                .fetch_sub(self.micros, Ordering::AcqRel);
            if self.lane == Lane::Job {
                ledger.job_claims.fetch_sub(1, Ordering::AcqRel);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn claims_count_until_dropped() {
        let ledger = Arc::new(WorkLedger::default());
        let forecast = ledger.forecast(10.0, 2, Lane::Synchronous);
        assert_eq!(
            forecast,
            Forecast {
                own_s: 5.0,
                ahead_s: 0.0
            }
        );
        let first = ledger.claim(10.0, forecast, Lane::Synchronous);
        let second = ledger.claim(
            4.0,
            ledger.forecast(4.0, 2, Lane::Synchronous),
            Lane::Synchronous,
        );
        assert!((ledger.committed_seconds(Lane::Synchronous) - 14.0).abs() < 1e-9);
        // Work ahead is shared over the threads like the request's own.
        assert!((ledger.forecast(2.0, 2, Lane::Synchronous).ahead_s - 7.0).abs() < 1e-9);
        // The first shared the machine with a later claim: what it took teaches nothing.
        first.completed();
        assert_eq!(ledger.pace(), 1.0);
        drop(second);
        assert_eq!(ledger.committed_seconds(Lane::Synchronous), 0.0);
    }

    // A job's work is not ahead of a synchronous request (jobs run on their own share of the
    // workers), but while it computes a synchronous request gets a share of the cores; a
    // synchronous request's work is ahead of both.
    #[test]
    fn jobs_work_is_ahead_of_jobs_only_and_takes_a_share_of_the_cores() {
        let ledger = Arc::new(WorkLedger::default());
        assert_eq!(ledger.forecast(1.0, 1, Lane::Synchronous).own_s, 1.0);
        let job = ledger.claim(100.0, ledger.forecast(100.0, 1, Lane::Job), Lane::Job);
        let alongside = ledger.forecast(1.0, 1, Lane::Synchronous);
        assert_eq!(alongside.ahead_s, 0.0);
        assert_eq!(alongside.own_s, 2.0, "half the cores beside one job");
        assert_eq!(ledger.forecast(1.0, 1, Lane::Job).ahead_s, 100.0);
        let synchronous = ledger.claim(
            3.0,
            ledger.forecast(3.0, 1, Lane::Synchronous),
            Lane::Synchronous,
        );
        assert_eq!(ledger.forecast(1.0, 1, Lane::Synchronous).ahead_s, 6.0);
        assert_eq!(ledger.forecast(1.0, 1, Lane::Job).ahead_s, 103.0);
        drop(job);
        assert_eq!(ledger.forecast(1.0, 1, Lane::Synchronous).ahead_s, 3.0);
        drop(synchronous);
        assert_eq!(ledger.committed_seconds(Lane::Job), 0.0);
    }

    #[test]
    fn the_pace_follows_what_computations_took_within_its_bounds() {
        let ledger = WorkLedger::default();
        // Twice as long as forecast, again and again: the pace tends to 2, geometrically.
        for _ in 0..40 {
            let predicted = 10.0 * ledger.pace();
            ledger.observe(predicted, 20.0);
        }
        assert!((ledger.pace() - 2.0).abs() < 0.01, "{}", ledger.pace());
        // Short computations say nothing.
        ledger.observe(0.1, 10.0);
        assert!((ledger.pace() - 2.0).abs() < 0.01);
        for _ in 0..100 {
            ledger.observe(1.0, 1000.0);
        }
        assert_eq!(ledger.pace(), PACE_RANGE.1);
    }
}
