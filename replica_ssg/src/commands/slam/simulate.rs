//! `replica-ssg slam simulate`: a simulated ORB-SLAM3 `CameraTrajectory.txt` of a scene from its
//! ground-truth poses ([`crate::slam::simulate`]): in the frame of the first tracked camera, one
//! line per tracked frame with its `association.txt` timestamp, in ORB-SLAM3's number format.

use std::path::PathBuf;

use anyhow::{Result, bail};
use schema::DatasetLayout;
use schema::slam::{TumPose, TumStyle, TumTrajectory};

use super::inputs::{read_association, read_gt_poses, read_info};
use crate::commands::render::FrameRange;
use crate::slam::simulate::{
    DEFAULT_DRIFT, DEFAULT_NOISE, DEFAULT_ROT_DRIFT_DEG, DEFAULT_ROT_NOISE_DEG, DEFAULT_SCALE,
    SimulateOptions, simulate,
};

/// Default `--seed`.
pub const DEFAULT_SEED: u64 = 0;
/// File name of the default output in the scene folder (ORB-SLAM3's own name).
pub const DEFAULT_OUT_NAME: &str = "CameraTrajectory.txt";

/// Arguments of `replica-ssg slam simulate`.
#[derive(Clone, Debug, clap::Args)]
pub struct SimulateArgs {
    /// Dataset root (holds `data/<scene>/`).
    #[arg(long)]
    pub dataset: PathBuf,
    /// The scene (needs `association.txt` from `slam export` and the frames' `pose.txt`).
    #[arg(long)]
    pub scene: String,
    /// Seed of the random generator.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// Position drift: metres per metre travelled (1 sigma per axis, compounding).
    #[arg(long, default_value_t = DEFAULT_DRIFT)]
    pub drift: f64,
    /// Rotation drift: degrees per metre travelled (1 sigma per axis, compounding).
    #[arg(long, default_value_t = DEFAULT_ROT_DRIFT_DEG)]
    pub rot_drift: f64,
    /// White position noise per pose, metres (1 sigma per axis).
    #[arg(long, default_value_t = DEFAULT_NOISE)]
    pub noise: f64,
    /// White rotation noise per pose, degrees (1 sigma per axis).
    #[arg(long, default_value_t = DEFAULT_ROT_NOISE_DEG)]
    pub rot_noise: f64,
    /// Scale of the estimated positions (1: metric, as ORB-SLAM3 RGB-D).
    #[arg(long, default_value_t = DEFAULT_SCALE)]
    pub scale: f64,
    /// Frames where tracking is lost (repeatable): `A..B` (half-open), `A..`, `..B`, `A..=B` or
    /// `N`.
    #[arg(long)]
    pub lost: Vec<FrameRange>,
    /// Output file; default `data/<scene>/CameraTrajectory.txt`.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// A validated `slam simulate`.
#[derive(Clone, Debug)]
pub struct SimulateConfig {
    /// Dataset root.
    pub dataset: PathBuf,
    /// Scene.
    pub scene: String,
    /// The simulation (lost ranges still unresolved: `lost_ranges`).
    pub options: SimulateOptions,
    /// `--lost`, resolved against the sequence when it runs.
    pub lost_ranges: Vec<FrameRange>,
    /// Output file.
    pub out: PathBuf,
}

impl TryFrom<SimulateArgs> for SimulateConfig {
    type Error = anyhow::Error;

    fn try_from(args: SimulateArgs) -> Result<Self> {
        for (name, value) in [
            ("--drift", args.drift),
            ("--rot-drift", args.rot_drift),
            ("--noise", args.noise),
            ("--rot-noise", args.rot_noise),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                bail!("{name}: expected a non-negative number, found {value}");
            }
        }
        if !(args.scale.is_finite() && args.scale > 0.0) {
            bail!("--scale: expected a positive number, found {}", args.scale);
        }
        let out = args.out.unwrap_or_else(|| {
            DatasetLayout::new(&args.dataset)
                .scene_dir(&args.scene)
                .join(DEFAULT_OUT_NAME)
        });
        Ok(Self {
            options: SimulateOptions {
                seed: args.seed,
                drift: args.drift,
                rot_drift_deg: args.rot_drift,
                noise: args.noise,
                rot_noise_deg: args.rot_noise,
                scale: args.scale,
                lost: Vec::new(),
            },
            lost_ranges: args.lost,
            dataset: args.dataset,
            scene: args.scene,
            out,
        })
    }
}

/// What a simulation wrote.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SimulateSummary {
    /// Frames of the sequence.
    pub frames: usize,
    /// Lines written (tracked frames).
    pub tracked: usize,
}

/// Simulates and writes the trajectory.
///
/// # Errors
/// A missing `association.txt`, `_info.txt` or `pose.txt` (named), a lost range outside the
/// sequence, or an unwritable output.
pub fn run(config: &SimulateConfig) -> Result<SimulateSummary> {
    let layout = DatasetLayout::new(&config.dataset);
    let scene = config.scene.as_str();
    let n = read_info(&layout, scene)?.num_frames;
    let (_, association, frames) = read_association(&layout, scene, n)?;
    let ground_truth = read_gt_poses(&layout, scene, frames.iter().copied(), n)?;
    let mut options = config.options.clone();
    for range in &config.lost_ranges {
        let frames = range
            .resolve(n)
            .map_err(|message| anyhow::anyhow!("--lost: {message}"))?;
        options.lost.push(frames);
    }
    // `simulate` indexes the association's lines; map lost frame ranges onto them.
    let lost_frames: Vec<bool> = frames
        .iter()
        .map(|f| options.lost.iter().any(|r| r.contains(f)))
        .collect();
    options.lost = lost_frames
        .iter()
        .enumerate()
        .filter(|&(_, &lost)| lost)
        .map(|(i, _)| i..i + 1)
        .collect();
    let estimate = simulate(&ground_truth, &options);
    let poses: Vec<TumPose> = estimate
        .iter()
        .zip(&association.lines)
        .filter_map(|(pose, line)| {
            pose.map(|p| TumPose {
                timestamp: line.rgb_time,
                translation: p.translation,
                rotation: glam::DQuat::from_mat3(&p.rotation).normalize(),
            })
        })
        .collect();
    let tracked = poses.len();
    TumTrajectory { poses }.write(&config.out, TumStyle::OrbSlam3)?;
    println!(
        "{scene}: simulated {tracked} of {n} poses (seed {}) -> {}",
        config.options.seed,
        config.out.display()
    );
    Ok(SimulateSummary { frames: n, tracked })
}
