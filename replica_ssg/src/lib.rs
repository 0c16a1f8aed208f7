//! The `replica-ssg` command-line tool as a library: every subcommand is a function that the
//! thin binary (and the integration tests) call.
#![warn(missing_docs)]

use std::process::ExitCode;

pub mod cli;
pub mod commands;
pub mod config;
pub mod plot;
pub mod slam;

/// The exit status of a Unix tool killed by SIGPIPE (128 + 13).
pub const BROKEN_PIPE_EXIT: u8 = 141;

/// The whole `replica-ssg` program: parses the process's command line, runs it and turns the
/// outcome into the exit status (the error chain on stderr; a closed stdout exits quietly with
/// [`BROKEN_PIPE_EXIT`]). The `replica-ssg` binary is this function, and so is the copy that the
/// workspace end-to-end tests run (`tests/src/bin/replica_ssg_e2e.rs`).
#[must_use]
pub fn main() -> ExitCode {
    use clap::Parser as _;
    // First, while the process has one thread: a private XDG_RUNTIME_DIR when it is unset, so
    // that wgpu's Vulkan loader prints no spurious `error:` lines.
    let _ = renderer::environment::prepare_process_environment();
    let cli = cli::Cli::parse();
    init_logging();
    match run(cli) {
        Ok(code) => code,
        // `replica-ssg eval ... | head` closes stdout early: exit quietly, as `cat` would.
        Err(err) if is_broken_pipe(&err) => ExitCode::from(BROKEN_PIPE_EXIT),
        Err(err) => {
            eprintln!("error: {}", schema::error::display_chain(err.as_ref()));
            ExitCode::FAILURE
        }
    }
}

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
