//! `replica-ssg slam error`: the trajectory error of the imported SLAM poses
//! (`frame-XXXXXX.slam.pose.txt`) against the ground truth (`frame-XXXXXX.pose.txt`), per scene and
//! over all scenes (docs/slam.md section 6): ATE (RMSE, mean, median, max, metres) after an
//! Umeyama alignment, and RPE over a fixed frame step; as a table or `--json`, and with `--plot
//! DIR` the two camera paths seen from above.

use std::path::PathBuf;

use anyhow::{Context as _, Result, bail};
use schema::{DatasetLayout, FrameFile, Pose, sequence};
use serde_json::{Value, json};

use super::inputs::{read_gt_poses, read_info, require_frame_file, select_scenes};
use super::lost::lost_frames;
use crate::plot::{LineChart, Series, line_chart};
use crate::slam::metrics::{Alignment, Stats, aligned, ate, rpe};

/// Default `--rpe-delta`: frames between the two poses of a relative error (0.5 s at the
/// published 60 fps).
pub const DEFAULT_RPE_DELTA: usize = 30;

/// `--align`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum AlignArg {
    /// Rotation and translation.
    #[value(name = "se3")]
    Se3,
    /// Rotation, translation and scale (ORB-SLAM3's `evaluate_ate_scale.py`, the published
    /// evaluation).
    #[value(name = "sim3")]
    Sim3,
    /// No alignment: the imported poses are in the dataset's world frame already.
    #[value(name = "none")]
    None,
}

impl AlignArg {
    fn alignment(self) -> Alignment {
        match self {
            Self::Se3 => Alignment::Se3,
            Self::Sim3 => Alignment::Sim3,
            Self::None => Alignment::None,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Self::Se3 => "se3",
            Self::Sim3 => "sim3",
            Self::None => "none",
        }
    }
}

/// Arguments of `replica-ssg slam error`.
#[derive(Clone, Debug, clap::Args)]
pub struct ErrorArgs {
    /// Dataset root (holds `data/<scene>/sequence/`).
    #[arg(long)]
    pub dataset: PathBuf,
    /// Scenes (repeatable); default: every scene with a rendered sequence.
    #[arg(long)]
    pub scene: Vec<String>,
    /// Alignment of the estimate before the errors are measured.
    #[arg(long, value_enum, default_value_t = AlignArg::Sim3)]
    pub align: AlignArg,
    /// Frames between the two poses of a relative pose error.
    #[arg(long, default_value_t = DEFAULT_RPE_DELTA)]
    pub rpe_delta: usize,
    /// Print JSON instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Write `<scene>_trajectory.png` and `.svg` (both camera paths from above) into this folder.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// A validated `slam error`.
#[derive(Clone, Debug)]
pub struct ErrorConfig {
    /// Dataset root.
    pub dataset: PathBuf,
    /// Scenes (empty: all with a sequence).
    pub scenes: Vec<String>,
    /// Alignment.
    pub align: AlignArg,
    /// RPE step in frames.
    pub rpe_delta: usize,
    /// JSON output.
    pub json: bool,
    /// Plot folder.
    pub plot: Option<PathBuf>,
}

impl TryFrom<ErrorArgs> for ErrorConfig {
    type Error = anyhow::Error;

    fn try_from(args: ErrorArgs) -> Result<Self> {
        if args.rpe_delta == 0 {
            bail!("--rpe-delta: expected at least 1 frame, found 0");
        }
        Ok(Self {
            dataset: args.dataset,
            scenes: args.scene,
            align: args.align,
            rpe_delta: args.rpe_delta,
            json: args.json,
            plot: args.plot,
        })
    }
}

/// The error of one scene.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneError {
    /// Scene.
    pub scene: String,
    /// Frames of the sequence.
    pub frames: usize,
    /// Frames with an estimate (lost frames excluded).
    pub tracked: usize,
    /// Scale of the alignment.
    pub scale: f64,
    /// Per tracked frame, the ATE (metres).
    pub ate_errors: Vec<f64>,
    /// ATE statistics.
    pub ate: Stats,
    /// RPE translation errors (metres) and rotation errors (degrees).
    pub rpe_errors: (Vec<f64>, Vec<f64>),
    /// RPE translation statistics, metres.
    pub rpe_translation: Stats,
    /// RPE rotation statistics, degrees.
    pub rpe_rotation_deg: Stats,
    /// Ground-truth and aligned estimated camera centres of the tracked frames.
    pub paths: (Vec<glam::DVec3>, Vec<glam::DVec3>),
}

