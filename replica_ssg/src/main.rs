//! `replica-ssg`: builds, validates and evaluates ReplicaSSG datasets.

use std::process::ExitCode;

use clap::Parser as _;

fn main() -> ExitCode {
    exit_quietly_on_broken_pipe();
    let cli = replica_ssg::cli::Cli::parse();
    replica_ssg::init_logging();
    match replica_ssg::run(cli) {
        Ok(code) => code,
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

/// `replica-ssg eval ... | head` closes stdout early; `print!` then panics. Exit like a Unix tool
/// killed by SIGPIPE (status 141) instead of printing a panic message.
fn exit_quietly_on_broken_pipe() {
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let message = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        if message.contains("failed printing to stdout") && message.contains("Broken pipe") {
            std::process::exit(141);
        }
        default_hook(info);
    }));
}
