//! Replica mesh loading (CPU), camera trajectories (CPU) and headless rendering of RGB, depth and
//! instance images (wgpu, behind the default `gpu` feature).
#![warn(missing_docs)]

pub mod backend;
pub mod boxes;
pub mod environment;
pub mod error;
pub mod frame;
#[cfg(feature = "gpu")]
pub mod gpu;
pub mod mesh;
pub mod overlay;
pub mod ptex;
pub mod raster;
pub mod raycast;
pub mod spatial;
pub mod trajectory;
pub mod view;

pub use error::RenderError;
pub use frame::RenderedFrame;
pub use mesh::CpuMesh;
pub use view::{CameraView, ColorSource, Outputs};

/// Re-exports of the GPU crates, so that callers (the annotator) use the same versions.
#[cfg(feature = "gpu")]
pub mod external {
    pub use wgpu;
}
