//! `replica-ssg eval` (in progress: arguments and implementation land with its issue).

use std::path::PathBuf;

/// Arguments of `replica-ssg eval`.
#[derive(Debug, clap::Args)]
pub struct EvalArgs {
    /// Dataset root.
    #[arg(long, default_value = "out")]
    pub dataset: PathBuf,
}

/// Runs the command.
///
/// # Errors
/// Always, until the command is implemented.
pub fn run(_args: &EvalArgs) -> anyhow::Result<()> {
    anyhow::bail!("replica-ssg eval is not implemented yet")
}
