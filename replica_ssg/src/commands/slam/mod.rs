//! `replica-ssg slam`: sequences for ORB-SLAM3 and its trajectories back into the dataset
//! (docs/slam.md).
//!
//! - `export`: per scene, `association.txt`, `trajectory_gt.txt` and `orbslam3_settings.yaml`
//!   (what ORB-SLAM3's RGB-D example and its evaluation need), as the published scripts write
//!   them;
//! - `import`: an ORB-SLAM3 `CameraTrajectory.txt` into every `frame-XXXXXX.slam.pose.txt`
//!   (`pose_0 · T_slam`), lines matched to frames by timestamp, lost frames by a policy;
//! - `simulate`: a `CameraTrajectory.txt` from the ground truth with drift, noise and gaps;
//! - `error`: ATE and RPE of the imported poses against `pose.txt`, a table, JSON and a plot.

pub mod chain;
pub mod error;
pub mod export;
pub mod import;
mod inputs;
pub mod lost;
pub mod simulate;

use anyhow::Result;

/// Arguments of `replica-ssg slam`.
#[derive(Clone, Debug, clap::Args)]
pub struct SlamArgs {
    /// What to do.
    #[command(subcommand)]
    pub command: SlamCommand,
}

/// The subcommands of `replica-ssg slam`.
#[derive(Clone, Debug, clap::Subcommand)]
pub enum SlamCommand {
    /// Write association.txt, trajectory_gt.txt and the ORB-SLAM3 settings of each scene.
    Export(export::ExportArgs),
    /// Convert an ORB-SLAM3 CameraTrajectory.txt into the frames' slam.pose.txt files.
    Import(import::ImportArgs),
    /// Write a simulated ORB-SLAM3 CameraTrajectory.txt (drift, noise, lost frames).
    Simulate(simulate::SimulateArgs),
    /// Absolute and relative trajectory error of the imported SLAM poses.
    Error(error::ErrorArgs),
}

/// A validated `replica-ssg slam` command line.
#[derive(Clone, Debug)]
pub enum SlamConfig {
    /// `slam export`.
    Export(export::ExportConfig),
    /// `slam import`.
    Import(import::ImportConfig),
    /// `slam simulate`.
    Simulate(simulate::SimulateConfig),
    /// `slam error`.
    Error(error::ErrorConfig),
}

impl TryFrom<SlamArgs> for SlamConfig {
    type Error = anyhow::Error;

    fn try_from(args: SlamArgs) -> Result<Self> {
        Ok(match args.command {
            SlamCommand::Export(a) => Self::Export(a.try_into()?),
            SlamCommand::Import(a) => Self::Import(a.try_into()?),
            SlamCommand::Simulate(a) => Self::Simulate(a.try_into()?),
            SlamCommand::Error(a) => Self::Error(a.try_into()?),
        })
    }
}

/// Runs a `replica-ssg slam` subcommand.
///
/// # Errors
/// The subcommand's errors, naming the file involved.
pub fn run(config: &SlamConfig) -> Result<()> {
    match config {
        SlamConfig::Export(c) => export::run(c),
        SlamConfig::Import(c) => import::run(c).map(|_| ()),
        SlamConfig::Simulate(c) => simulate::run(c).map(|_| ()),
        SlamConfig::Error(c) => error::run(c),
    }
}
