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
//!   quads become triangles (v0, v1, v2) and (v0, v2, v3) with the corner uvs of `ptex.wgsl`,
//!   and their tiles are copied in that drawing order with a ring of neighbour texels resolved
//!   through the adjacency (`texels.rs`), so that no pixel walks the adjacency. When the
//!   colour mesh is made of the semantic mesh's triangles (twins: the same corner positions in
//!   the same order), one pass renders both.
//! - Per frame, clusters outside the view frustum are skipped, and the meshlets (runs of 32
//!   triangles) of the others drawn in two phases: those that won pixels in the renderer's last
//!   frame, then the rest unless outside the frustum or certainly hidden behind the first
//!   phase's depth (`occlusion.rs`; the frame is the same bit for bit). The vertices of the
//!   clusters holding drawn meshlets are transformed (once per frame) with the same f32
//!   `clip_from_world` as the vertex shader, snapped to 1/256 pixel (as lavapipe does) and
//!   their triangles set up (fixed-point edges, the plane of 1 / z), in parallel jobs of
//!   consecutive clusters.
//!   Triangles reaching behind the near plane or far outside the image are clipped first. A
//!   triangle whose pixel box is at most 2 x 2 pixels is resolved into the fragments of the
//!   centres it covers; larger ones are binned into bands of 16 rows.
//! - Per band, in parallel: coverage at pixel centres `(i + 1/2, j + 1/2)` with Vulkan's top-left
//!   rule (both faces, no culling), and a depth test that keeps the greatest 1 / z and of those
//!   the earliest drawn triangle: what the GPU's strict "greater" test on its reverse-z buffer
//!   keeps when it draws in its order, whatever order the fragments come in. Pixels beyond the
//!   far plane are dropped. The semantic mesh gives depth (`1 / (1 / z)`, the camera z; 0 where
//!   nothing is hit) and the instance id of the nearest triangle; the colour mesh has its own
//!   pass and depth test (or shares the semantic pass as a twin), then each pixel is shaded once
//!   from its nearest triangle (perspective-correct barycentrics): vertex colours, or the PTex
//!   fetch and tone mapping of `ptex.wgsl`. The background is black, depth 0, id 0.

mod bins;
mod clusters;
mod isa;
mod occlusion;
mod rasterize;
mod setup;
mod shade;
mod small;
#[cfg(test)]
mod tests;
mod texels;

use rayon::prelude::*;

use crate::error::{check_image_size, check_mesh};
use crate::ptex::ToneMapping;
use crate::{CameraView, ColorSource, CpuMesh, Outputs, RenderError, RenderedFrame};
use std::sync::atomic::{AtomicBool, Ordering};

use bins::{BAND_ROWS, JobBins, ScreenVertex, Target};
use clusters::{ClusterMesh, MESHLETS_PER_CLUSTER, TRIANGLES_PER_MESHLET, TwinOrder};
use isa::Isa;
use occlusion::{DepthTiles, Occlusion};
use rasterize::{BandArea, Single, Twins, rasterize_band};
use setup::Projection;
use shade::{CpuColor, ShadeBand, Shading};
use texels::PtexTexels;

/// The name the CPU renderer reports where the GPU path names its adapter.
pub const CPU_RENDERER_NAME: &str = "CPU rasteriser (renderer::raster)";

/// Largest image side of the CPU renderer, pixels.
pub const MAX_IMAGE_SIDE: u32 = 16384;