/// Measures one scene.
///
/// # Errors
/// A missing `_info.txt`, `pose.txt` or `slam.pose.txt` (named), or positions that do not
/// determine the alignment.
pub fn scene_error(config: &ErrorConfig, scene: &str) -> Result<SceneError> {
    let layout = DatasetLayout::new(&config.dataset);
    let n = read_info(&layout, scene)?.num_frames;
    let lost = lost_frames(&layout, scene)?;
    let frames: Vec<usize> = (0..n).filter(|&f| !lost.is_lost(f)).collect();
    let ground_truth = read_gt_poses(&layout, scene, frames.iter().copied(), n)?;
    let estimate: Vec<Pose> = frames
        .iter()
        .map(|&frame| {
            let path = layout.frame_file(scene, frame, FrameFile::SlamPose);
            require_frame_file(&path, frame, n)?;
            Ok(sequence::read_pose_txt(&path)?)
        })
        .collect::<Result<_>>()?;
    let result = ate(&ground_truth, &estimate, config.align.alignment())
        .map_err(|e| anyhow::anyhow!("scene {scene}: {e}"))?;
    let relative = rpe(
        &frames,
        &ground_truth,
        &estimate,
        &result.alignment,
        config.rpe_delta,
    );
    let paths = (
        ground_truth.iter().map(|p| p.translation).collect(),
        estimate
            .iter()
            .map(|p| aligned(p, &result.alignment).translation)
            .collect(),
    );
    Ok(SceneError {
        scene: scene.to_owned(),
        frames: n,
        tracked: frames.len(),
        scale: result.alignment.scale,
        ate: result.stats,
        ate_errors: result.errors,
        rpe_translation: relative.translation,
        rpe_rotation_deg: relative.rotation_deg,
        rpe_errors: (relative.translation_errors, relative.rotation_errors_deg),
        paths,
    })
}

/// The statistics over every scene's errors pooled.
#[must_use]
pub fn overall(scenes: &[SceneError]) -> (Stats, Stats, Stats) {
    let pool = |f: &dyn Fn(&SceneError) -> &Vec<f64>| -> Stats {
        let all: Vec<f64> = scenes.iter().flat_map(|s| f(s).iter().copied()).collect();
        Stats::of(&all)
    };
    (
        pool(&|s| &s.ate_errors),
        pool(&|s| &s.rpe_errors.0),
        pool(&|s| &s.rpe_errors.1),
    )
}

fn stats_json(s: &Stats) -> Value {
    json!({"count": s.count, "rmse": s.rmse, "mean": s.mean, "median": s.median,
           "std": s.std, "min": s.min, "max": s.max})
}

/// The `--json` document.
#[must_use]
pub fn to_json(config: &ErrorConfig, scenes: &[SceneError]) -> Value {
    let (ate_all, rpe_t, rpe_r) = overall(scenes);
    json!({
        "alignment": config.align.name(),
        "rpe_delta_frames": config.rpe_delta,
        "scenes": scenes.iter().map(|s| json!({
            "scene": s.scene,
            "frames": s.frames,
            "tracked": s.tracked,
            "scale": s.scale,
            "ate_m": stats_json(&s.ate),
            "rpe_translation_m": stats_json(&s.rpe_translation),
            "rpe_rotation_deg": stats_json(&s.rpe_rotation_deg),
        })).collect::<Vec<_>>(),
        "overall": {
            "frames": scenes.iter().map(|s| s.frames).sum::<usize>(),
            "tracked": scenes.iter().map(|s| s.tracked).sum::<usize>(),
            "ate_m": stats_json(&ate_all),
            "rpe_translation_m": stats_json(&rpe_t),
            "rpe_rotation_deg": stats_json(&rpe_r),
        },
    })
}

