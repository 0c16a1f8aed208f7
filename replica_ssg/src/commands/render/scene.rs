//! One scene's render (or, with `--poses-only`, its poses): the camera path, the lock and
//! manifest of its sequence folder, and the render loop with its writer pool.

use std::io::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use renderer::backend::Device;
use renderer::trajectory::{Keyframe, Trajectory, TrajectoryOptions, published_seconds};
use schema::layout::DatasetLayout;
use schema::render_manifest::{FrameLog, RenderSettings};
use schema::sequence::{SequenceInfo, pose_txt};
use schema::trajectories::Trajectories;

use super::{ColorMode, RenderCommandError, RenderConfig, encode, guard, pipeline};

/// What a run did, with its timings.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderSummary {
    /// Frames of the whole sequence (`m_frames.size`).
    pub num_frames: usize,
    /// The frames this run was asked for.
    pub selected: std::ops::Range<usize>,
    /// Frames rendered (or, with `--poses-only`, poses written) by this run.
    pub rendered: usize,
    /// Frames skipped because they were complete.
    pub skipped: usize,
    /// Wall-clock seconds from the first submitted frame to the last written file.
    pub seconds: f64,
    /// Seconds the render thread waited for the GPU (readback of finished frames).
    pub gpu_wait_seconds: f64,
    /// Seconds the render thread waited because every writer was busy (the queue was full).
    pub writer_wait_seconds: f64,
    /// Seconds the writers spent encoding and writing, summed over the writer threads.
    pub encode_seconds: f64,
}

impl RenderSummary {
    /// Rendered frames per second, end to end.
    #[must_use]
    pub fn frames_per_second(&self) -> f64 {
        if self.seconds > 0.0 {
            self.rendered as f64 / self.seconds
        } else {
            0.0
        }
    }
}

/// The keyframes of `scene` and the file they came from.
fn load_keyframes(
    args: &RenderConfig,
    layout: &DatasetLayout,
) -> Result<(Vec<Keyframe>, PathBuf), RenderCommandError> {
    let path = args
        .trajectories
        .clone()
        .unwrap_or_else(|| layout.trajectories_json());
    let trajectories = Trajectories::read(&path).map_err(Box::new)?;
    let Some(scene) = trajectories.scene(&args.scene) else {
        let available: Vec<&str> = trajectories
            .scenes
            .iter()
            .map(|s| s.scene.as_str())
            .collect();
        return Err(RenderCommandError::UnknownScene {
            scene: args.scene.clone(),
            path,
            available: available.join(", "),
        });
    };
    Ok((scene.keyframes.clone(), path))
}

/// The sequence's camera path for these arguments: its frame count, and any frame's pose on
/// demand ([`Trajectory::published_pose_of_frame`]), so that only the frames asked for are
/// computed.
///
/// # Errors
/// [`RenderCommandError`] for a missing scene or unusable keyframes.
pub fn plan_trajectory(args: &RenderConfig) -> Result<Trajectory, RenderCommandError> {
    plan(args).map(|(trajectory, _)| trajectory)
}

/// The trajectory and the hash of its keyframes (`schema::render_manifest::trajectory_hash`).
pub(crate) fn plan(args: &RenderConfig) -> Result<(Trajectory, String), RenderCommandError> {
    let layout = DatasetLayout::detect(&args.dataset);
    let (keyframes, path) = load_keyframes(args, &layout)?;
    let hash = schema::render_manifest::trajectory_hash(
        &keyframes
            .iter()
            .map(|k| (k.translation.to_array(), k.rotation_wxyz()))
            .collect::<Vec<_>>(),
    );
    let options = TrajectoryOptions {
        fps: args.fps,
        seconds: args
            .seconds
            .unwrap_or_else(|| published_seconds(&args.scene)),
        jitter: args.jitter,
    };
    let trajectory =
        Trajectory::new(&keyframes, &options).map_err(|source| RenderCommandError::Trajectory {
            scene: args.scene.clone(),
            path,
            source,
        })?;
    Ok((trajectory, hash))
}