/// The instruction set the CPU renderer's triangle setup and colour shading run in on this
/// machine: `"AVX2"` when the CPU has it (x86-64), else `"baseline"` (the build's own target);
/// set the environment variable `REPLICA_SSG_CPU_ISA=baseline` to force the baseline. Both give
/// the same frames bit for bit (`docs/cpu-renderer.md`).
#[must_use]
pub fn instruction_set() -> &'static str {
    Isa::detect().name()
}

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
        let mut color = match color {
            ColorSource::None => CpuColor::None,
            ColorSource::VertexColors(mesh) => CpuColor::Vertex(ClusterMesh::from_triangles(
                &mesh.positions,
                &mesh.triangles,
                Some(&mesh.colors),
                |t| t,
            )),
            ColorSource::Ptex(ptex) => {
                // Quads by sub-mesh, each in Morton order of the centroids: the GPU's order.
                // A quad's rank is its place in it, and a triangle's payload its slot,
                // 2 rank + (0 for (v0, v1, v2), 1 for (v0, v2, v3)): texels.rs.
                let quad_order: Vec<u32> = ptex
                    .sub_meshes
                    .iter()
                    .flat_map(|sub| {
                        ptex.drawing_order(sub)
                            .into_iter()
                            .map(|j| sub.faces[j as usize])
                    })
                    .collect();
                let mut rank = vec![0u32; ptex.quads.len()];
                for (r, &quad) in quad_order.iter().enumerate() {
                    rank[quad as usize] = r as u32;
                }
                let order: Vec<u32> = quad_order
                    .iter()
                    .flat_map(|&quad| [2 * quad, 2 * quad + 1])
                    .collect();
                let mesh = ClusterMesh::build(
                    &ptex.positions,
                    None,
                    &order,
                    |t| {
                        let [a, b, c, d] = ptex.quads[(t / 2) as usize];
                        if t % 2 == 0 { [a, b, c] } else { [a, c, d] }
                    },
                    |t| 2 * rank[(t / 2) as usize] + t % 2,
                );
                let texels = PtexTexels::new(ptex, tone, &quad_order);
                CpuColor::Ptex(mesh, Box::new(texels))
            }
        };
        let twins = match &color {
            CpuColor::None => None,
            CpuColor::Vertex(mesh) | CpuColor::Ptex(mesh, _) => {
                TwinOrder::find(&semantic_clusters, mesh)
            }
        };
        color.prepare_shading(&semantic_clusters, twins.as_ref());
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
        self.color.prepare_shading(&self.semantic, None);
        self
    }

    fn color_mesh(&self) -> Option<&ClusterMesh> {
        match &self.color {
            CpuColor::None => None,
            CpuColor::Vertex(mesh) | CpuColor::Ptex(mesh, _) => Some(mesh),
        }
    }
}

/// Per-frame state of one mesh: its screen vertices, the clusters in the frustum, the meshlets
/// a phase draws and their clusters, bins (reused), and which meshlets held a winning pixel in
/// the last frame (the first phase of the next one; `occlusion.rs`).
#[derive(Debug, Default)]
struct PassState {
    screen: Vec<ScreenVertex>,
    in_frustum: Vec<bool>,
    /// Per meshlet: drawn by the current phase.
    selected: Vec<bool>,
    /// Per cluster: holds a meshlet of the current phase.
    selected_clusters: Vec<bool>,
    /// Per cluster: its vertices were transformed by the first phase of this frame.
    transformed: Vec<bool>,
    bins: Vec<JobBins>,
    /// Per meshlet: held a winning pixel in the last frame.
    drawn: Vec<AtomicBool>,
    /// Whether `drawn` describes a frame of this mesh (else the first phase draws everything).
    has_history: bool,
    /// Meshlets in the frustum left out of the last frame as hidden (for tests and profiles).
    hidden: usize,
}

/// The view frustum's planes ([`CameraView::frustum_planes`]).
type FrustumPlanes = [(glam::DVec3, f64); 6];

/// Which meshlets in the frustum a phase draws.
#[derive(Clone, Copy)]
enum Phase<'a> {
    /// Those that held a winning pixel in the last frame (all without one).
    First,
    /// The others, unless hidden behind the first phase's depth.
    Second(&'a Occlusion<'a>),
}

impl PassState {
    /// The clusters of `mesh` in the view frustum.
    fn cull(&mut self, mesh: &ClusterMesh, planes: &FrustumPlanes) {
        self.in_frustum.clear();
        self.in_frustum.extend(
            mesh.clusters.iter().map(|c| {
                !crate::view::box_outside(planes, c.bounds.min, c.bounds.max, CULL_PADDING)
            }),
        );
        if self.drawn.len() != mesh.meshlets.len() {
            self.drawn.clear();
            self.drawn
                .resize_with(mesh.meshlets.len(), || AtomicBool::new(false));
            self.has_history = false;
        }
    }

