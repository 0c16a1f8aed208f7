//! `replica-ssg`: builds, validates and evaluates ReplicaSSG datasets.

use std::process::ExitCode;

use clap::Parser as _;

/// The exit status of a Unix tool killed by SIGPIPE (128 + 13).
const BROKEN_PIPE_EXIT: u8 = 141;

fn main() -> ExitCode {
    // First, while the process has one thread: a private XDG_RUNTIME_DIR when it is unset, so
    // that wgpu's Vulkan loader prints no spurious `error:` lines.
    let _ = renderer::environment::prepare_process_environment();
    let cli = replica_ssg::cli::Cli::parse();
    replica_ssg::init_logging();
    match replica_ssg::run(cli) {
        Ok(code) => code,
        // `replica-ssg eval ... | head` closes stdout early: exit quietly, as `cat` would.
        Err(err) if replica_ssg::is_broken_pipe(&err) => ExitCode::from(BROKEN_PIPE_EXIT),
        Err(err) => {
            eprintln!("error: {}", schema::error::display_chain(err.as_ref()));
            ExitCode::FAILURE
        }
    }
}
