//! Replica mesh loading (CPU), camera trajectories (CPU) and headless rendering of RGB, depth and
//! instance images (wgpu, behind the default `gpu` feature).
#![warn(missing_docs)]

pub mod boxes;
pub mod environment;
pub mod frame;
#[cfg(feature = "gpu")]
pub mod gpu;
pub mod mesh;
pub mod overlay;
pub mod ptex;
pub mod raycast;
pub mod trajectory;

pub use frame::RenderedFrame;
pub use mesh::CpuMesh;

/// Re-exports of the GPU crates, so that callers (the annotator) use the same versions.
#[cfg(feature = "gpu")]
pub mod external {
    pub use wgpu;
}
