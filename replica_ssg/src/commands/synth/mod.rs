//! `replica-ssg synth` (in progress: arguments and implementation land with its issue).

use std::path::PathBuf;

/// Arguments of `replica-ssg synth`.
#[derive(Debug, clap::Args)]
pub struct SynthArgs {
    /// Dataset root.
    #[arg(long, default_value = "out")]
    pub dataset: PathBuf,
}

/// Runs the command.
///
/// # Errors
/// Always, until the command is implemented.
pub fn run(_args: &SynthArgs) -> anyhow::Result<()> {
    anyhow::bail!("replica-ssg synth is not implemented yet")
}
