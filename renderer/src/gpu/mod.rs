//! Headless wgpu rendering of RGB, z-depth and instance-id images (the only module naming wgpu).
//!
//! # Usage
//! ```no_run
//! use renderer::gpu::{CameraView, ColorSource, FrameRenderer, GpuContext, Outputs, SceneGpu};
//! # fn demo(semantic: &renderer::CpuMesh, color: &renderer::CpuMesh, view: &CameraView)
//! #     -> Result<(), renderer::gpu::RenderError> {
//! let ctx = GpuContext::new_headless()?;
//! let scene = SceneGpu::upload(&ctx, semantic, ColorSource::VertexColors(color))?;
//! let mut frames = FrameRenderer::new(&ctx, view.intrinsics.width, view.intrinsics.height)?;
//! let frame = frames.render(&ctx, &scene, view, Outputs::ALL)?;
//! assert_eq!(frame.depth_meters.len(), (frame.width * frame.height) as usize);
//! # Ok(()) }
//! ```
//! For throughput, [`FrameRenderer::submit`] queues a frame and [`FrameRenderer::finish`] reads
//! it back later, so the GPU renders frame N+1 while frame N is copied out (a ring of
//! [`FrameRenderer::num_slots`] readback buffers).
//!
//! # Conventions
//! - Camera: OpenCV pinhole (x right, y down, z forward), `world_from_camera` in the Replica
//!   world (z up). Pixels use continuous coordinates: pixel `(i, j)` spans `[i, i+1] x [j, j+1]`
//!   and is sampled at its centre `(i + 0.5, j + 0.5)`; a camera point `(x, y, z)` lands at
//!   `u = fx x / z + cx`, `v = fy y / z + cy`. At 960 x 540 and 90 degrees, fx = fy = 480,
//!   cx = 480, cy = 270.
//! - Depth is the z coordinate in the camera (not the ray length), in metres, f32, written from
//!   an interpolated varying into an `R32Float` target; 0 where nothing is hit. Visibility uses a
//!   reverse-z `Depth32Float` buffer; geometry outside `[near, far]` is clipped.
//! - Instance ids are written flat into `R32Uint` (no MSAA, blending or filtering); 0 = nothing.
//! - RGB is written into `Rgba8Unorm` (not sRGB), alpha dropped on readback. Culling is off.
//! - Depth and instance ids come from the semantic mesh; colour from a separate pass over the
//!   colour mesh ([`ColorSource`]), with its own depth test, so the two meshes never mix.
//!
//! # Large meshes
//! Triangles (and PTex quads) are sorted in Morton order of their centroids and cut into ranges
//! of 4096 with a bounding box; ranges entirely outside the view frustum are not drawn.
//! Triangle meshes are indexed with 16-byte vertices (position + instance id or RGBA8) shared
//! by (vertex, attribute) within a buffer, so every corner of a triangle carries the triangle's
//! own id; PTex quads get 4 vertices each (position + face id). Vertex buffers are split to stay
//! within [`UploadOptions::max_buffer_bytes`] and `max_buffer_size`; PTex atlases are re-packed
//! into `Rgba16Float` array textures within `max_texture_dimension_2d` and
//! `max_texture_array_layers`; adjacency tables are storage buffers (one per sub-mesh).
//!
//! # Testing
//! `cargo test -p renderer --test integration gpu_render::` runs on any adapter and prefers a CPU one
//! (lavapipe: `apt-get install mesa-vulkan-drivers libvulkan1`; force it with
//! `WGPU_BACKEND=vulkan VK_ICD_FILENAMES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json`). Without
//! an adapter the tests fail with that hint. `--test integration gpu_shaders::` validates the WGSL with naga
//! and needs no GPU. `cargo bench -p renderer --bench bench_render` measures fps at 960 x 540
//! (`RENDER_BENCH_SCENE=<scene dir>` for a scene on disk).

mod camera;
mod context;
mod frame_renderer;
mod pipelines;
mod readback;
mod scene;
mod targets;

pub use crate::error::RenderError;
pub use crate::view::{CameraView, ColorSource, Outputs};
pub use camera::CameraUniform;
pub use context::{AdapterPreference, GpuContext};
pub use frame_renderer::{FrameRenderer, FrameTicket, PixelSample};
pub use scene::{SceneGpu, UploadOptions};

/// The WGSL sources of the renderer, by file name (for validation and debugging).
pub const SHADER_SOURCES: [(&str, &str); 3] = [
    ("semantic.wgsl", include_str!("../shader/semantic.wgsl")),
    (
        "vertex_color.wgsl",
        include_str!("../shader/vertex_color.wgsl"),
    ),
    ("ptex.wgsl", include_str!("../shader/ptex.wgsl")),
];

#[cfg(test)]
mod tests {
    #[test]
    fn missing_adapter_error_says_how_to_install_one() {
        let message = super::RenderError::NoAdapter {
            detail: "wgpu enumerated no adapters".to_owned(),
        }
        .to_string();
        assert!(
            message.contains("apt-get install mesa-vulkan-drivers"),
            "{message}"
        );
    }
}
