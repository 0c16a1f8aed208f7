//! Errors of the renderers: the GPU one (`renderer::gpu`) and the CPU rasteriser
//! ([`crate::raster`]).

use crate::CpuMesh;

/// Errors of the renderers (GPU and CPU).
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No wgpu adapter was found.
    #[error(
        "no GPU adapter found ({detail}); for a CPU Vulkan driver run `apt-get install mesa-vulkan-drivers libvulkan1` \
         (then e.g. WGPU_BACKEND=vulkan VK_ICD_FILENAMES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json)"
    )]
    NoAdapter {
        /// What wgpu reported.
        detail: String,
    },
    /// The adapter refused to create a device.
    #[error("adapter {adapter:?} could not create a device: {detail}")]
    RequestDevice {
        /// Adapter name.
        adapter: String,
        /// What wgpu reported.
        detail: String,
    },
    /// A camera view is unusable.
    #[error("invalid camera view: {problem}")]
    InvalidView {
        /// What is wrong.
        problem: String,
    },
    /// Width or height is zero or above the adapter's texture limit.
    #[error("image size {width} x {height} is not in 1..={max} on adapter {adapter:?}")]
    ImageSize {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// `max_texture_dimension_2d`.
        max: u32,
        /// Adapter name.
        adapter: String,
    },
    /// The view's intrinsics do not match the renderer's resolution.
    #[error(
        "intrinsics are {width} x {height}, the frame renderer is {renderer_width} x {renderer_height}"
    )]
    SizeMismatch {
        /// Intrinsics width.
        width: u32,
        /// Intrinsics height.
        height: u32,
        /// Renderer width.
        renderer_width: u32,
        /// Renderer height.
        renderer_height: u32,
    },
    /// RGB was requested from a scene uploaded without a colour source.
    #[error("RGB requested but the scene was uploaded with ColorSource::None")]
    NoColorSource,
    /// A mesh refers to a vertex that does not exist, or its per-triangle arrays differ in length.
    #[error("{mesh} mesh, triangle {triangle}: {problem}")]
    Mesh {
        /// Which mesh ("semantic" or "colour").
        mesh: &'static str,
        /// Triangle index.
        triangle: usize,
        /// What is wrong.
        problem: String,
    },
    /// Data does not fit the adapter's limits even after splitting.
    #[error("{what} needs {needed}, adapter {adapter:?} allows {limit}")]
    Limit {
        /// What was being uploaded.
        what: String,
        /// What it needs.
        needed: u64,
        /// The limit.
        limit: u64,
        /// Adapter name.
        adapter: String,
    },
    /// wgpu reported an error (out of memory, validation) while uploading or rendering.
    #[error("wgpu error on adapter {adapter:?} while {action}: {detail}")]
    Wgpu {
        /// What was being done.
        action: &'static str,
        /// The error.
        detail: String,
        /// Adapter name.
        adapter: String,
    },
    /// Waiting for the GPU or mapping a readback buffer failed.
    #[error("readback failed on adapter {adapter:?}: {detail}")]
    Readback {
        /// What failed.
        detail: String,
        /// Adapter name.
        adapter: String,
    },
    /// All readback slots hold frames not yet finished.
    #[error(
        "all {num_slots} readback slots are in flight: finish a frame before submitting another"
    )]
    RingFull {
        /// Number of slots.
        num_slots: usize,
    },
    /// A ticket was finished twice or belongs to another frame renderer.
    #[error("frame ticket {ticket} is not in flight in this frame renderer")]
    UnknownTicket {
        /// The ticket's frame number.
        ticket: u64,
    },
}

/// Checks that a renderer of `width x height` images can be made on `adapter`, whose largest
/// image side is `max`.
///
/// # Errors
/// [`RenderError::ImageSize`] when a side is 0 or above `max`.
pub(crate) fn check_image_size(
    width: u32,
    height: u32,
    max: u32,
    adapter: &str,
) -> Result<(), RenderError> {
    if width == 0 || height == 0 || width > max || height > max {
        return Err(RenderError::ImageSize {
            width,
            height,
            max,
            adapter: adapter.to_owned(),
        });
    }
    Ok(())
}

/// Checks that a mesh can be rendered: per-triangle ids (when `need_ids`) and per-vertex colours
/// (when `need_colors`) of the right length, vertex indices in range.
pub(crate) fn check_mesh(
    mesh: &CpuMesh,
    name: &'static str,
    need_ids: bool,
    need_colors: bool,
) -> Result<(), RenderError> {
    let mesh_error = |triangle: usize, problem: String| RenderError::Mesh {
        mesh: name,
        triangle,
        problem,
    };
    if need_ids && mesh.triangle_instance_ids.len() != mesh.triangles.len() {
        return Err(mesh_error(
            mesh.triangle_instance_ids.len().min(mesh.triangles.len()),
            format!(
                "{} instance ids for {} triangles",
                mesh.triangle_instance_ids.len(),
                mesh.triangles.len()
            ),
        ));
    }
    if need_colors && mesh.colors.len() != mesh.positions.len() {
        return Err(mesh_error(
            0,
            format!(
                "{} colours for {} vertices",
                mesh.colors.len(),
                mesh.positions.len()
            ),
        ));
    }
    let num_vertices = mesh.positions.len();
    for (triangle, corners) in mesh.triangles.iter().enumerate() {
        if let Some(index) = corners.iter().find(|&&i| i as usize >= num_vertices) {
            return Err(mesh_error(
                triangle,
                format!("vertex index {index} out of bounds for {num_vertices} vertices"),
            ));
        }
    }
    Ok(())
}