    /// Selects the meshlets of `phase` and bins them (the setup in the instruction set `isa`);
    /// returns how many were selected.
    #[expect(
        clippy::too_many_arguments,
        reason = "the frame's camera, image and phase, each passed through to the jobs"
    )]
    fn bin(
        &mut self,
        mesh: &ClusterMesh,
        planes: &FrustumPlanes,
        projection: &Projection,
        target: Target,
        num_bands: usize,
        phase: Phase<'_>,
        isa: Isa,
    ) -> usize {
        let history = self.has_history;
        // Per meshlet, in parallel cluster by cluster: inside the frustum (the cluster's box,
        // then the meshlet's), and the phase's rule.
        self.selected.resize(mesh.meshlets.len(), false);
        let hidden: usize = mesh
            .meshlets
            .par_chunks(MESHLETS_PER_CLUSTER)
            .zip(self.selected.par_chunks_mut(MESHLETS_PER_CLUSTER))
            .zip(self.drawn.par_chunks(MESHLETS_PER_CLUSTER))
            .zip(self.in_frustum.par_iter())
            .map(|(((meshlets, selected), drawn), &in_frustum)| {
                isa.run(SelectMeshlets {
                    meshlets,
                    selected,
                    drawn,
                    in_frustum,
                    history,
                    planes,
                    phase,
                })
            })
            .sum();
        if matches!(phase, Phase::Second(_)) {
            self.hidden = hidden;
        }
        self.selected_clusters.clear();
        self.selected_clusters.extend(
            self.selected
                .chunks(MESHLETS_PER_CLUSTER)
                .map(|m| m.iter().any(|&s| s)),
        );
        let count = self.selected.iter().filter(|&&s| s).count();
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
        let first = matches!(phase, Phase::First);
        let selection = setup::Selection {
            clusters: &self.selected_clusters,
            meshlets: &self.selected,
            transformed: (!first).then_some(&self.transformed[..]),
        };
        slices
            .into_par_iter()
            .zip(self.bins.par_iter_mut())
            .enumerate()
            .for_each(|(job, (screen, bins))| {
                isa.run(setup::BinJob {
                    mesh,
                    job,
                    selection: &selection,
                    screen,
                    bins,
                    projection,
                    target,
                    num_bands,
                    isa,
                });
            });
        if first {
            self.transformed.clone_from(&self.selected_clusters);
        }
        count
    }

    /// Forgets which meshlets won pixels, before the winners of this frame are recorded.
    fn start_recording(&mut self) {
        for drawn in &self.drawn {
            drawn.store(false, Ordering::Relaxed);
        }
        self.has_history = true;
    }

    /// Records the meshlets of the winners `triangles` (drawing orders) of pixels with
    /// `inv_w > 0`: a store per pixel, with no test for the previous pixel's meshlet (that
    /// test, mispredicted about once a meshlet's width along a row, made this loop 0.9 ms of
    /// a single-threaded frame slower: `docs/cpu-renderer.md`, "Changes of 18 December, late
    /// evening").
    fn record(&self, inv_w: &[f32], triangles: &[u32]) {
        for (&z, &t) in inv_w.iter().zip(triangles) {
            let meshlet = t as usize / TRIANGLES_PER_MESHLET;
            if z > 0.0
                && let Some(drawn) = self.drawn.get(meshlet)
            {
                drawn.store(true, Ordering::Relaxed);
            }
        }
    }
}

/// The selection of one cluster's meshlets for a phase ([`PassState::bin`]) as a piece of work
/// for [`Isa::run`] (the occlusion test's corners in AVX2); returns how many were left out as
/// hidden.
struct SelectMeshlets<'a> {
    meshlets: &'a [crate::mesh::MeshBounds],
    selected: &'a mut [bool],
    drawn: &'a [AtomicBool],
    in_frustum: bool,
    history: bool,
    planes: &'a FrustumPlanes,
    phase: Phase<'a>,
}