/// Renders (or, with `--poses-only`, writes the poses of) the frames the arguments ask for.
///
/// # Errors
/// [`RenderCommandError`] naming the file, scene or frame involved.
pub fn render(args: &RenderConfig) -> Result<RenderSummary, RenderCommandError> {
    args.check()?;
    let intrinsics = args.intrinsics();
    let (trajectory, trajectory_hash) = plan(args)?;
    let num_frames = trajectory.num_frames();
    let layout = DatasetLayout::detect(&args.dataset);
    let dir = layout.sequence_dir(&args.scene);
    std::fs::create_dir_all(&dir).map_err(|source| RenderCommandError::Io {
        path: dir.clone(),
        source,
    })?;
    // Opened before the manifest is written: it records who draws (`auto` resolved).
    let device = if args.poses_only {
        None
    } else {
        Some(Device::open(args.renderer).map_err(Box::new)?)
    };
    let mut settings = expected_settings(args, &layout, num_frames, trajectory_hash);
    settings.renderer = device
        .as_ref()
        .map(|device| renderer_name(device).to_owned());
    // Held until the run ends: one set of settings per sequence folder (guard.rs).
    let _lock = if args.discard {
        None
    } else {
        Some(guard::acquire(&dir, &settings, args.overwrite)?)
    };
    let info_path = dir.join(SequenceInfo::FILE_NAME);
    let info = SequenceInfo::new(intrinsics, num_frames);
    let info_text = info.to_text();
    if let Ok(existing) = std::fs::read_to_string(&info_path)
        && existing != info_text
        && !args.overwrite
    {
        return Err(RenderCommandError::SettingsChanged { path: info_path });
    }
    encode::write_atomic(&dir, SequenceInfo::FILE_NAME, info_text.as_bytes())?;
    let range = args
        .frames
        .resolve(num_frames)
        .map_err(RenderCommandError::Frames)?;
    let removed = encode::remove_stale_partials(&dir, &range);
    if removed > 0 {
        tracing::info!("removed {removed} temporary files left by an interrupted run");
    }
    // Only the frames asked for: a slice of a sequence of 10^11 frames costs its own frames.
    let poses: Vec<schema::Pose> = range
        .clone()
        .map(|frame| trajectory.published_pose_of_frame(frame))
        .collect();
    // What `pose.txt` would hold must be what its reader accepts: a camera path of huge
    // keyframe values overflows (float32 in `pose.txt`) to inf or nan.
    if let Some((frame, _)) = range
        .clone()
        .zip(&poses)
        .find(|(_, pose)| !schema::sequence::pose_is_writable(pose))
    {
        return Err(RenderCommandError::NonFinitePose {
            scene: args.scene.clone(),
            path: args
                .trajectories
                .clone()
                .unwrap_or_else(|| layout.trajectories_json()),
            frame,
        });
    }
    let pose_texts: Vec<String> = poses.iter().map(pose_txt).collect();
    let started = Instant::now();
    if args.poses_only {
        for (frame, text) in range.clone().zip(&pose_texts) {
            encode::write_atomic(
                &dir,
                &encode::frame_file_name(frame, "pose.txt"),
                text.as_bytes(),
            )?;
        }
        return Ok(RenderSummary {
            num_frames,
            selected: range.clone(),
            rendered: range.len(),
            skipped: 0,
            seconds: started.elapsed().as_secs_f64(),
            gpu_wait_seconds: 0.0,
            writer_wait_seconds: 0.0,
            encode_seconds: 0.0,
        });
    }
    let (log, cut) = FrameLog::read(&dir.join(FrameLog::FILE_NAME)).map_err(Box::new)?;
    if cut > 0 {
        tracing::info!(
            "{cut} cut lines of an interrupted run in the frame log: those frames are rendered again"
        );
    }
    let todo: Vec<(usize, &str)> = range
        .clone()
        .zip(pose_texts.iter().map(String::as_str))
        .filter(|&(frame, text)| {
            args.overwrite || args.discard || !encode::is_complete(&dir, frame, text, &log)
        })
        .collect();
    let skipped = range.len() - todo.len();
    if todo.is_empty() {
        return Ok(RenderSummary {
            num_frames,
            selected: range,
            rendered: 0,
            skipped,
            seconds: 0.0,
            gpu_wait_seconds: 0.0,
            writer_wait_seconds: 0.0,
            encode_seconds: 0.0,
        });
    }
    let job = pipeline::Job {
        layout: &layout,
        scene: &args.scene,
        dir: &dir,
        intrinsics,
        depth_shift: info.depth_shift,
        color: args.color,
        jobs: args.jobs,
        discard: args.discard,
        frames: &todo,
        first_frame: range.start,
        poses: &poses,
    };
    let device = match device {
        Some(device) => device,
        None => Device::open(args.renderer).map_err(Box::new)?,
    };
    let timing = pipeline::run(&job, device)?;
    Ok(RenderSummary {
        num_frames,
        selected: range,
        rendered: todo.len(),
        skipped,
        seconds: timing.seconds,
        gpu_wait_seconds: timing.gpu_wait_seconds,
        writer_wait_seconds: timing.writer_wait_seconds,
        encode_seconds: timing.encode_seconds,
    })
}

