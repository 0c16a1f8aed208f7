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
pub mod lost;
pub mod simulate;

use std::path::{Path, PathBuf};

use anyhow::{Context as _, Result, bail};
use schema::sequence::{self, SequenceInfo};
use schema::slam::Association;
use schema::{DatasetLayout, FrameFile, Pose};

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

/// The scenes a command runs on: `scenes` when given, otherwise every scene folder under
/// `data/` that holds `sequence/_info.txt`.
fn select_scenes(layout: &DatasetLayout, scenes: &[String]) -> Result<Vec<String>> {
    if !scenes.is_empty() {
        return Ok(scenes.to_vec());
    }
    let found: Vec<String> = layout
        .scenes_on_disk()?
        .into_iter()
        .filter(|s| layout.info_txt(s).is_file())
        .collect();
    if found.is_empty() {
        bail!(
            "{}: no scene folder holds sequence/{} (render a sequence first)",
            layout.data_dir().display(),
            SequenceInfo::FILE_NAME
        );
    }
    Ok(found)
}

/// A scene's `_info.txt`, with at least one frame.
fn read_info(layout: &DatasetLayout, scene: &str) -> Result<SequenceInfo> {
    let path = layout.info_txt(scene);
    let info = SequenceInfo::read(&path).with_context(|| format!("scene {scene}"))?;
    if info.num_frames == 0 {
        bail!(
            "{}: m_frames.size is 0: the sequence has no frames",
            path.display()
        );
    }
    Ok(info)
}

/// An error unless `path` is a file: frame `frame` of the `total` frames of `_info.txt`.
fn require_frame_file(path: &Path, frame: usize, total: usize) -> Result<()> {
    if !path.is_file() {
        bail!(
            "{}: missing (frame {frame} of the {total} frames listed in _info.txt)",
            path.display()
        );
    }
    Ok(())
}

/// The ground-truth `pose.txt` of each of `frames`.
fn read_gt_poses(
    layout: &DatasetLayout,
    scene: &str,
    frames: impl IntoIterator<Item = usize>,
    total: usize,
) -> Result<Vec<Pose>> {
    frames
        .into_iter()
        .map(|frame| {
            let path = layout.frame_file(scene, frame, FrameFile::Pose);
            require_frame_file(&path, frame, total)?;
            Ok(sequence::read_pose_txt(&path)?)
        })
        .collect()
}

/// A scene's `association.txt` (written by `slam export`) with the frame index of every line,
/// each below `total`.
fn read_association(
    layout: &DatasetLayout,
    scene: &str,
    total: usize,
) -> Result<(PathBuf, Association, Vec<usize>)> {
    let path = layout.association_txt(scene);
    if !path.is_file() {
        bail!(
            "{}: missing (write it with `replica-ssg slam export --dataset {} --scene {scene}`)",
            path.display(),
            layout.root().display()
        );
    }
    let association = Association::read(&path)?;
    let mut frames = Vec::with_capacity(association.lines.len());
    for (k, line) in association.lines.iter().enumerate() {
        match line.frame_index() {
            Some(frame) if frame < total => frames.push(frame),
            _ => bail!(
                "{}: entry {}: expected a colour image `sequence/frame-XXXXXX.color.jpg` of one of the {total} frames, found {:?}",
                path.display(),
                k + 1,
                line.rgb
            ),
        }
    }
    Ok((path, association, frames))
}

/// `a^-1`.
fn inverse(a: &Pose) -> Pose {
    let rt = a.rotation.transpose();
    Pose {
        rotation: rt,
        translation: -(rt * a.translation),
    }
}
