//! `replica-ssg slam import`: an ORB-SLAM3 `CameraTrajectory.txt` (TUM lines in the frame of its
//! first keyframe) into every `frame-XXXXXX.slam.pose.txt`, as the published
//! `convert_SLAM_trajectory.py` computes them: `pose = pose_0 · T_slam` in its arithmetic, written
//! with `%.10f` (docs/slam.md section 3). Lines are matched to frames by their timestamp in
//! `association.txt` (the published script goes by line number); frames without a line (ORB-SLAM3
//! lost tracking) follow `--lost` (docs/slam.md section 5), and `slam_import.json` records them for
//! `fross --slam-poses` and `slam error`.

use std::path::PathBuf;

use anyhow::{Context as _, Result, bail};
use schema::slam::{LostPolicy, SlamImportRecord, TumTrajectory, slam_pose_txt};
use schema::{DatasetLayout, FrameFile, Pose};

use super::inputs::{read_association, read_gt_poses, read_info};
use crate::slam::published;

/// Largest difference, in seconds, between a trajectory timestamp and the association timestamp
/// it is matched to. Both are `%.6f` prints of the same number when ORB-SLAM3 wrote the file;
/// 0.1 ms is far below a frame period (16.7 ms at 60 fps).
pub const TIMESTAMP_TOLERANCE: f64 = 1e-4;

/// `--lost`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum LostArg {
    /// Stop with an error naming the lost frames (the published behaviour).
    #[value(name = "error")]
    Error,
    /// Write no pose for a lost frame; `fross --slam-poses` does not fuse it.
    #[value(name = "skip")]
    Skip,
    /// Give a lost frame the pose of the last tracked frame before it (the first tracked one for
    /// frames before it).
    #[value(name = "hold")]
    Hold,
}

impl From<LostArg> for LostPolicy {
    fn from(arg: LostArg) -> Self {
        match arg {
            LostArg::Error => Self::Error,
            LostArg::Skip => Self::Skip,
            LostArg::Hold => Self::Hold,
        }
    }
}

/// `--anchor`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum AnchorArg {
    /// `pose_0` is frame 0's `pose.txt` (the published script).
    #[value(name = "first-frame")]
    FirstFrame,
    /// `pose_0` is the `pose.txt` of the first frame the trajectory has a pose for: ORB-SLAM3's
    /// world is its first keyframe, which is not frame 0 when tracking starts late.
    #[value(name = "first-tracked")]
    FirstTracked,
}

/// Arguments of `replica-ssg slam import`.
#[derive(Clone, Debug, clap::Args)]
pub struct ImportArgs {
    /// Dataset root (holds `data/<scene>/`).
    #[arg(long)]
    pub dataset: PathBuf,
    /// The scene the trajectory belongs to.
    #[arg(long)]
    pub scene: String,
    /// ORB-SLAM3's `CameraTrajectory.txt` (TUM lines: `t tx ty tz qx qy qz qw`).
    #[arg(long)]
    pub trajectory: PathBuf,
    /// What to do with frames the trajectory has no pose for.
    #[arg(long, value_enum, default_value_t = LostArg::Error)]
    pub lost: LostArg,
    /// Which frame's ground-truth pose the SLAM trajectory is anchored to.
    #[arg(long, value_enum, default_value_t = AnchorArg::FirstFrame)]
    pub anchor: AnchorArg,
}

/// A validated `slam import`.
#[derive(Clone, Debug)]
pub struct ImportConfig {
    /// Dataset root.
    pub dataset: PathBuf,
    /// Scene.
    pub scene: String,
    /// The trajectory file.
    pub trajectory: PathBuf,
    /// Lost-frame policy.
    pub lost: LostPolicy,
    /// Anchor frame.
    pub anchor: AnchorArg,
}

impl TryFrom<ImportArgs> for ImportConfig {
    type Error = anyhow::Error;

    fn try_from(args: ImportArgs) -> Result<Self> {
        Ok(Self {
            dataset: args.dataset,
            scene: args.scene,
            trajectory: args.trajectory,
            lost: args.lost.into(),
            anchor: args.anchor,
        })
    }
}

/// What an import did.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ImportSummary {
    /// Frames of the sequence.
    pub frames: usize,
    /// Frames with a pose in the trajectory.
    pub tracked: usize,
    /// Frames without one, ascending.
    pub lost: Vec<usize>,
}

