//! `replica-ssg instance_cloud` (in progress: arguments and implementation land with its issue).

use std::path::PathBuf;

/// Arguments of `replica-ssg instance_cloud`.
#[derive(Debug, clap::Args)]
pub struct InstanceCloudArgs {
    /// Dataset root.
    #[arg(long, default_value = "out")]
    pub dataset: PathBuf,
}

/// Runs the command.
///
/// # Errors
/// Always, until the command is implemented.
pub fn run(_args: &InstanceCloudArgs) -> anyhow::Result<()> {
    anyhow::bail!("replica-ssg instance_cloud is not implemented yet")
}
