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

mod args;
pub mod batch;
pub mod encode;
mod error;
pub mod frames;
pub mod guard;
pub(crate) mod pipeline;
mod scene;
pub mod shard;
pub mod verify;

pub use args::{
    ColorArg, ColorMode, DEFAULT_FPS, DEFAULT_HEIGHT, DEFAULT_HFOV, DEFAULT_WIDTH, MAX_IMAGE_SIDE,
    RenderArgs, RenderConfig, RendererArg,
};
pub use batch::RenderCommandConfig;
pub use error::RenderCommandError;
pub use frames::FrameRange;
pub use scene::{RenderSummary, plan_trajectory, render, run};
pub(crate) use scene::{expected_settings, plan, print_summary, run_frames};
pub use shard::{DEFAULT_SHARD_CHUNK, ShardSpec};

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