/// For every frame, the index of the trajectory pose matched to it by timestamp.
fn match_by_timestamp(
    config: &ImportConfig,
    trajectory: &TumTrajectory,
    times: &[(f64, usize)],
    frames: usize,
) -> Result<Vec<Option<usize>>> {
    let mut matched: Vec<Option<usize>> = vec![None; frames];
    for (k, pose) in trajectory.poses.iter().enumerate() {
        let t = pose.timestamp;
        let at = times.partition_point(|&(time, _)| time < t);
        let nearest = [at.checked_sub(1), Some(at)]
            .into_iter()
            .flatten()
            .filter_map(|i| times.get(i))
            .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()));
        let Some(&(time, frame)) =
            nearest.filter(|(time, _)| (time - t).abs() <= TIMESTAMP_TOLERANCE)
        else {
            bail!(
                "{}: pose {} (timestamp {t:.6}): expected the timestamp of a frame of {} (within {TIMESTAMP_TOLERANCE} s)",
                config.trajectory.display(),
                k + 1,
                DatasetLayout::new(&config.dataset)
                    .association_txt(&config.scene)
                    .display()
            );
        };
        if let Some(previous) = matched[frame] {
            bail!(
                "{}: poses {} and {} both have the timestamp {time:.6} of frame {frame}",
                config.trajectory.display(),
                previous + 1,
                k + 1
            );
        }
        matched[frame] = Some(k);
    }
    Ok(matched)
}

/// Imports the trajectory of one scene.
///
/// # Errors
/// A missing or malformed `association.txt`, `_info.txt`, `pose.txt` or trajectory (named), a
/// trajectory timestamp that matches no frame, lost frames under `--lost error`, or an
/// unwritable output.
pub fn import(config: &ImportConfig) -> Result<ImportSummary> {
    let layout = DatasetLayout::new(&config.dataset);
    let scene = config.scene.as_str();
    let n = read_info(&layout, scene)?.num_frames;
    let (_, association, frames) = read_association(&layout, scene, n)?;
    let mut times: Vec<(f64, usize)> = association
        .lines
        .iter()
        .zip(&frames)
        .map(|(line, &frame)| (line.rgb_time, frame))
        .collect();
    times.sort_by(|a, b| a.0.total_cmp(&b.0));
    let trajectory = TumTrajectory::read(&config.trajectory)?;
    let matched = match_by_timestamp(config, &trajectory, &times, n)?;
    let lost: Vec<usize> = (0..n).filter(|&f| matched[f].is_none()).collect();
    let Some(first_tracked) = (0..n).find(|&f| matched[f].is_some()) else {
        bail!(
            "{}: no pose matches a frame of scene {scene}",
            config.trajectory.display()
        );
    };
    if config.lost == LostPolicy::Error && !lost.is_empty() {
        bail!(
            "{}: no pose for {} of the {n} frames of scene {scene} (ORB-SLAM3 lost tracking; first lost: frame {}); \
             the published convert_SLAM_trajectory.py stops here too: use --lost skip or --lost hold",
            config.trajectory.display(),
            lost.len(),
            lost[0]
        );
    }
    let anchor_frame = match config.anchor {
        AnchorArg::FirstFrame => 0,
        AnchorArg::FirstTracked => first_tracked,
    };
    let anchor = read_gt_poses(&layout, scene, [anchor_frame], n)?[0];
    let mut poses: Vec<Option<Pose>> = matched
        .iter()
        .map(|m| {
            m.map(|k| {
                let p = &trajectory.poses[k];
                let slam = Pose {
                    rotation: published::matrix_from_tum_quaternion(p.rotation),
                    translation: p.translation,
                };
                published::compose(&anchor, &slam)
            })
        })
        .collect();
    if config.lost == LostPolicy::Hold {
        let mut held = poses[first_tracked];
        for pose in &mut poses {
            match pose {
                Some(p) => held = Some(*p),
                None => *pose = held,
            }
        }
    }
    for (frame, pose) in poses.iter().enumerate() {
        let path = layout.frame_file(scene, frame, FrameFile::SlamPose);
        match pose {
            Some(p) => schema::io::write_atomic_with(&path, |out| {
                out.write_all(slam_pose_txt(p).as_bytes())
            })
            .with_context(|| format!("cannot write {}", path.display()))?,
            None => {
                // A stale pose of an earlier import must not be fused.
                if path.exists() {
                    std::fs::remove_file(&path)
                        .with_context(|| format!("cannot remove {}", path.display()))?;
                }
            }
        }
    }
    SlamImportRecord {
        trajectory: config.trajectory.display().to_string(),
        policy: config.lost,
        frames: n,
        lost: lost.clone(),
    }
    .write(&layout.slam_import_json(scene))?;
    Ok(ImportSummary {
        frames: n,
        tracked: n - lost.len(),
        lost,
    })
}

/// Runs `slam import` and prints what it did.
///
/// # Errors
/// See [`import`].
pub fn run(config: &ImportConfig) -> Result<ImportSummary> {
    let summary = import(config)?;
    let what = match config.lost {
        LostPolicy::Error => String::new(),
        LostPolicy::Skip => format!(", {} lost (skipped: no slam.pose.txt)", summary.lost.len()),
        LostPolicy::Hold => format!(
            ", {} lost (held at the last tracked pose)",
            summary.lost.len()
        ),
    };
    println!(
        "{}: {} of {} frames tracked{what} -> sequence/frame-XXXXXX.slam.pose.txt, {}",
        config.scene,
        summary.tracked,
        summary.frames,
        DatasetLayout::new(&config.dataset)
            .slam_import_json(&config.scene)
            .display()
    );
    Ok(summary)
}
