//! Command line and environment: one flag and one variable for each setting. The commands are
//! here; the server's settings in `serve.rs`, the limits on a request's size in `limits.rs`,
//! browsers' cross-origin access in `cors.rs` and the value parsers of numbers in `parsers.rs`.

use std::net::SocketAddr;
use std::path::PathBuf;

use clap::{Parser, Subcommand};

mod cors;
mod limits;
mod parsers;
mod serve;

pub use limits::{BatchLimits, ComputeLimits, LevelsLimits};
pub use serve::{
    DEFAULT_CACHE_TTL_HOURS, DEFAULT_MAX_BODY_BYTES, DEFAULT_UPLOAD_BUFFER_MIB, ServeSettings,
};

use parsers::parse_positive_seconds;

#[derive(Debug, Parser)]
#[command(
    name = "tvi-service",
    version,
    about = "Track-independent vehicle indicator (TVI) service for railway ground-borne vibration and noise",
    // The server's flags belong to serving (`tvi-service [FLAGS]` or `tvi-service serve [FLAGS]`);
    // each other command takes only its own.
    args_conflicts_with_subcommands = true
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    #[command(flatten)]
    pub serve: ServeSettings,
}

/// How a command prints its JSON answer.
#[derive(Clone, Copy, Debug, Default, clap::Args)]
pub struct OutputArgs {
    /// Pretty-print the JSON (the default when standard output is a terminal).
    #[arg(long)]
    pub pretty: bool,
}

// Parsed once per process: the serve settings' size beside the other commands does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Serve the HTTP API (the default; the same flags are accepted without the command name).
    Serve(ServeSettings),
    /// Compute one POST /tvi request body from FILE (or standard input) and print the response.
    Compute {
        /// Request body file, JSON or CSV (`*.csv`); standard input when absent or `-`.
        file: Option<PathBuf>,
        #[command(flatten)]
        limits: ComputeLimits,
        #[command(flatten)]
        input: ComputeInput,
        #[command(flatten)]
        output: OutputArgs,
        /// Print the ranking as CSV (one row per vehicle), as `Accept: text/csv` answers.
        #[arg(long, conflicts_with = "pretty")]
        csv: bool,
    },
    /// Compute one POST /transfer-mobility/predict request body from FILE (or standard input)
    /// with the track–ground model and print the response.
    Predict {
        /// Request body file; standard input when absent or `-`.
        file: Option<PathBuf>,
        #[command(flatten)]
        output: OutputArgs,
    },
    /// Compute one POST /force-density/predict request body from FILE (or standard input) with
    /// the vehicle–track interaction model and print the response.
    ForceDensity {
        /// Request body file; standard input when absent or `-`.
        file: Option<PathBuf>,
        #[command(flatten)]
        output: OutputArgs,
    },
    /// Compute one POST /levels request body from FILE (or standard input): vibration and noise
    /// in buildings at the given situations, and print the response.
    Levels {
        /// Request body file; standard input when absent or `-`.
        file: Option<PathBuf>,
        #[command(flatten)]
        limits: LevelsLimits,
        #[command(flatten)]
        output: OutputArgs,
    },
    /// Print the OpenAPI document (as committed in openapi/openapi.json).
    Openapi,
    /// Ask a running service whether it is ready (`GET /readyz`): exit status 0 when it answers
    /// 200 within the timeout, 1 otherwise. For container health checks (the image has no curl).
    Healthcheck {
        /// Address of the service; an unspecified address (0.0.0.0) is asked on loopback.
        #[arg(long, env = "TVI_LISTEN", default_value = "127.0.0.1:8080")]
        listen: SocketAddr,
        /// Seconds to wait for the answer.
        #[arg(long, default_value_t = 2.0, value_parser = parse_positive_seconds)]
        timeout_seconds: f64,
    },
}

/// What the `compute` command reads besides its file.
#[derive(Clone, Debug, Default, clap::Args)]
pub struct ComputeInput {
    /// Read the body as CSV (`text/csv`), as a file named `*.csv` is read; for CSV on standard
    /// input.
    #[arg(long)]
    pub csv_body: bool,
    /// The options of POST /tvi's query string, e.g. `profile=nominal@1&outside_bands=ignore`
    /// (those of a CSV body, and `detail`).
    #[arg(long)]
    pub query: Option<String>,
}

/// An error of a setting's value (an origin, a key file).
fn invalid(message: String) -> std::io::Error {
    std::io::Error::new(std::io::ErrorKind::InvalidInput, message)
}

#[cfg(test)]
mod tests {
    use clap::Parser as _;

    use super::*;

    #[test]
    fn each_flag_s_value_goes_through_its_parser() {
        // The parsers are the flags' own: a value out of a flag's range is refused by the
        // command line with the parser's message, one within it is taken.
        let cli = Cli::try_parse_from(["tvi-service", "serve", "--workers", "3"]).expect("valid");
        let Some(Command::Serve(settings)) = cli.command else {
            panic!("not serve")
        };
        assert_eq!(settings.workers, Some(3));
        let refused = |args: &[&str]| {
            let error = Cli::try_parse_from(args).expect_err("refused");
            assert_eq!(error.kind(), clap::error::ErrorKind::ValueValidation);
            error.to_string()
        };
        let message = refused(&["tvi-service", "--workers", "0"]);
        assert!(
            message.contains("0 is not a whole number from 1 to 4096"),
            "{message}"
        );
        let message = refused(&["tvi-service", "healthcheck", "--timeout-seconds=-1"]);
        assert!(
            message.contains("-1 is not a number of seconds in (0, 86400]"),
            "{message}"
        );
        let message = refused(&["tvi-service", "levels", "--max-level-distances", "1001"]);
        assert!(
            message.contains("1001 is not a whole number from 1 to 1000"),
            "{message}"
        );
    }
}
