//! The `replica-ssg` command-line tool as a library: every subcommand is a function that the
//! thin binary (and the integration tests) call.
#![warn(missing_docs)]

use std::process::ExitCode;

pub mod cli;
pub mod commands;
pub mod plot;

/// Runs one parsed command line. Returns the process exit code (1 when `validate` finds errors).
///
/// # Errors
/// Any failure of the command, with context naming the file or scene involved.
pub fn run(cli: cli::Cli) -> anyhow::Result<ExitCode> {
    use cli::Command;
    match cli.command {
        Command::Validate(args) => commands::validate::run(&args),
        Command::Synth(args) => commands::synth::run(&args).map(|()| ExitCode::SUCCESS),
        Command::Render(args) => commands::render::run(&args).map(|()| ExitCode::SUCCESS),
        Command::Objects(args) => commands::objects::run(&args).map(|()| ExitCode::SUCCESS),
        Command::InstanceCloud(args) => {
            commands::instance_cloud::run(&args).map(|()| ExitCode::SUCCESS)
        }
        Command::Export2dsg(args) => commands::export_2dsg::run(&args).map(|()| ExitCode::SUCCESS),
        Command::Fross(args) => commands::fross::run(&args).map(|()| ExitCode::SUCCESS),
        Command::Eval(args) => commands::eval::run(&args).map(|()| ExitCode::SUCCESS),
        Command::Demo(args) => commands::demo::run(&args).map(|()| ExitCode::SUCCESS),
    }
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
