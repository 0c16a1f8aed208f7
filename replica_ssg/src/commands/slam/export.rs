//! `replica-ssg slam export`: per scene, what ORB-SLAM3's RGB-D example and its evaluation need
//! (docs/slam.md section 2): `association.txt` as the published `generate_association.py`
//! writes it, `trajectory_gt.txt` as the published `convert_to_SLAM_trajectory.py` writes it
//! (its quirks reproduced unless corrected by an option), and `orbslam3_settings.yaml` from the
//! sequence's `_info.txt`.

use std::path::PathBuf;

use anyhow::{Result, bail};
use schema::slam::{
    Association, AssociationLine, OrbSlamSettings, TumPose, TumStyle, TumTrajectory,
};
use schema::{DatasetLayout, FrameFile};

use super::inputs::{inverse, read_gt_poses, read_info, require_frame_file, select_scenes};
use crate::slam::published;

/// The frame rate of the published scripts' timestamps (`FPS = 30`), whatever the sequence's.
pub const PUBLISHED_TIMESTAMP_FPS: f64 = 30.0;
/// Default `--fps`: the frame rate of the published sequences (60 fps).
pub const DEFAULT_FPS: f64 = 60.0;

/// `--timestamps`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum TimestampsArg {
    /// 1/30 s per frame, as the published scripts write them (docs/slam.md section 2.1).
    #[value(name = "published")]
    Published,
    /// 1/fps s per frame, the sequence's real rate (`--fps`).
    #[value(name = "fps")]
    Fps,
}

/// `--gt-frame`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum GtFrameArg {
    /// `pose_0 · pose_i`, as the published script computes it (its inverse of `pose_0` is
    /// computed but unused; docs/slam.md section 2.2).
    #[value(name = "published")]
    Published,
    /// `pose_0^-1 · pose_i`: the first camera's frame, the frame ORB-SLAM3 writes its
    /// trajectory in.
    #[value(name = "first-camera")]
    FirstCamera,
}

/// Arguments of `replica-ssg slam export`.
#[derive(Clone, Debug, clap::Args)]
pub struct ExportArgs {
    /// Dataset root (holds `data/<scene>/sequence/`).
    #[arg(long)]
    pub dataset: PathBuf,
    /// Scenes to export (repeatable); default: every scene with a rendered sequence.
    #[arg(long)]
    pub scene: Vec<String>,
    /// Timestamps of association.txt, trajectory_gt.txt and the settings' Camera.fps.
    #[arg(long, value_enum, default_value_t = TimestampsArg::Published)]
    pub timestamps: TimestampsArg,
    /// The sequence's frame rate, used with `--timestamps fps`.
    #[arg(long, default_value_t = DEFAULT_FPS)]
    pub fps: f64,
    /// The world frame of trajectory_gt.txt.
    #[arg(long, value_enum, default_value_t = GtFrameArg::Published)]
    pub gt_frame: GtFrameArg,
}

/// A validated `slam export`.
#[derive(Clone, Debug)]
pub struct ExportConfig {
    /// Dataset root.
    pub dataset: PathBuf,
    /// Scenes (empty: every scene with a sequence).
    pub scenes: Vec<String>,
    /// Timestamp rate, frames per second.
    pub timestamp_fps: f64,
    /// World frame of trajectory_gt.txt.
    pub gt_frame: GtFrameArg,
}

impl TryFrom<ExportArgs> for ExportConfig {
    type Error = anyhow::Error;

    fn try_from(args: ExportArgs) -> Result<Self> {
        if !(args.fps.is_finite() && args.fps > 0.0) {
            bail!("--fps: expected a positive number, found {}", args.fps);
        }
        Ok(Self {
            dataset: args.dataset,
            scenes: args.scene,
            timestamp_fps: match args.timestamps {
                TimestampsArg::Published => PUBLISHED_TIMESTAMP_FPS,
                TimestampsArg::Fps => args.fps,
            },
            gt_frame: args.gt_frame,
        })
    }
}

/// What the export of one scene wrote.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ExportSummary {
    /// The scene.
    pub scene: String,
    /// Frames (lines of each file).
    pub frames: usize,
}

/// The association of `frames` frames: timestamps accumulated `t += 1 / fps` from 0 as the
/// published script does (not `i / fps`), paths relative to the scene folder.
#[must_use]
pub fn association(frames: usize, fps: f64) -> Association {
    let step = 1.0 / fps;
    let mut time = 0.0;
    let mut lines = Vec::with_capacity(frames);
    for frame in 0..frames {
        let path = |kind: FrameFile| format!("sequence/{}", kind.file_name(frame));
        lines.push(AssociationLine {
            rgb_time: time,
            rgb: path(FrameFile::Color),
            depth_time: time,
            depth: path(FrameFile::DepthPgm),
        });
        time += step;
    }
    Association { lines }
}

/// Exports one scene.
///
/// # Errors
/// A missing `_info.txt`, colour, depth or pose file (named), or an unwritable output.
pub fn export_scene(config: &ExportConfig, scene: &str) -> Result<ExportSummary> {
    let layout = DatasetLayout::new(&config.dataset);
    let info = read_info(&layout, scene)?;
    let n = info.num_frames;
    for frame in 0..n {
        for kind in [FrameFile::Color, FrameFile::DepthPgm] {
            require_frame_file(&layout.frame_file(scene, frame, kind), frame, n)?;
        }
    }
    let poses = read_gt_poses(&layout, scene, 0..n, n)?;
    association(n, config.timestamp_fps).write(&layout.association_txt(scene))?;

    let first = match config.gt_frame {
        GtFrameArg::Published => poses[0],
        GtFrameArg::FirstCamera => inverse(&poses[0]),
    };
    let step = 1.0 / config.timestamp_fps;
    let trajectory = TumTrajectory {
        poses: poses
            .iter()
            .enumerate()
            .map(|(i, pose)| {
                let p = published::compose(&first, pose);
                TumPose {
                    timestamp: i as f64 * step,
                    translation: p.translation,
                    rotation: published::pyquaternion_from_matrix(&p.rotation),
                }
            })
            .collect(),
    };
    trajectory.write(
        &layout.trajectory_gt_txt(scene),
        TumStyle::PublishedGroundTruth,
    )?;

    #[expect(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "a positive frame rate, rounded to ORB-SLAM3's integer Camera.fps"
    )]
    let fps = config.timestamp_fps.round().max(1.0) as u32;
    OrbSlamSettings {
        fx: info.color.fx,
        fy: info.color.fy,
        cx: info.color.cx,
        cy: info.color.cy,
        width: info.color.width,
        height: info.color.height,
        fps,
        depth_map_factor: f64::from(info.depth_shift),
    }
    .write(&layout.orbslam_settings_yaml(scene))?;
    Ok(ExportSummary {
        scene: scene.to_owned(),
        frames: n,
    })
}

/// Runs `slam export`.
///
/// # Errors
/// See [`export_scene`].
pub fn run(config: &ExportConfig) -> Result<()> {
    let layout = DatasetLayout::new(&config.dataset);
    for scene in select_scenes(&layout, &config.scenes)? {
        let summary = export_scene(config, &scene)?;
        println!(
            "{scene}: {} frames -> {}, {}, {}",
            summary.frames,
            layout.association_txt(&scene).display(),
            layout.trajectory_gt_txt(&scene).display(),
            layout.orbslam_settings_yaml(&scene).display()
        );
    }
    Ok(())
}