impl isa::Work for SelectMeshlets<'_> {
    type Output = usize;
    #[expect(
        clippy::inline_always,
        reason = "compiled into the AVX2 copy of `isa.rs` only where inlined"
    )]
    #[inline(always)]
    fn run(self) -> usize {
        let mut hidden = 0;
        for ((meshlet, selected), drawn) in self.meshlets.iter().zip(self.selected).zip(self.drawn)
        {
            let drawn = drawn.load(Ordering::Relaxed);
            let candidate = self.in_frustum
                && match self.phase {
                    Phase::First => !self.history || drawn,
                    Phase::Second(_) => self.history && !drawn,
                }
                && !crate::view::box_outside(self.planes, meshlet.min, meshlet.max, CULL_PADDING);
            let hide = candidate
                && matches!(self.phase, Phase::Second(o) if o.hidden(meshlet.min, meshlet.max));
            hidden += usize::from(hide);
            *selected = candidate && !hide;
        }
        hidden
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
    semantic_tiles: DepthTiles,
    color_tiles: DepthTiles,
    /// The instruction set the triangle setup runs in (`isa.rs`).
    isa: Isa,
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
            semantic_tiles: DepthTiles::default(),
            color_tiles: DepthTiles::default(),
            isa: Isa::detect(),
        })
    }

    /// Runs the triangle setup and the shading in the baseline instruction set (for tests
    /// comparing the two).
    #[cfg(test)]
    pub(crate) fn use_baseline(&mut self) {
        self.isa = Isa::BASELINE;
    }

    /// Meshlets of the semantic and the colour mesh in the frustum that the last frame left
    /// out as hidden behind its first phase (`occlusion.rs`).
    #[cfg(test)]
    pub(crate) fn hidden_meshlets(&self) -> usize {
        self.semantic.hidden + self.color.hidden
    }

    /// Meshlets recorded as holding a winning pixel of the last frame (the next frame's first
    /// phase).
    #[cfg(test)]
    pub(crate) fn recorded_meshlets(&self) -> usize {
        [&self.semantic, &self.color]
            .iter()
            .flat_map(|pass| &pass.drawn)
            .filter(|drawn| drawn.load(Ordering::Relaxed))
            .count()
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
        let target = Target {
            width: self.width,
            height: self.height,
            inv_far: projection.inv_far,
            occluders: None,
        };
        // Twin meshes render in one pass (RGB only: depth and ids need the semantic mesh alone).
        let twins = scene.twins.as_ref().filter(|_| color_mesh.is_some());
        let twin_order = twins.map(|t| &t.color_of_semantic[..]);
        // A pass of its own for a colour mesh that is not the semantic mesh's twin.
        let color_pass = color_mesh.filter(|_| twins.is_none());

        frame.width = self.width;
        frame.height = self.height;
        // Sized here, cleared band by band in parallel (`Band::clear`, before phase 1).
        sized(&mut frame.depth_meters, num_pixels);
        sized(&mut frame.instance_ids, num_pixels);
        let color_pixels = if color_mesh.is_some() { num_pixels } else { 0 };
        sized(&mut frame.rgb, 3 * color_pixels);
        let Self {
            semantic,
            color,
            color_inv_w,
            color_triangle,
            semantic_tiles,
            color_tiles,
            isa,
            ..
        } = self;
        let isa = *isa;
        // Twin meshes keep the colour winner's 1 / w in `depth`: no buffer of its own.
        sized(
            color_inv_w,
            if color_pass.is_some() {
                color_pixels
            } else {
                0
            },
        );
        sized(color_triangle, color_pixels);
        let band_len = BAND_ROWS * width;
        let inv_far = projection.inv_far;

        // Phase 1: the meshlets that won pixels in the last frame, then each band's depth tiles.
        let planes = view.frustum_planes();
        semantic.cull(&scene.semantic, &planes);
        semantic.bin(
            &scene.semantic,
            &planes,
            &projection,
            target,
            num_bands,
            Phase::First,
            isa,
        );
        if let Some(mesh) = color_pass {
            color.cull(mesh, &planes);
            color.bin(
                mesh,
                &planes,
                &projection,
                target,
                num_bands,
                Phase::First,
                isa,
            );
        }
        let tiles = semantic_tiles.reset(width, num_bands, BAND_ROWS);
        let tiles_of_color = color_tiles.reset(
            width,
            if color_pass.is_some() { num_bands } else { 0 },
            BAND_ROWS,
        );
        let mut bands = Band::split(
            band_len,
            num_bands,
            [&mut frame.depth_meters, color_inv_w],
            [&mut frame.instance_ids, color_triangle],
            &mut frame.rgb,
            [tiles, tiles_of_color],
        );
        let (semantic_bins, color_bins) = (&semantic.bins, &color.bins);
        let color_bins = color_pass.map(|_| &color_bins[..]);
        bands.par_iter_mut().for_each(|band| {
            band.clear();
            band.rasterize(semantic_bins, color_bins, twin_order, width, inv_far);
            occlusion::fill_band(band.semantic_tiles, band.depth, width);
            if color_pass.is_some() {
                occlusion::fill_band(band.color_tiles, band.color_inv_w, width);
            }
        });
        drop(bands);

        // Phase 2: the other meshlets in the frustum, unless hidden behind phase 1's depth.
        let occlusion = |tiles| Occlusion {
            clip_from_world: projection.clip_from_world.as_dmat4(),
            width: self.width,
            height: self.height,
            near: f64::from(projection.near),
            tiles,
        };
        let mut drawn_second = semantic.bin(
            &scene.semantic,
            &planes,
            &projection,
            Target {
                occluders: Some(semantic_tiles),
                ..target
            },
            num_bands,
            Phase::Second(&occlusion(semantic_tiles)),
            isa,
        );
        semantic.start_recording();
        if let Some(mesh) = color_pass {
            drawn_second += color.bin(
                mesh,
                &planes,
                &projection,
                Target {
                    occluders: Some(color_tiles),
                    ..target
                },
                num_bands,
                Phase::Second(&occlusion(color_tiles)),
                isa,
            );
            color.start_recording();
        }
        let mut bands = Band::split(
            band_len,
            num_bands,
            [&mut frame.depth_meters, color_inv_w],
            [&mut frame.instance_ids, color_triangle],
            &mut frame.rgb,
            [&mut [], &mut []],
        );
        let (semantic, color) = (&*semantic, &*color);
        let shading = Shading {
            color: &scene.color,
            width,
            semantic_screen: &semantic.screen,
            color_screen: &color.screen,
            semantic_triangles: &scene.semantic.triangles,
            isa,
        };
        let (semantic_bins, color_bins) = (&semantic.bins, &color.bins);
        let color_bins = color_pass.map(|_| &color_bins[..]);
        let semantic_payload = &scene.semantic.payload[..];
        bands.par_iter_mut().for_each(|band| {
            if drawn_second > 0 {
                band.rasterize(semantic_bins, color_bins, twin_order, width, inv_far);
            }
            semantic.record(band.depth, band.ids);
            let first_row = band.index * BAND_ROWS;
            if let Some(twins) = twins {
                isa.run(ShadeBand {
                    shading: &shading,
                    first_row,
                    inv_w: band.depth,
                    triangles: band.color_triangle,
                    twins: Some(twins),
                    rgb: band.rgb,
                });
            } else if color_pass.is_some() {
                color.record(band.color_inv_w, band.color_triangle);
                isa.run(ShadeBand {
                    shading: &shading,
                    first_row,
                    inv_w: band.color_inv_w,
                    triangles: band.color_triangle,
                    twins: None,
                    rgb: band.rgb,
                });
            }
            finish_semantic(semantic_payload, band.depth, band.ids);
        });
        Ok(())
    }
}

