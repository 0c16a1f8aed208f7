//! The errors of `replica-ssg render`.

use std::path::PathBuf;

use crate::config::ConfigError;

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
