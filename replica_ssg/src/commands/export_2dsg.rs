//! `replica-ssg export_2dsg` (in progress: arguments and implementation land with its issue).

use std::path::PathBuf;

/// Arguments of `replica-ssg export_2dsg`.
#[derive(Debug, clap::Args)]
pub struct Export2dsgArgs {
    /// Dataset root.
    #[arg(long, default_value = "out")]
    pub dataset: PathBuf,
}

/// Runs the command.
///
/// # Errors
/// Always, until the command is implemented.
pub fn run(_args: &Export2dsgArgs) -> anyhow::Result<()> {
    anyhow::bail!("replica-ssg export_2dsg is not implemented yet")
}
