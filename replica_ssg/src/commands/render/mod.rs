//! `replica-ssg render`: renders a scene's sequence along its `trajectories.json` keyframes into
//! `data/<scene>/sequence/`, exactly in the published layout (docs/replicassg-formats.md):
//! `_info.txt`, and per frame `color.jpg`, `depth.pgm`, `depth.jpg`, `pose.txt`, `bb.txt`, plus
//! `instance.png` (16-bit instance ids, which the published tools never wrote).
//!
//! The poses are those of the published `extract_path.py` ([`renderer::trajectory`]).
//! Rendering runs on the GPU thread while a pool of workers encodes and writes (fed by a bounded
//! channel); every file is written under a temporary name and renamed; a run started again skips
//! the frames already complete ([`encode::is_complete`]) and never leaves a truncated file.
//!
//! Over a whole dataset (`--all-scenes`) or a job array's share of it (`--shard I/N`,
//! [`shard`]), the command runs [`render`] scene after scene ([`batch`]); `--verify` checks a
//! rendered dataset without rendering ([`verify`]).

pub mod batch;
pub mod encode;
pub mod frames;
pub mod guard;
pub(crate) mod pipeline;
pub mod shard;
pub mod verify;

use std::io::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use renderer::backend::{Device, RendererChoice};
use renderer::trajectory::{Keyframe, Trajectory, TrajectoryOptions, published_seconds};
use schema::Intrinsics;
use schema::layout::DatasetLayout;
use schema::render_manifest::{FrameLog, RenderSettings};
use schema::sequence::{SequenceInfo, pose_txt};
use schema::trajectories::Trajectories;

pub use batch::RenderCommandConfig;
pub use frames::FrameRange;
pub use shard::{DEFAULT_SHARD_CHUNK, ShardSpec};

use crate::config::ConfigError;

/// Where the colour image comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColorMode {
    /// PTex textures when the scene has them (`textures/`, `habitat/sorted_faces.bin`), else the
    /// vertex colours of `mesh.ply`.
    Auto,
    /// PTex textures (an error when missing).
    Ptex,
    /// Vertex colours of `mesh.ply`.
    Vertex,
}

/// `--color`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ColorArg {
    /// PTex textures when the scene has them (`textures/`, `habitat/sorted_faces.bin`), else the
    /// vertex colours of `mesh.ply`.
    #[value(name = "auto")]
    Auto,
    /// PTex textures (an error when missing).
    #[value(name = "ptex")]
    Ptex,
    /// Vertex colours of `mesh.ply`.
    #[value(name = "vertex")]
    Vertex,
}

impl From<ColorArg> for ColorMode {
    fn from(color: ColorArg) -> Self {
        match color {
            ColorArg::Auto => Self::Auto,
            ColorArg::Ptex => Self::Ptex,
            ColorArg::Vertex => Self::Vertex,
        }
    }
}

/// `--renderer`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum RendererArg {
    /// The CPU rasteriser when the only wgpu adapter is a CPU device (lavapipe) or there is
    /// none, else the GPU.
    #[value(name = "auto")]
    Auto,
    /// The CPU rasteriser (`renderer::raster`): all cores, no Vulkan needed.
    #[value(name = "cpu")]
    Cpu,
    /// The GPU path (wgpu); an error without an adapter.
    #[value(name = "gpu")]
    Gpu,
}

impl From<RendererArg> for RendererChoice {
    fn from(arg: RendererArg) -> Self {
        match arg {
            RendererArg::Auto => Self::Auto,
            RendererArg::Cpu => Self::Cpu,
            RendererArg::Gpu => Self::Gpu,
        }
    }
}

/// Default of `--width` (the published sequences).
pub const DEFAULT_WIDTH: u32 = 960;
/// Default of `--height` (the published sequences).
pub const DEFAULT_HEIGHT: u32 = 540;
/// Default of `--hfov`, degrees (the published sequences).
pub const DEFAULT_HFOV: f64 = 90.0;
/// Default of `--fps` (the published sequences).
pub const DEFAULT_FPS: f64 = 60.0;
/// Largest `--width` and `--height`, pixels: the limit every reader of sequence images applies.
pub const MAX_IMAGE_SIDE: u32 = schema::sequence::MAX_IMAGE_SIDE;