/// Renders `frames` (frame number and `pose.txt` text; `poses[frame - first_frame]` is a frame's
/// pose) of the configuration's scene into `dir` with the render command's loop and writer pool,
/// without lock or manifest (for `replica-ssg bench`, which writes into a temporary folder).
///
/// # Errors
/// [`RenderCommandError`] naming the file or frame involved.
pub(crate) fn run_frames(
    args: &RenderConfig,
    dir: &std::path::Path,
    frames: &[(usize, &str)],
    first_frame: usize,
    poses: &[schema::Pose],
) -> Result<pipeline::Timing, RenderCommandError> {
    let layout = DatasetLayout::detect(&args.dataset);
    let intrinsics = args.intrinsics();
    let info = SequenceInfo::new(intrinsics, first_frame + poses.len());
    let device = Device::open(args.renderer).map_err(Box::new)?;
    pipeline::run(
        &pipeline::Job {
            layout: &layout,
            scene: &args.scene,
            dir,
            intrinsics,
            depth_shift: info.depth_shift,
            color: args.color,
            jobs: args.jobs,
            discard: false,
            frames,
            first_frame,
            poses,
        },
        device,
    )
}

/// `RenderSettings::renderer` of frames drawn on `device`.
fn renderer_name(device: &Device) -> &'static str {
    if device.is_cpu() {
        schema::render_manifest::RENDERER_CPU
    } else {
        schema::render_manifest::RENDERER_GPU
    }
}

/// The manifest a render of `args` records, but for the renderer (`None`): the colour source
/// resolved (`auto` is PTex when the scene has its textures).
pub(crate) fn expected_settings(
    args: &RenderConfig,
    layout: &DatasetLayout,
    num_frames: usize,
    trajectory_hash: String,
) -> RenderSettings {
    let intrinsics = args.intrinsics();
    let color = match args.color {
        ColorMode::Auto
            if renderer::ptex::PtexScene::is_available(&layout.scene_dir(&args.scene)) =>
        {
            "ptex"
        }
        ColorMode::Auto | ColorMode::Vertex => "vertex",
        ColorMode::Ptex => "ptex",
    };
    RenderSettings {
        format: schema::render_manifest::FORMAT.to_owned(),
        version: schema::render_manifest::VERSION,
        toolkit_version: env!("CARGO_PKG_VERSION").to_owned(),
        width: intrinsics.width,
        height: intrinsics.height,
        hfov: args.hfov,
        fps: args.fps,
        seconds: args
            .seconds
            .unwrap_or_else(|| published_seconds(&args.scene)),
        num_frames,
        color: color.to_owned(),
        jitter: args.jitter,
        trajectory_hash,
        renderer: None,
    }
}

/// Renders one scene as `args` says and prints what it did.
///
/// # Errors
/// Any [`RenderCommandError`].
pub fn run(args: &RenderConfig) -> anyhow::Result<()> {
    let summary = render(args)?;
    print_summary(args, &summary)
}

/// Prints the line of one scene's run.
pub(crate) fn print_summary(args: &RenderConfig, summary: &RenderSummary) -> anyhow::Result<()> {
    let mut out = crate::config::stdout();
    let layout = DatasetLayout::detect(&args.dataset);
    let dir = layout.sequence_dir(&args.scene);
    if args.poses_only {
        writeln!(
            out,
            "{}: wrote _info.txt ({} frames) and {} pose.txt files (frames {}..{}) to {}",
            args.scene,
            summary.num_frames,
            summary.rendered,
            summary.selected.start,
            summary.selected.end,
            dir.display()
        )?;
    } else {
        writeln!(
            out,
            "{}: frames {}..{} of {}: rendered {}, skipped {} complete; {:.1} s, {:.2} frames/s \
             (render thread waited {:.1} s for the GPU, {:.1} s for the writers; encoding took \
             {:.1} ms per frame on one thread){}",
            args.scene,
            summary.selected.start,
            summary.selected.end,
            summary.num_frames,
            summary.rendered,
            summary.skipped,
            summary.seconds,
            summary.frames_per_second(),
            summary.gpu_wait_seconds,
            summary.writer_wait_seconds,
            if summary.rendered > 0 {
                summary.encode_seconds * 1000.0 / summary.rendered as f64
            } else {
                0.0
            },
            if args.discard {
                "; --discard: nothing written"
            } else {
                ""
            }
        )?;
    }
    out.flush()?;
    Ok(())
}
