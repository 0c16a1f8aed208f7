//! `replica-ssg render` (in progress: arguments and implementation land with its issue).

use std::path::PathBuf;

/// Arguments of `replica-ssg render`.
#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// Dataset root.
    #[arg(long, default_value = "out")]
    pub dataset: PathBuf,
}

/// Runs the command.
///
/// # Errors
/// Always, until the command is implemented.
pub fn run(_args: &RenderArgs) -> anyhow::Result<()> {
    anyhow::bail!("replica-ssg render is not implemented yet")
}
