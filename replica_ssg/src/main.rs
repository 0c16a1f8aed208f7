//! `replica-ssg`: builds, validates and evaluates ReplicaSSG datasets.

use std::process::ExitCode;

use clap::Parser as _;

fn main() -> ExitCode {
    let cli = replica_ssg::cli::Cli::parse();
    replica_ssg::init_logging();
    match replica_ssg::run(cli) {
        Ok(code) => code,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::FAILURE
        }
    }
}
