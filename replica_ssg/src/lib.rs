//! The `replica-ssg` command-line tool as a library: every subcommand is a function that the
//! thin binary (and the integration tests) call.
#![warn(missing_docs)]

use std::process::ExitCode;

pub mod cli;
pub mod commands;
pub mod config;
pub mod plot;
pub mod slam;

/// Runs one parsed command line. Returns the process exit code (1 when `validate` finds errors).
///
/// # Errors
/// An argument that does not validate, or any failure of the command, with context naming the
/// file or scene involved.
pub fn run(cli: cli::Cli) -> anyhow::Result<ExitCode> {
    cli.command.run()
}

/// Whether `err` comes from writing to a closed pipe (`replica-ssg eval ... | head`): an
/// `io::Error` of kind `BrokenPipe` anywhere in its chain.
#[must_use]
pub fn is_broken_pipe(err: &anyhow::Error) -> bool {
    err.chain().any(|cause| {
        cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// Sets up `tracing` output on stderr, filtered by `RUST_LOG` (default `info`).
pub fn init_logging() {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .without_time()
        .try_init();
}