/// The table: one row per scene and one over all.
#[must_use]
pub fn table(config: &ErrorConfig, scenes: &[SceneError]) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Trajectory error ({} alignment; RPE over {} frames)",
        config.align.name(),
        config.rpe_delta
    );
    let _ = writeln!(
        out,
        "{:<20} {:>13}  {:>8} {:>8} {:>8} {:>8}  {:>9} {:>9}  {:>7}",
        "", "tracked", "ATE rmse", "mean", "median", "max", "RPE t", "RPE r", ""
    );
    let _ = writeln!(
        out,
        "{:<20} {:>13}  {:>8} {:>8} {:>8} {:>8}  {:>9} {:>9}  {:>7}",
        "scene", "frames", "(m)", "(m)", "(m)", "(m)", "rmse (m)", "rmse (°)", "scale"
    );
    let row = |out: &mut String,
               name: &str,
               tracked: usize,
               frames: usize,
               a: &Stats,
               t: &Stats,
               r: &Stats,
               scale: Option<f64>| {
        let _ = writeln!(
            out,
            "{name:<20} {:>13}  {:>8.4} {:>8.4} {:>8.4} {:>8.4}  {:>9.4} {:>9.3}  {:>7}",
            format!("{tracked}/{frames}"),
            a.rmse,
            a.mean,
            a.median,
            a.max,
            t.rmse,
            r.rmse,
            scale.map_or_else(String::new, |s| format!("{s:.4}"))
        );
    };
    for s in scenes {
        row(
            &mut out,
            &s.scene,
            s.tracked,
            s.frames,
            &s.ate,
            &s.rpe_translation,
            &s.rpe_rotation_deg,
            Some(s.scale),
        );
    }
    if scenes.len() > 1 {
        let (a, t, r) = overall(scenes);
        row(
            &mut out,
            "all",
            scenes.iter().map(|s| s.tracked).sum(),
            scenes.iter().map(|s| s.frames).sum(),
            &a,
            &t,
            &r,
            None,
        );
    }
    out
}

/// The two camera paths of a scene seen from above (x, y of the z-up world): ground truth and the
/// aligned estimate.
#[must_use]
pub fn top_view(scene: &SceneError) -> [(String, Vec<(f64, f64)>); 2] {
    let xy = |points: &[glam::DVec3]| points.iter().map(|p| (p.x, p.y)).collect();
    [
        ("ground truth".to_owned(), xy(&scene.paths.0)),
        ("SLAM (aligned)".to_owned(), xy(&scene.paths.1)),
    ]
}

/// Runs `slam error`.
///
/// # Errors
/// See [`scene_error`]; an unwritable plot.
pub fn run(config: &ErrorConfig) -> Result<()> {
    let layout = DatasetLayout::new(&config.dataset);
    let scenes = select_scenes(&layout, &config.scenes)?
        .iter()
        .map(|scene| scene_error(config, scene))
        .collect::<Result<Vec<_>>>()?;
    if config.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&to_json(config, &scenes))?
        );
    } else {
        print!("{}", table(config, &scenes));
    }
    if let Some(dir) = &config.plot {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        for scene in &scenes {
            let series: Vec<Series> = top_view(scene)
                .into_iter()
                .map(|(label, points)| Series { label, points })
                .collect();
            let title = format!(
                "{}: camera paths from above (ATE {:.3} m, {} alignment)",
                scene.scene,
                scene.ate.rmse,
                config.align.name()
            );
            let written = line_chart(
                &LineChart {
                    title: &title,
                    x_label: "x (m)",
                    y_label: "y (m)",
                    series: &series,
                    equal_aspect: true,
                    y_range: None,
                },
                &dir.join(format!("{}_trajectory", scene.scene)),
            )?;
            for path in written {
                eprintln!("wrote {}", path.display());
            }
        }
    }
    Ok(())
}
