//! `replica-ssg`: builds, validates and evaluates ReplicaSSG datasets.

use std::process::ExitCode;

use clap::Parser as _;

/// The exit status of a Unix tool killed by SIGPIPE (128 + 13).
const BROKEN_PIPE_EXIT: u8 = 141;

fn main() -> ExitCode {
    let cli = replica_ssg::cli::Cli::parse();
    replica_ssg::init_logging();
    match replica_ssg::run(cli) {
        Ok(code) => code,
        // `replica-ssg eval ... | head` closes stdout early: exit quietly, as `cat` would.
        Err(err) if replica_ssg::is_broken_pipe(&err) => ExitCode::from(BROKEN_PIPE_EXIT),
        Err(err) => {
            eprintln!("error: {}", error_chain(&err));
            ExitCode::FAILURE
        }
    }
}

/// The error and its causes joined by `: `, leaving out a cause whose text the message before it
/// already contains (library errors put their source in their own message).
fn error_chain(err: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in err.chain() {
        let message = cause.to_string();
        if !text.contains(&message) {
            if !text.is_empty() {
                text.push_str(": ");
            }
            text.push_str(&message);
        }
    }
    text
}
