//! The SLAM line of `replica-ssg demo`: on a rendered scene whose FROSS run on the ground-truth
//! poses is done, `slam export`, `slam simulate` (a lost-tracking gap), `slam import --lost skip`,
//! `fross --slam-poses`, `eval` and `slam error`, through the same library functions.

use std::path::Path;

use anyhow::Result;
use schema::slam::LostPolicy;

use super::error::{AlignArg, ErrorConfig, scene_error};
use super::export::{ExportConfig, GtFrameArg, PUBLISHED_TIMESTAMP_FPS, export_scene};
use super::import::{AnchorArg, ImportConfig, import};
use super::simulate::SimulateConfig;
use crate::commands::fross::FrossConfig;
use crate::commands::render::FrameRange;
use crate::slam::simulate::{
    DEFAULT_DRIFT, DEFAULT_NOISE, DEFAULT_ROT_DRIFT_DEG, DEFAULT_ROT_NOISE_DEG, SimulateOptions,
};

/// The predictions of FROSS on the SLAM poses, in the dataset root.
pub const SLAM_PREDICTIONS: &str = "fross_test_slam.json";

/// What the SLAM chain measured.
#[derive(Clone, Debug, PartialEq)]
pub struct SlamChain {
    /// Frames of the sequence.
    pub frames: usize,
    /// Frames the simulated SLAM lost (skipped by FROSS).
    pub lost: usize,
    /// ATE RMSE after a rigid alignment, metres.
    pub ate_rmse: f64,
    /// `(relationship, object, predicate)` recall of FROSS on the SLAM poses.
    pub recall: [f64; 3],
}

/// Runs the chain on `scene` of `root` with FROSS `fross_args` (with `--slam-poses` and
/// `--out <root>/fross_test_slam.json`), simulated with `seed`; the gap covers the frames from 40 % to 45 % of the sequence.
///
/// # Errors
/// Any stage's error.
pub fn run_chain(
    root: &Path,
    scene: &str,
    fross_args: &FrossConfig,
    seed: u64,
) -> Result<SlamChain> {
    let scenes = vec![scene.to_owned()];
    let export = ExportConfig {
        dataset: root.to_path_buf(),
        scenes: scenes.clone(),
        timestamp_fps: PUBLISHED_TIMESTAMP_FPS,
        gt_frame: GtFrameArg::Published,
    };
    let frames = export_scene(&export, scene)?.frames;
    let gap = FrameRange {
        start: frames * 2 / 5,
        end: Some(frames * 9 / 20),
    };
    let trajectory = root.join("data").join(scene).join("CameraTrajectory.txt");
    super::simulate::run(&SimulateConfig {
        dataset: root.to_path_buf(),
        scene: scene.to_owned(),
        options: SimulateOptions {
            seed,
            drift: DEFAULT_DRIFT,
            rot_drift_deg: DEFAULT_ROT_DRIFT_DEG,
            noise: DEFAULT_NOISE,
            rot_noise_deg: DEFAULT_ROT_NOISE_DEG,
            scale: 1.0,
            lost: Vec::new(),
        },
        lost_ranges: vec![gap],
        out: trajectory.clone(),
    })?;
    let imported = import(&ImportConfig {
        dataset: root.to_path_buf(),
        scene: scene.to_owned(),
        trajectory,
        lost: LostPolicy::Skip,
        anchor: AnchorArg::FirstFrame,
    })?;
    let error = scene_error(
        &ErrorConfig {
            dataset: root.to_path_buf(),
            scenes,
            align: AlignArg::Se3,
            rpe_delta: super::error::DEFAULT_RPE_DELTA,
            json: false,
            plot: None,
        },
        scene,
    )?;
    let mut slam_args = fross_args.clone();
    slam_args.slam_poses = true;
    slam_args.out = root.join(SLAM_PREDICTIONS);
    let (predictions, _) = crate::commands::fross::compute(&slam_args)?;
    predictions.write(&slam_args.out)?;
    let eval = crate::commands::eval::compute(&crate::commands::eval::EvalConfig {
        split: slam_args.split,
        ..crate::commands::eval::EvalConfig::new(root, &slam_args.out)
    })?;
    let r = &eval.report;
    Ok(SlamChain {
        frames,
        lost: imported.lost.len(),
        ate_rmse: error.ate.rmse,
        recall: [
            r.relationship_recall(),
            r.object_recall(),
            r.predicate_recall(),
        ],
    })
}
