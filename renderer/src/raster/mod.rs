//! A CPU renderer of the same images as `renderer::gpu` (no wgpu; multithreaded with rayon):
//! RGB (vertex colours or PTex), z-depth and instance ids, for machines whose only Vulkan device
//! is a CPU driver (lavapipe), or none.
//!
//! # Usage
//! ```
//! use renderer::raster::{CpuRenderer, CpuScene};
//! use renderer::{CameraView, ColorSource, Outputs};
//! # fn demo(semantic: &renderer::CpuMesh, view: &CameraView) -> Result<(), renderer::RenderError> {
//! let scene = CpuScene::new(semantic, ColorSource::VertexColors(semantic))?;
//! let mut renderer = CpuRenderer::new(view.intrinsics.width, view.intrinsics.height)?;
//! let frame = renderer.render(&scene, view, Outputs::ALL)?;
//! assert_eq!(frame.depth_meters.len(), (frame.width * frame.height) as usize);
//! # Ok(()) }
//! ```
//!
//! # How it works, and how it matches the GPU path
//! (`docs/cpu-renderer.md` has the details and where the time goes.)
//! - At load, every mesh is cut into clusters of 512 triangles in the GPU path's Morton order
//!   ([`crate::spatial::spatial_order`]), each with its own vertices and bounding box; PTex
//!   quads become triangles (v0, v1, v2) and (v0, v2, v3) with the corner uvs of `ptex.wgsl`.
//!   When the colour mesh is made of the semantic mesh's triangles (twins: the same corner
//!   positions in the same order), one pass renders both.
//! - Per frame, clusters outside the view frustum are skipped; the vertices of the others are
//!   transformed with the same f32 `clip_from_world` as the vertex shader, snapped to 1/256
//!   pixel (as lavapipe does) and their triangles set up (fixed-point edges, the plane of 1 / z),
//!   in parallel jobs of consecutive clusters. Triangles reaching behind the near plane or far
//!   outside the image are clipped first. A triangle whose pixel box is at most 2 x 2 pixels is
//!   resolved into the fragments of the centres it covers; larger ones are binned into bands of
//!   16 rows.
//! - Per band, in parallel: coverage at pixel centres `(i + 1/2, j + 1/2)` with Vulkan's top-left
//!   rule (both faces, no culling), and a depth test that keeps the greatest 1 / z and of those
//!   the earliest drawn triangle: what the GPU's strict "greater" test on its reverse-z buffer
//!   keeps when it draws in its order, whatever order the fragments come in. Pixels beyond the
//!   far plane are dropped. The semantic mesh gives depth (`1 / (1 / z)`, the camera z; 0 where
//!   nothing is hit) and the instance id of the nearest triangle; the colour mesh has its own
//!   pass and depth test (or shares the semantic pass as a twin), then each pixel is shaded once
//!   from its nearest triangle (perspective-correct barycentrics): vertex colours, or the PTex
//!   fetch and tone mapping of `ptex.wgsl`. The background is black, depth 0, id 0.

mod clusters;
mod rasterize;
mod setup;
mod shade;
#[cfg(test)]
mod tests;

use rayon::prelude::*;

use crate::error::{check_image_size, check_mesh};
use crate::ptex::ToneMapping;
use crate::{CameraView, ColorSource, CpuMesh, Outputs, RenderError, RenderedFrame};
use clusters::{ClusterMesh, TwinOrder};
use rasterize::{Single, Twins, rasterize_band};
use setup::{BAND_ROWS, JobBins, Projection, ScreenVertex, Target};
use shade::{CpuColor, PtexTexels, Shading};

/// The name the CPU renderer reports where the GPU path names its adapter.
pub const CPU_RENDERER_NAME: &str = "CPU rasteriser (renderer::raster)";

/// Largest image side of the CPU renderer, pixels.
pub const MAX_IMAGE_SIDE: u32 = 16384;

/// Padding of cluster boxes for the f32 rounding of vertices, metres (as the GPU path).
const CULL_PADDING: f64 = 1e-3;

