//! `replica-ssg validate` (in progress: arguments and implementation land with its issue).

use std::path::PathBuf;

/// Arguments of `replica-ssg validate`.
#[derive(Debug, clap::Args)]
pub struct ValidateArgs {
    /// Dataset root.
    #[arg(long, default_value = "out")]
    pub dataset: PathBuf,
}

/// Runs the command.
///
/// # Errors
/// Always, until the command is implemented.
pub fn run(_args: &ValidateArgs) -> anyhow::Result<std::process::ExitCode> {
    anyhow::bail!("replica-ssg validate is not implemented yet")
}