/// Arguments of `replica-ssg render`.
#[derive(Clone, Debug, clap::Args)]
#[command(group(
    clap::ArgGroup::new("which_scenes")
        .args(["scene", "all_scenes", "shard", "verify"])
        .required(true)
        .multiple(true)
))]
pub struct RenderArgs {
    /// Dataset root (holding `ReplicaSSG/` and `data/`), or a folder holding the annotation files
    /// directly such as `replica_ssg/data`.
    #[arg(long)]
    pub dataset: PathBuf,
    /// Scene name (`data/<scene>/`, a key of `trajectories.json`). Without it, `--shard` and
    /// `--verify` cover every scene of the dataset (as `--all-scenes`).
    #[arg(long)]
    pub scene: Option<String>,
    /// Every scene of the dataset (the folders of `data/`, in name order), one after another.
    #[arg(long, conflicts_with = "scene")]
    pub all_scenes: bool,
    /// Render task I of a job array of N (0-based): a deterministic share of every (scene,
    /// frame chunk) pair of the dataset, or of `--scene`. `auto/N` takes I from
    /// SLURM_ARRAY_TASK_ID, JOB_COMPLETION_INDEX or AWS_BATCH_JOB_ARRAY_INDEX, the first one set
    /// (docs/cluster.md).
    #[arg(long, value_name = "I/N", conflicts_with = "frames")]
    pub shard: Option<ShardSpec>,
    /// Frames per chunk of `--shard`: shares start and end on multiples of it within a scene,
    /// and each share is within one chunk of an equal split.
    #[arg(long, default_value_t = DEFAULT_SHARD_CHUNK)]
    pub shard_chunk: usize,
    /// Render nothing: check that every frame of the scene(s) (or of the `--shard` share) is
    /// complete and consistent with the given settings, `_info.txt` and `_render.json`; exits
    /// non-zero with what is missing. No GPU needed.
    #[arg(long, conflicts_with_all = ["poses_only", "discard", "overwrite"])]
    pub verify: bool,
    /// With `--verify`: also read every file and compare its CRC-32 with the frame log's
    /// (finds a file changed in place to the same size; reads the whole dataset).
    #[arg(long, requires = "verify")]
    pub checksums: bool,
    /// Image width in pixels.
    #[arg(long, default_value_t = DEFAULT_WIDTH)]
    pub width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = DEFAULT_HEIGHT)]
    pub height: u32,
    /// Horizontal field of view in degrees.
    #[arg(long, default_value_t = DEFAULT_HFOV)]
    pub hfov: f64,
    /// Frames per second of the frame budget.
    #[arg(long, default_value_t = DEFAULT_FPS)]
    pub fps: f64,
    /// Sequence length in seconds [default: 60, 150 for apartment_0, as published].
    #[arg(long)]
    pub seconds: Option<f64>,
    /// Render only these frames of `--scene`: `A..B` (half-open), `A..`, `..B`, `A..=B` or `N`;
    /// the end is clamped to the sequence.
    #[arg(long, conflicts_with = "all_scenes")]
    pub frames: Option<FrameRange>,
    /// Write `_info.txt` and every `pose.txt` only: no rendering, no GPU.
    #[arg(long)]
    pub poses_only: bool,
    /// Leave out the Perlin jitter of the published camera path.
    #[arg(long)]
    pub no_jitter: bool,
    /// Render frames again even when complete, and accept a sequence folder whose `_info.txt`
    /// or `_render.json` records other settings (the renderer included).
    #[arg(long)]
    pub overwrite: bool,
    /// Colour source.
    #[arg(long, value_enum, default_value_t = ColorArg::Auto)]
    pub color: ColorArg,
    /// Renderer: `auto` (the CPU rasteriser when the only Vulkan device is a CPU driver or there
    /// is none, else the GPU), `cpu` or `gpu`. Depth and ids agree between them (see README);
    /// `_render.json` records which one drew, and a sequence is not mixed.
    #[arg(long, value_enum, default_value_t = RendererArg::Auto)]
    pub renderer: RendererArg,
    /// Encoding and writing threads [default: number of cores].
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Render and read back every frame but write no image (measures rendering alone).
    #[arg(long)]
    pub discard: bool,
    /// Read the keyframes from this file instead of the dataset's `ReplicaSSG/trajectories.json`.
    #[arg(long)]
    pub trajectories: Option<PathBuf>,
}