/// A scene prepared for the CPU renderer: the semantic mesh (depth, instance ids) and a colour
/// source, cut into clusters.
#[derive(Debug)]
pub struct CpuScene {
    semantic: ClusterMesh,
    color: CpuColor,
    /// When the colour mesh is made of the semantic mesh's triangles (the same corner
    /// positions in the same order, as in scenes whose `mesh.ply` and `mesh_semantic.ply` hold
    /// one geometry): one pass renders both.
    twins: Option<TwinOrder>,
    num_semantic_triangles: usize,
}

impl CpuScene {
    /// Prepares a scene with habitat's tone mapping for PTex.
    ///
    /// # Errors
    /// [`RenderError::Mesh`] for inconsistent meshes.
    pub fn new(semantic: &CpuMesh, color: ColorSource<'_>) -> Result<Self, RenderError> {
        Self::with_tone_mapping(semantic, color, ToneMapping::HABITAT)
    }

    /// Prepares a scene; `tone` maps PTex texels (as `UploadOptions::tone_mapping` on the GPU).
    ///
    /// # Errors
    /// [`RenderError::Mesh`] for inconsistent meshes.
    pub fn with_tone_mapping(
        semantic: &CpuMesh,
        color: ColorSource<'_>,
        tone: ToneMapping,
    ) -> Result<Self, RenderError> {
        check_mesh(semantic, "semantic", true, false)?;
        if let ColorSource::VertexColors(mesh) = color {
            check_mesh(mesh, "colour", false, true)?;
        }
        let semantic_clusters =
            ClusterMesh::from_triangles(&semantic.positions, &semantic.triangles, None, |t| {
                semantic.triangle_instance_ids[t as usize]
            });
        let color = match color {
            ColorSource::None => CpuColor::None,
            ColorSource::VertexColors(mesh) => CpuColor::Vertex(ClusterMesh::from_triangles(
                &mesh.positions,
                &mesh.triangles,
                Some(&mesh.colors),
                |t| t,
            )),
            ColorSource::Ptex(ptex) => {
                // Quads by sub-mesh, each in Morton order of the centroids: the GPU's order.
                let mut order = Vec::with_capacity(2 * ptex.quads.len());
                for sub in &ptex.sub_meshes {
                    for j in ptex.drawing_order(sub) {
                        let quad = sub.faces[j as usize];
                        order.extend([2 * quad, 2 * quad + 1]);
                    }
                }
                let mesh = ClusterMesh::build(
                    &ptex.positions,
                    None,
                    &order,
                    |t| {
                        let [a, b, c, d] = ptex.quads[(t / 2) as usize];
                        if t % 2 == 0 { [a, b, c] } else { [a, c, d] }
                    },
                    |t| t,
                );
                CpuColor::Ptex(mesh, Box::new(PtexTexels::new(ptex, tone)))
            }
        };
        let twins = match &color {
            CpuColor::None => None,
            CpuColor::Vertex(mesh) | CpuColor::Ptex(mesh, _) => {
                TwinOrder::find(&semantic_clusters, mesh)
            }
        };
        Ok(Self {
            semantic: semantic_clusters,
            color,
            twins,
            num_semantic_triangles: semantic.triangles.len(),
        })
    }

    /// Whether the scene can render RGB.
    #[must_use]
    pub fn has_color(&self) -> bool {
        !matches!(self.color, CpuColor::None)
    }

    /// Number of semantic triangles.
    #[must_use]
    pub fn num_semantic_triangles(&self) -> usize {
        self.num_semantic_triangles
    }

    /// Whether the colour mesh has the semantic mesh's triangles, so that RGB, depth and ids
    /// render in one pass.
    #[must_use]
    pub fn has_twin_meshes(&self) -> bool {
        self.twins.is_some()
    }

    /// Number of culling clusters of the semantic mesh.
    #[must_use]
    pub fn num_semantic_clusters(&self) -> usize {
        self.semantic.clusters.len()
    }

    /// The same scene rendered without the one-pass path for twin meshes (to compare both).
    #[cfg(test)]
    pub(crate) fn without_twins(mut self) -> Self {
        self.twins = None;
        self
    }

    fn color_mesh(&self) -> Option<&ClusterMesh> {
        match &self.color {
            CpuColor::None => None,
            CpuColor::Vertex(mesh) | CpuColor::Ptex(mesh, _) => Some(mesh),
        }
    }
}

