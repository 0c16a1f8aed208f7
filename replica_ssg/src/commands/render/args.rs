//! The arguments of `replica-ssg render` (`RenderArgs`, clap) and the validated settings of
//! one scene's render (`RenderConfig`), with the defaults they share.

use std::path::PathBuf;

use renderer::backend::RendererChoice;
use schema::Intrinsics;

use super::{DEFAULT_SHARD_CHUNK, FrameRange, ShardSpec};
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
