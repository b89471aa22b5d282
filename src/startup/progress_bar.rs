//! The progress of a model command on the terminal: a bar on standard error of the model
//! frequencies computed, drawn only when standard error is a terminal (a pipe, a log or a CI
//! job gets nothing, so that output stays clean for tools).

use std::io::IsTerminal;
use std::sync::Arc;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::domain::progress::{self, WorkProgress};

/// How often the bar is redrawn.
const REDRAW_EVERY: Duration = Duration::from_millis(100);

/// Runs `work` with its model computations counted, drawing their progress on standard error
/// while it runs when that is a terminal; just runs it otherwise.
pub(crate) fn with_progress_bar<T: Send>(work: impl FnOnce() -> T + Send) -> T {
    if !std::io::stderr().is_terminal() {
        return work();
    }
    let progress = Arc::new(WorkProgress::default());
    let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} {msg} [{elapsed_precise}] {wide_bar} {pos}/{len} frequencies",
        )
        .expect("the template is valid"),
    );
    bar.set_message("model");
    let result = std::thread::scope(|scope| {
        let counted = progress.clone();
        let worker = scope.spawn(move || progress::reporting_to(Some(counted), work));
        while !worker.is_finished() {
            let now = progress.snapshot();
            // No length before a plan: indicatif draws 0 of 0 as a full bar.
            if now.planned_frequencies > 0 {
                bar.set_length(now.planned_frequencies);
            }
            bar.set_position(now.done_frequencies);
            bar.tick();
            std::thread::sleep(REDRAW_EVERY);
        }
        worker.join()
    });
    bar.finish_and_clear();
    match result {
        Ok(value) => value,
        Err(panic) => std::panic::resume_unwind(panic),
    }
}