/// The slices of one band of 16 rows in the frame's buffers.
struct Band<'a> {
    index: usize,
    /// 1 / w of the semantic winner (z-depth after `finish_semantic`).
    depth: &'a mut [f32],
    /// Drawing order of the semantic winner (its payload after `finish_semantic`).
    ids: &'a mut [u32],
    /// 1 / w of the colour winner (a pass of its own; empty otherwise).
    color_inv_w: &'a mut [f32],
    /// The colour winner (empty without RGB): its drawing order in the colour mesh, or with
    /// twin meshes the drawing order of its twin in the semantic mesh.
    color_triangle: &'a mut [u32],
    rgb: &'a mut [u8],
    semantic_tiles: &'a mut [f32],
    color_tiles: &'a mut [f32],
}

impl<'a> Band<'a> {
    /// The band's pixels before anything is drawn: depth and 1 / w 0, no triangle (id 0), black.
    fn clear(&mut self) {
        self.depth.fill(0.0);
        self.ids.fill(0);
        self.color_inv_w.fill(0.0);
        self.color_triangle.fill(0);
        self.rgb.fill(0);
    }

    /// Rasterises the binned triangles into the band: the semantic mesh's (with their twins'
    /// colour winners when `one_pass` gives the twins' drawing orders) and those of a colour
    /// pass of its own.
    fn rasterize(
        &mut self,
        semantic_bins: &[JobBins],
        color_bins: Option<&[JobBins]>,
        one_pass: Option<&[u32]>,
        width: usize,
        inv_far: f32,
    ) {
        let area = BandArea {
            band: self.index,
            first_row: self.index * BAND_ROWS,
            width,
            rows: self.depth.len() / width,
            inv_far,
        };
        if let Some(second_order) = one_pass {
            let mut pixels = Twins {
                inv_w: &mut *self.depth,
                ids: &mut *self.ids,
                colors: &mut *self.color_triangle,
                second_order,
            };
            rasterize_band(semantic_bins, area, &mut pixels);
        } else {
            let mut pixels = Single {
                inv_w: &mut *self.depth,
                ids: &mut *self.ids,
            };
            rasterize_band(semantic_bins, area, &mut pixels);
        }
        if let Some(color_bins) = color_bins {
            let mut pixels = Single {
                inv_w: &mut *self.color_inv_w,
                ids: &mut *self.color_triangle,
            };
            rasterize_band(color_bins, area, &mut pixels);
        }
    }

