//! `replica-ssg objects` (in progress: arguments and implementation land with its issue).

use std::path::PathBuf;

/// Arguments of `replica-ssg objects`.
#[derive(Debug, clap::Args)]
pub struct ObjectsArgs {
    /// Dataset root.
    #[arg(long, default_value = "out")]
    pub dataset: PathBuf,
}

/// Runs the command.
///
/// # Errors
/// Always, until the command is implemented.
pub fn run(_args: &ObjectsArgs) -> anyhow::Result<()> {
    anyhow::bail!("replica-ssg objects is not implemented yet")
}