/// What `replica-ssg render` renders and how.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderConfig {
    /// Dataset root, or a folder holding the annotation files directly.
    pub dataset: PathBuf,
    /// Scene name (`data/<scene>/`, a key of `trajectories.json`).
    pub scene: String,
    /// Image width in pixels, `1..=MAX_IMAGE_SIDE`.
    pub width: u32,
    /// Image height in pixels, `1..=MAX_IMAGE_SIDE`.
    pub height: u32,
    /// Horizontal field of view in degrees, in (0, 180).
    pub hfov: f64,
    /// Frames per second of the frame budget.
    pub fps: f64,
    /// Sequence length in seconds; `None`: the published length of the scene.
    pub seconds: Option<f64>,
    /// The frames to render (the end is clamped to the sequence).
    pub frames: FrameRange,
    /// Write `_info.txt` and every `pose.txt` only.
    pub poses_only: bool,
    /// The Perlin jitter of the published camera path.
    pub jitter: bool,
    /// Render complete frames again and accept a folder written with other settings.
    pub overwrite: bool,
    /// Colour source.
    pub color: ColorMode,
    /// Which renderer draws the frames.
    pub renderer: RendererChoice,
    /// Encoding and writing threads; `None`: the number of cores.
    pub jobs: Option<usize>,
    /// Render and read back every frame but write no image.
    pub discard: bool,
    /// Keyframes file; `None`: the dataset's `ReplicaSSG/trajectories.json`.
    pub trajectories: Option<PathBuf>,
}

impl RenderConfig {
    /// The published settings (960 x 540, 90 degrees, 60 fps, 60 s or 150 s for apartment_0,
    /// jitter on, every frame) for `scene` of the dataset at `dataset`.
    #[must_use]
    pub fn new(dataset: impl Into<PathBuf>, scene: &str) -> Self {
        Self {
            dataset: dataset.into(),
            scene: scene.to_owned(),
            width: DEFAULT_WIDTH,
            height: DEFAULT_HEIGHT,
            hfov: DEFAULT_HFOV,
            fps: DEFAULT_FPS,
            seconds: None,
            frames: FrameRange::ALL,
            poses_only: false,
            jitter: true,
            overwrite: false,
            color: ColorMode::Auto,
            renderer: RendererChoice::Auto,
            jobs: None,
            discard: false,
            trajectories: None,
        }
    }

    /// Checks the scene name, the image size and the field of view.
    ///
    /// # Errors
    /// The first argument that is out of range.
    pub fn check(&self) -> Result<(), ConfigError> {
        if let Err(rule) = schema::layout::check_scene_name(&self.scene) {
            return Err(ConfigError::new(
                format!("--scene {:?}", self.scene),
                format!("a valid scene name ({rule})"),
            ));
        }
        self.check_settings()
    }

    /// Checks the image size and the field of view (everything [`RenderConfig::check`] checks
    /// but the scene name).
    ///
    /// # Errors
    /// The first argument that is out of range.
    pub fn check_settings(&self) -> Result<(), ConfigError> {
        let side = 1..=MAX_IMAGE_SIDE;
        if !side.contains(&self.width) || !side.contains(&self.height) {
            return Err(ConfigError::new(
                format!("--width {} --height {}", self.width, self.height),
                format!("1..={MAX_IMAGE_SIDE} pixels"),
            ));
        }
        if !(self.hfov > 0.0 && self.hfov < 180.0) {
            return Err(ConfigError::new(
                format!("--hfov {}", self.hfov),
                "degrees in (0, 180)",
            ));
        }
        Ok(())
    }

    /// The pinhole of `extract_path.py` for these settings; `from_hfov` gives the published
    /// `480.0` at 90 degrees.
    #[must_use]
    pub fn intrinsics(&self) -> Intrinsics {
        Intrinsics::from_hfov(self.width, self.height, self.hfov)
    }
}

impl RenderArgs {
    /// The per-scene settings of these arguments for `scene` (checked); for no scene (every
    /// scene of the dataset), with an empty `scene`.
    ///
    /// # Errors
    /// [`ConfigError`] for an argument out of range.
    pub(crate) fn settings_for(&self, scene: Option<&str>) -> Result<RenderConfig, ConfigError> {
        let config = RenderConfig {
            dataset: self.dataset.clone(),
            scene: scene.unwrap_or_default().to_owned(),
            width: self.width,
            height: self.height,
            hfov: self.hfov,
            fps: self.fps,
            seconds: self.seconds,
            frames: self.frames.unwrap_or(FrameRange::ALL),
            poses_only: self.poses_only,
            jitter: !self.no_jitter,
            overwrite: self.overwrite,
            color: self.color.into(),
            renderer: self.renderer.into(),
            jobs: self.jobs,
            discard: self.discard,
            trajectories: self.trajectories.clone(),
        };
        if scene.is_some() {
            config.check()?;
        } else {
            config.check_settings()?;
        }
        Ok(config)
    }
}

