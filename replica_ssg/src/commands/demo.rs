//! `replica-ssg demo` (in progress: arguments and implementation land with its issue).

use std::path::PathBuf;

/// Arguments of `replica-ssg demo`.
#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// Dataset root.
    #[arg(long, default_value = "out")]
    pub dataset: PathBuf,
}

/// Runs the command.
///
/// # Errors
/// Always, until the command is implemented.
pub fn run(_args: &DemoArgs) -> anyhow::Result<()> {
    anyhow::bail!("replica-ssg demo is not implemented yet")
}
