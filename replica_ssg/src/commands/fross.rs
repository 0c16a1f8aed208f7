//! `replica-ssg fross` (in progress: arguments and implementation land with its issue).

use std::path::PathBuf;

/// Arguments of `replica-ssg fross`.
#[derive(Debug, clap::Args)]
pub struct FrossArgs {
    /// Dataset root.
    #[arg(long, default_value = "out")]
    pub dataset: PathBuf,
}

/// Runs the command.
///
/// # Errors
/// Always, until the command is implemented.
pub fn run(_args: &FrossArgs) -> anyhow::Result<()> {
    anyhow::bail!("replica-ssg fross is not implemented yet")
}