/// Per-frame state of one mesh: its screen vertices, visible clusters and bins (reused).
#[derive(Debug, Default)]
struct PassState {
    screen: Vec<ScreenVertex>,
    visible: Vec<bool>,
    bins: Vec<JobBins>,
}

impl PassState {
    /// Culls and bins `mesh` for one view.
    fn bin(
        &mut self,
        mesh: &ClusterMesh,
        view: &CameraView,
        projection: &Projection,
        num_bands: usize,
        twins: Option<&[u32]>,
    ) {
        let planes = view.frustum_planes();
        self.visible.clear();
        self.visible.extend(
            mesh.clusters
                .iter()
                .map(|c| !crate::view::box_outside(&planes, c.min, c.max, CULL_PADDING)),
        );
        self.screen
            .resize(mesh.positions.len(), ScreenVertex::default());
        self.bins.resize_with(mesh.jobs.len(), JobBins::default);
        let mut slices = Vec::with_capacity(mesh.jobs.len());
        let mut rest = self.screen.as_mut_slice();
        for (_, vertices) in &mesh.jobs {
            let (slice, tail) = rest.split_at_mut(vertices.len());
            slices.push(slice);
            rest = tail;
        }
        let target = Target {
            width: view.intrinsics.width,
            height: view.intrinsics.height,
            inv_far: projection.inv_far,
        };
        let visible = &self.visible;
        slices
            .into_par_iter()
            .zip(self.bins.par_iter_mut())
            .enumerate()
            .for_each(|(job, (screen, bins))| {
                bins.clear(num_bands);
                setup::bin_job(mesh, job, visible, screen, bins, projection, target, twins);
            });
    }
}

/// Renders views of a [`CpuScene`] at one resolution, reusing its buffers across frames.
#[derive(Debug)]
pub struct CpuRenderer {
    width: u32,
    height: u32,
    semantic: PassState,
    color: PassState,
    color_inv_w: Vec<f32>,
    color_triangle: Vec<u32>,
}

impl CpuRenderer {
    /// A renderer of `width x height` images.
    ///
    /// # Errors
    /// [`RenderError::ImageSize`] when a side is 0 or above [`MAX_IMAGE_SIDE`].
    pub fn new(width: u32, height: u32) -> Result<Self, RenderError> {
        check_image_size(width, height, MAX_IMAGE_SIDE, CPU_RENDERER_NAME)?;
        Ok(Self {
            width,
            height,
            semantic: PassState::default(),
            color: PassState::default(),
            color_inv_w: Vec::new(),
            color_triangle: Vec::new(),
        })
    }

    /// Image width in pixels.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Image height in pixels.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Renders one view.
    ///
    /// # Errors
    /// As [`CpuRenderer::render_into`].
    pub fn render(
        &mut self,
        scene: &CpuScene,
        view: &CameraView,
        outputs: Outputs,
    ) -> Result<RenderedFrame, RenderError> {
        let mut frame = RenderedFrame::default();
        self.render_into(scene, view, outputs, &mut frame)?;
        Ok(frame)
    }

