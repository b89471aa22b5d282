use std::process::ExitCode;

use clap::Parser;
use tvi_service::startup::configuration::{Cli, Command};
use tvi_service::startup::{Application, shutdown_signal};
use tvi_service::startup::{cli, telemetry};

fn main() -> ExitCode {
    let args = Cli::parse();
    match args.command {
        Some(Command::Compute {
            file,
            limits,
            input,
            output,
            csv,
        }) => cli::run_compute(
            file.as_deref(),
            limits.without_timeouts(),
            &input,
            output,
            csv,
        ),
        Some(Command::Predict { file, output }) => cli::run_predict(file.as_deref(), output),
        Some(Command::ForceDensity { file, output }) => {
            cli::run_force_density(file.as_deref(), output)
        }
        Some(Command::Levels {
            file,
            limits,
            output,
        }) => cli::run_levels(file.as_deref(), limits.without_timeouts(), output),
        Some(Command::Openapi) => cli::run_openapi(),
        Some(Command::Healthcheck {
            listen,
            timeout_seconds,
        }) => cli::run_healthcheck(listen, std::time::Duration::from_secs_f64(timeout_seconds)),
        Some(Command::Serve(settings)) => serve(settings),
        None => serve(args.serve),
    }
}

fn serve(settings: tvi_service::startup::configuration::ServeSettings) -> ExitCode {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .expect("the async runtime starts");
    let code = runtime.block_on(run(settings));
    // A worker job whose request timed out may still be computing: do not wait for it.
    runtime.shutdown_timeout(std::time::Duration::from_millis(100));
    code
}

async fn run(settings: tvi_service::startup::configuration::ServeSettings) -> ExitCode {
    telemetry::init();
    let application = match Application::build(&settings).await {
        Ok(application) => application,
        Err(error) => {
            tracing::error!(%error, listen = %settings.listen, "cannot start");
            return ExitCode::FAILURE;
        }
    };
    // Before saying it serves: from then on a SIGTERM drains it.
    let shutdown = shutdown_signal();
    tracing::info!(address = %application.local_addr().map_or_else(|e| e.to_string(), |a| a.to_string()),
        workers = settings.worker_count(), queue_capacity = settings.queue_capacity, "serving");
    let grace = std::time::Duration::from_secs_f64(settings.shutdown_grace_seconds);
    match application.run_until_with_grace(shutdown, grace).await {
        Ok(stopped) => report_stop(&stopped, settings.shutdown_grace_seconds),
        Err(error) => {
            tracing::error!(%error, "server failed");
            ExitCode::FAILURE
        }
    }
}

/// Logs what was finished and what was not (each abandoned job by id); exit status 1 when
/// anything was left unfinished.
fn report_stop(stopped: &tvi_service::startup::Stopped, grace_seconds: f64) -> ExitCode {
    for id in &stopped.jobs.finished {
        tracing::info!(job = %id, "job finished during the shutdown");
    }
    for job in &stopped.jobs.abandoned {
        tracing::warn!(job = %job.id, operation = %job.operation, state = job.state,
            done_frequencies = job.done_frequencies, planned_frequencies = job.planned_frequencies,
            left_to_other_replicas = stopped.jobs.left_to_replicas,
            "job abandoned at shutdown");
    }
    if !stopped.requests_finished {
        tracing::warn!(
            grace_seconds,
            "stopped: drain time ran out with requests in flight"
        );
    }
    if stopped.is_clean() {
        tracing::info!(
            jobs_finished = stopped.jobs.finished.len(),
            "stopped: every request and job finished"
        );
        ExitCode::SUCCESS
    } else {
        let abandoned: Vec<&str> = stopped
            .jobs
            .abandoned
            .iter()
            .map(|j| j.id.as_str())
            .collect();
        tracing::warn!(jobs_finished = stopped.jobs.finished.len(),
            jobs_abandoned = ?abandoned, left_to_other_replicas = stopped.jobs.left_to_replicas,
            "stopped with work unfinished");
        ExitCode::FAILURE
    }
}