    /// The bands of the buffers; a buffer that is empty gives every band an empty slice.
    fn split(
        band_len: usize,
        num_bands: usize,
        [depth, color_inv_w]: [&'a mut [f32]; 2],
        [ids, color_triangle]: [&'a mut [u32]; 2],
        rgb: &'a mut [u8],
        [semantic_tiles, color_tiles]: [&'a mut [f32]; 2],
    ) -> Vec<Self> {
        fn chunks<T>(buffer: &mut [T], len: usize, n: usize) -> Vec<&mut [T]> {
            if buffer.is_empty() {
                (0..n).map(|_| &mut [][..]).collect()
            } else {
                buffer.chunks_mut(len.max(1)).collect()
            }
        }
        let tiles_len = semantic_tiles.len() / num_bands.max(1);
        let mut depth = chunks(depth, band_len, num_bands).into_iter();
        let mut ids = chunks(ids, band_len, num_bands).into_iter();
        let mut color_inv_w = chunks(color_inv_w, band_len, num_bands).into_iter();
        let mut color_triangle = chunks(color_triangle, band_len, num_bands).into_iter();
        let mut rgb = chunks(rgb, 3 * band_len, num_bands).into_iter();
        let mut semantic_tiles = chunks(semantic_tiles, tiles_len, num_bands).into_iter();
        let mut color_tiles = chunks(color_tiles, tiles_len, num_bands).into_iter();
        (0..num_bands)
            .map_while(|index| {
                Some(Self {
                    index,
                    depth: depth.next()?,
                    ids: ids.next()?,
                    color_inv_w: color_inv_w.next()?,
                    color_triangle: color_triangle.next()?,
                    rgb: rgb.next()?,
                    semantic_tiles: semantic_tiles.next()?,
                    color_tiles: color_tiles.next()?,
                })
            })
            .collect()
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

/// Sets `buffer` to `len` values (kept or default; cleared later by `Band::clear`), reusing its
/// allocation.
fn sized<T: Copy + Default>(buffer: &mut Vec<T>, len: usize) {
    buffer.resize(len, T::default());
}