    /// Renders one view into `frame`, reusing its allocations.
    ///
    /// # Errors
    /// [`RenderError::SizeMismatch`], [`RenderError::InvalidView`], or
    /// [`RenderError::NoColorSource`] when RGB is requested from a scene without colour.
    pub fn render_into(
        &mut self,
        scene: &CpuScene,
        view: &CameraView,
        outputs: Outputs,
        frame: &mut RenderedFrame,
    ) -> Result<(), RenderError> {
        view.check_for(self.width, self.height)?;
        let color_mesh = if outputs.rgb {
            Some(scene.color_mesh().ok_or(RenderError::NoColorSource)?)
        } else {
            None
        };
        let width = self.width as usize;
        let num_pixels = width * self.height as usize;
        let num_bands = (self.height as usize).div_ceil(BAND_ROWS);
        let camera_from_world = view.world_from_camera.world_from_camera().inverse();
        let projection = Projection {
            clip_from_world: (view.clip_from_camera() * camera_from_world).as_mat4(),
            width: self.width as f32,
            height: self.height as f32,
            near: view.near_meters,
            inv_far: 1.0 / view.far_meters,
        };
        // Twin meshes render in one pass (RGB only: depth and ids need the semantic mesh alone).
        let twins = scene.twins.as_ref().filter(|_| color_mesh.is_some());
        self.semantic.bin(
            &scene.semantic,
            view,
            &projection,
            num_bands,
            twins.map(|t| &t.color_of_semantic[..]),
        );
        if let (Some(mesh), None) = (color_mesh, twins) {
            self.color.bin(mesh, view, &projection, num_bands, None);
        }

        frame.width = self.width;
        frame.height = self.height;
        reset(&mut frame.depth_meters, num_pixels, 0.0);
        reset(&mut frame.instance_ids, num_pixels, 0);
        let with_rgb = color_mesh.is_some();
        let color_pixels = if with_rgb { num_pixels } else { 0 };
        reset(&mut frame.rgb, 3 * color_pixels, 0);
        reset(&mut self.color_inv_w, color_pixels, 0.0);
        reset(&mut self.color_triangle, color_pixels, 0);

        let band_len = BAND_ROWS * width;
        let semantic_bins = &self.semantic.bins;
        let semantic_payload = &scene.semantic.payload[..];
        let inv_far = projection.inv_far;
        let semantic_bands = frame
            .depth_meters
            .par_chunks_mut(band_len)
            .zip(frame.instance_ids.par_chunks_mut(band_len))
            .enumerate();
        if !with_rgb {
            semantic_bands.for_each(|(band, (depth, ids))| {
                let first_row = band * BAND_ROWS;
                let size = (width, depth.len() / width);
                let mut pixels = Single {
                    inv_w: &mut *depth,
                    ids: &mut *ids,
                };
                rasterize_band(semantic_bins, band, first_row, size, inv_far, &mut pixels);
                finish_semantic(semantic_payload, depth, ids);
            });
            return Ok(());
        }
        let color_bins = &self.color.bins;
        let shading = Shading {
            color: &scene.color,
            width,
            semantic_screen: &self.semantic.screen,
            color_screen: &self.color.screen,
            semantic_triangles: &scene.semantic.triangles,
        };
        let color_bands = frame
            .rgb
            .par_chunks_mut(3 * band_len)
            .zip(self.color_inv_w.par_chunks_mut(band_len))
            .zip(self.color_triangle.par_chunks_mut(band_len));
        semantic_bands.zip(color_bands).for_each(
            |((band, (depth, ids)), ((rgb, inv_w), triangles))| {
                let first_row = band * BAND_ROWS;
                let size = (width, depth.len() / width);
                if let Some(twins) = twins {
                    let mut pixels = Twins {
                        inv_w: &mut *depth,
                        ids: &mut *ids,
                        seconds: &mut *triangles,
                    };
                    rasterize_band(semantic_bins, band, first_row, size, inv_far, &mut pixels);
                    shading.band(first_row, depth, triangles, Some(twins), rgb);
                } else {
                    let mut pixels = Single {
                        inv_w: &mut *depth,
                        ids: &mut *ids,
                    };
                    rasterize_band(semantic_bins, band, first_row, size, inv_far, &mut pixels);
                    let mut pixels = Single {
                        inv_w: &mut *inv_w,
                        ids: &mut *triangles,
                    };
                    rasterize_band(color_bins, band, first_row, size, inv_far, &mut pixels);
                    shading.band(first_row, inv_w, triangles, None, rgb);
                }
                finish_semantic(semantic_payload, depth, ids);
            },
        );
        Ok(())
    }
}

/// Turns the semantic pass's winners into outputs: 1 / w into z-depth and the drawing order
/// into the triangle's `payload` (instance id) where a triangle was hit.
fn finish_semantic(payload: &[u32], depth: &mut [f32], ids: &mut [u32]) {
    for (d, id) in depth.iter_mut().zip(ids.iter_mut()) {
        if *d > 0.0 {
            *d = 1.0 / *d;
            *id = payload[*id as usize];
        }
    }
}

/// Sets `buffer` to `len` copies of `value`, reusing its allocation.
fn reset<T: Copy>(buffer: &mut Vec<T>, len: usize, value: T) {
    buffer.clear();
    buffer.resize(len, value);
}