/// Errors of `replica-ssg render`.
#[derive(Debug, thiserror::Error)]
pub enum RenderCommandError {
    /// `trajectories.json` could not be read.
    #[error(transparent)]
    Schema(#[from] Box<schema::error::SchemaError>),
    /// The scene has no keyframes in `trajectories.json`.
    #[error("scene {scene:?} is not in {path:?} (it has: {available})")]
    UnknownScene {
        /// The scene asked for.
        scene: String,
        /// The trajectories file.
        path: PathBuf,
        /// The scenes it has.
        available: String,
    },
    /// The keyframes do not make a trajectory.
    #[error("trajectory of scene {scene:?} in {path:?}")]
    Trajectory {
        /// The scene.
        scene: String,
        /// The trajectories file.
        path: PathBuf,
        /// What is wrong.
        source: renderer::trajectory::TrajectoryError,
    },
    /// The camera path gives a pose that `pose.txt` cannot hold (not finite in float32).
    #[error(
        "the camera path of scene {scene:?} in {path:?} gives a non-finite pose at frame {frame} \
         (keyframe values too large for pose.txt's float32)"
    )]
    NonFinitePose {
        /// The scene.
        scene: String,
        /// The trajectories file.
        path: PathBuf,
        /// The first such frame.
        frame: usize,
    },
    /// A bad argument.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The frame range selects no frame of the sequence.
    #[error("{0}")]
    Frames(String),
    /// Another run holds the sequence folder, or its manifest records other settings
    /// (`guard.rs`).
    #[error("{0}")]
    Sequence(String),
    /// The sequence folder holds frames rendered with other settings.
    #[error(
        "{path:?} was written with other settings (size, field of view or frame count); \
         pass --overwrite to render over it, or choose another dataset root"
    )]
    SettingsChanged {
        /// The existing `_info.txt`.
        path: PathBuf,
    },
    /// A file could not be read or written.
    #[error("cannot write or read {path:?}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The IO error.
        source: std::io::Error,
    },
    /// A mesh could not be loaded.
    #[error("loading {path:?}")]
    Mesh {
        /// The mesh file.
        path: PathBuf,
        /// What went wrong.
        source: Box<renderer::mesh::MeshError>,
    },
    /// The PTex textures could not be loaded.
    #[error("loading the PTex textures of {path:?}")]
    Ptex {
        /// The scene folder.
        path: PathBuf,
        /// What went wrong.
        source: Box<renderer::ptex::PtexError>,
    },
    /// The renderer (GPU or CPU) failed.
    #[error("rendering")]
    Gpu(#[from] Box<renderer::RenderError>),
    /// An image could not be encoded.
    #[error("encoding {path:?}: {detail}")]
    Encode {
        /// The file being encoded.
        path: PathBuf,
        /// What went wrong.
        detail: String,
    },
    /// An instance id does not fit the 16-bit `instance.png`.
    #[error("{path:?}: instance id {id} does not fit a 16-bit PNG (at most 65535)")]
    InstanceIdTooLarge {
        /// The file being encoded.
        path: PathBuf,
        /// The id.
        id: u32,
    },
    /// A writer thread stopped unexpectedly.
    #[error("a writer thread stopped unexpectedly: {0}")]
    Worker(String),
    /// The dataset has no scene folder (`--all-scenes`, `--shard`, `--verify`).
    #[error("{path:?} holds no scene folder to render")]
    NoScenes {
        /// The dataset's `data/` folder.
        path: PathBuf,
    },
    /// `--verify` found frames missing or inconsistent (the list went to stdout).
    #[error("{0}")]
    Incomplete(String),
}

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
fn plan(args: &RenderConfig) -> Result<(Trajectory, String), RenderCommandError> {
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
fn expected_settings(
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

/// Runs `replica-ssg render`: renders the scenes and frames `config` asks for
/// ([`batch::run`]), or with `--verify` checks them ([`verify::run`]).
///
/// # Errors
/// Any [`RenderCommandError`]; for `--verify`, [`RenderCommandError::Incomplete`] when a frame
/// is missing or inconsistent.
pub fn run_command(config: &RenderCommandConfig) -> anyhow::Result<()> {
    if config.verify {
        verify::run(config)
    } else {
        batch::run(config)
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
fn print_summary(args: &RenderConfig, summary: &RenderSummary) -> anyhow::Result<()> {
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
