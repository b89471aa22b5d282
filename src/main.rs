use std::process::ExitCode;

use clap::Parser;
use tvi_service::configuration::{Cli, Command};
use tvi_service::startup::{Application, shutdown_signal};
use tvi_service::{cli, telemetry};

fn main() -> ExitCode {
    let args = Cli::parse();
    match args.command {
        Some(Command::Compute { file }) => cli::run_compute(file.as_deref()),
        Some(Command::Openapi) => cli::run_openapi(),
        Some(Command::Serve) | None => serve(args.serve),
    }
}

#[tokio::main]
async fn serve(settings: tvi_service::configuration::ServeSettings) -> ExitCode {
    telemetry::init();
    let application = match Application::build(&settings).await {
        Ok(application) => application,
        Err(error) => {
            tracing::error!(%error, listen = %settings.listen, "cannot bind");
            return ExitCode::FAILURE;
        }
    };
    tracing::info!(address = %application.local_addr().map_or_else(|e| e.to_string(), |a| a.to_string()),
        workers = settings.worker_count(), queue_capacity = settings.queue_capacity, "serving");
    match application.run_until(shutdown_signal()).await {
        Ok(()) => {
            tracing::info!("stopped");
            ExitCode::SUCCESS
        }
        Err(error) => {
            tracing::error!(%error, "server failed");
            ExitCode::FAILURE
        }
    }
}
