//! A scene uploaded to the GPU: the semantic mesh (depth, instance ids) and a colour source.

use wgpu::util::DeviceExt as _;

use super::pipelines::{
    ATLAS_FORMAT, COLOR_VERTEX_BYTES, PTEX_PARAMS_BYTES, PTEX_VERTEX_BYTES, SEMANTIC_VERTEX_BYTES,
};
use super::{ColorSource, GpuContext, RenderError};
use crate::CpuMesh;
use crate::error::check_mesh;
use crate::ptex::{PtexScene, PtexSubMesh, ToneMapping};
use crate::spatial::spatial_order;

/// Tuning of [`SceneGpu::upload_with`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UploadOptions {
    /// Largest vertex buffer to create; meshes are split into chunks of at most this size. It is
    /// also capped by the device's `max_buffer_size`. Default 128 MiB.
    pub max_buffer_bytes: u64,
    /// Largest atlas texture side to create (also capped by `max_texture_dimension_2d`); the
    /// atlases are re-packed into texture-array layers of at most this side. Default: no cap.
    pub max_texture_dimension: u32,
    /// Tone mapping of PTex texels. Default: habitat-sim v0.2.2.
    pub tone_mapping: ToneMapping,
}

impl Default for UploadOptions {
    fn default() -> Self {
        Self {
            max_buffer_bytes: 128 << 20,
            max_texture_dimension: u32::MAX,
            tone_mapping: ToneMapping::HABITAT,
        }
    }
}

/// Primitives (triangles or quads) per culling range.
pub(crate) const PRIMITIVES_PER_RANGE: usize = 4096;

/// A contiguous range of primitives of one vertex buffer and their bounding box: the unit of
/// frustum culling.
pub(crate) struct DrawRange {
    pub buffer: usize,
    pub primitives: std::ops::Range<u32>,
    pub min: glam::Vec3,
    pub max: glam::Vec3,
}

/// Vertex buffers of one mesh (split within the buffer limit) and their culling ranges.
/// Primitives are stored in spatial (Morton) order so that ranges are compact in space.
pub(crate) struct VertexBuffers {
    pub buffers: Vec<wgpu::Buffer>,
    /// One u32 index buffer per vertex buffer (triangle meshes); empty for PTex quads, which
    /// share one index buffer.
    pub index_buffers: Vec<wgpu::Buffer>,
    pub ranges: Vec<DrawRange>,
}

pub(crate) struct PtexSubMeshGpu {
    pub bind_group: wgpu::BindGroup,
    pub vertices: VertexBuffers,
}

pub(crate) enum ColorGpu {
    None,
    VertexColors(VertexBuffers),
    Ptex {
        sub_meshes: Vec<PtexSubMeshGpu>,
        quad_indices: wgpu::Buffer,
    },
}

/// How one sub-mesh's atlas is laid out on the GPU (a 2D array texture).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct AtlasLayout {
    pub tiles_per_row: u32,
    pub rows_per_layer: u32,
    pub num_layers: u32,
}

impl AtlasLayout {
    pub(crate) fn new(num_faces: u32, tile_size: u32, max_dimension: u32) -> Option<Self> {
        let per_side = max_dimension / tile_size;
        if per_side == 0 || num_faces == 0 {
            return None;
        }
        let tiles_per_row = num_faces.min(per_side);
        let num_rows = num_faces.div_ceil(tiles_per_row);
        let rows_per_layer = num_rows.min(per_side);
        Some(Self {
            tiles_per_row,
            rows_per_layer,
            num_layers: num_rows.div_ceil(rows_per_layer),
        })
    }
}

/// A scene on the GPU: the semantic mesh, un-indexed into triangle vertices carrying their
/// instance id, and the colour source. Vertex data is split into chunks within the adapter's
/// buffer limits; PTex atlases are re-packed into array textures within its texture limits.
pub struct SceneGpu {
    pub(crate) semantic: VertexBuffers,
    pub(crate) color: ColorGpu,
    num_semantic_triangles: usize,
}

impl std::fmt::Debug for SceneGpu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SceneGpu")
            .field("num_semantic_triangles", &self.num_semantic_triangles)
            .field("num_semantic_buffers", &self.semantic.buffers.len())
            .field("has_color", &self.has_color())
            .finish()
    }
}

impl SceneGpu {
    /// Uploads with [`UploadOptions::default`].
    ///
    /// # Errors
    /// As [`SceneGpu::upload_with`].
    pub fn upload(
        ctx: &GpuContext,
        semantic: &CpuMesh,
        color: ColorSource<'_>,
    ) -> Result<Self, RenderError> {
        Self::upload_with(ctx, semantic, color, &UploadOptions::default())
    }

    /// Uploads the semantic mesh (depth and instance ids come from it) and the colour source.
    ///
    /// # Errors
    /// [`RenderError::Mesh`] for inconsistent meshes, [`RenderError::Limit`] when a tile, an
    /// adjacency table or an atlas cannot fit the device, [`RenderError::Wgpu`] when the device
    /// runs out of memory.
    pub fn upload_with(
        ctx: &GpuContext,
        semantic: &CpuMesh,
        color: ColorSource<'_>,
        options: &UploadOptions,
    ) -> Result<Self, RenderError> {
        check_mesh(semantic, "semantic", true, false)?;
        if let ColorSource::VertexColors(mesh) = color {
            check_mesh(mesh, "colour", false, true)?;
        }
        let limits = ctx.limits();
        let max_buffer = options
            .max_buffer_bytes
            .min(limits.max_buffer_size)
            .max(256);
        let scope = ctx.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let semantic_chunks = upload_semantic(ctx, semantic, max_buffer);
        let color_gpu = match color {
            ColorSource::None => ColorGpu::None,
            ColorSource::VertexColors(mesh) => {
                ColorGpu::VertexColors(upload_vertex_colors(ctx, mesh, max_buffer))
            }
            ColorSource::Ptex(ptex) => upload_ptex(ctx, ptex, max_buffer, options, &limits)?,
        };
        if let Some(error) = pollster::block_on(scope.pop()) {
            return Err(ctx.wgpu_error("uploading the scene", &error));
        }
        Ok(Self {
            semantic: semantic_chunks,
            color: color_gpu,
            num_semantic_triangles: semantic.triangles.len(),
        })
    }

    /// Whether the scene can render RGB.
    #[must_use]
    pub fn has_color(&self) -> bool {
        !matches!(self.color, ColorGpu::None)
    }

    /// Number of semantic triangles uploaded.
    #[must_use]
    pub fn num_semantic_triangles(&self) -> usize {
        self.num_semantic_triangles
    }

    /// Number of vertex buffers the semantic mesh was split into.
    #[must_use]
    pub fn num_semantic_chunks(&self) -> usize {
        self.semantic.buffers.len()
    }

    /// Number of culling ranges of the semantic mesh (groups of up to 4096 spatially close
    /// triangles; ranges outside the view frustum are not drawn).
    #[must_use]
    pub fn num_semantic_ranges(&self) -> usize {
        self.semantic.ranges.len()
    }
}

/// A buffer of `usage` filled with `contents`.
fn init_buffer<T: bytemuck::Pod>(
    ctx: &GpuContext,
    label: &str,
    contents: &[T],
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    ctx.device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytemuck::cast_slice(contents),
            usage,
        })
}

/// Primitives of `vertices_per_primitive` 16-byte vertices per vertex buffer: as many as fit in
/// `max_buffer` bytes, rounded down to whole culling ranges.
fn primitives_per_buffer(max_buffer: u64, vertices_per_primitive: usize) -> usize {
    let per_buffer = (max_buffer / (16 * vertices_per_primitive as u64)).max(1) as usize;
    if per_buffer >= PRIMITIVES_PER_RANGE {
        per_buffer - per_buffer % PRIMITIVES_PER_RANGE
    } else {
        per_buffer
    }
}

/// Writes primitives `order` into vertex buffers of at most `max_buffer` bytes, `write` pushing
/// the 16-byte vertices (position bits first) of one primitive, and records culling ranges.
fn build_vertex_buffers(
    ctx: &GpuContext,
    label: &str,
    order: &[u32],
    vertices_per_primitive: usize,
    max_buffer: u64,
    mut write: impl FnMut(u32, &mut Vec<[u32; 4]>),
) -> VertexBuffers {
    let per_buffer = primitives_per_buffer(max_buffer, vertices_per_primitive);
    let per_range = per_buffer.min(PRIMITIVES_PER_RANGE);
    let mut words: Vec<[u32; 4]> =
        Vec::with_capacity(vertices_per_primitive * per_buffer.min(order.len()));
    let mut buffers = Vec::new();
    let mut ranges = Vec::new();
    for (buffer, primitives) in order.chunks(per_buffer).enumerate() {
        words.clear();
        for &p in primitives {
            write(p, &mut words);
        }
        for (r, range_words) in words.chunks(per_range * vertices_per_primitive).enumerate() {
            let (min, max) = range_words.iter().fold(
                (
                    glam::Vec3::splat(f32::INFINITY),
                    glam::Vec3::splat(f32::NEG_INFINITY),
                ),
                |(lo, hi), w| {
                    let p = glam::Vec3::new(
                        f32::from_bits(w[0]),
                        f32::from_bits(w[1]),
                        f32::from_bits(w[2]),
                    );
                    (lo.min(p), hi.max(p))
                },
            );
            let first = (r * per_range) as u32;
            let count = (range_words.len() / vertices_per_primitive) as u32;
            ranges.push(DrawRange {
                buffer,
                primitives: first..first + count,
                min,
                max,
            });
        }
        buffers.push(init_buffer(ctx, label, &words, wgpu::BufferUsages::VERTEX));
    }
    VertexBuffers {
        buffers,
        index_buffers: Vec::new(),
        ranges,
    }
}

/// Like [`build_vertex_buffers`] for triangles, but indexed: within each buffer the corners are
/// shared by key (mesh vertex, attribute word), so a vertex is shaded once per distinct
/// attribute (instance id or colour) instead of once per triangle corner. The attribute is the
/// same on all three corners of a triangle wherever it comes from, so flat interpolation reads
/// the triangle's own value whatever the provoking vertex.
fn build_indexed_triangle_buffers(
    ctx: &GpuContext,
    label: &str,
    mesh: &CpuMesh,
    order: &[u32],
    max_buffer: u64,
    attribute: impl Fn(u32, u32) -> u32,
) -> VertexBuffers {
    let per_buffer = primitives_per_buffer(max_buffer, 3);
    let per_range = per_buffer.min(PRIMITIVES_PER_RANGE);
    const NONE: u32 = u32::MAX;
    // slot[v] = (attribute, local index) of the first corner seen for mesh vertex v in this
    // buffer; further attributes of the same vertex go to `overflow`.
    let mut slot: Vec<(u32, u32)> = vec![(0, NONE); mesh.positions.len()];
    let mut touched: Vec<u32> = Vec::new();
    let mut overflow: std::collections::HashMap<(u32, u32), u32> = std::collections::HashMap::new();
    let mut words: Vec<[u32; 4]> = Vec::new();
    let mut indices: Vec<u32> = Vec::new();
    let mut buffers = Vec::new();
    let mut index_buffers = Vec::new();
    let mut ranges = Vec::new();
    for (buffer, triangles) in order.chunks(per_buffer).enumerate() {
        for &v in &touched {
            slot[v as usize] = (0, NONE);
        }
        touched.clear();
        overflow.clear();
        words.clear();
        indices.clear();
        for (r, range) in triangles.chunks(per_range).enumerate() {
            let mut lo = glam::Vec3::splat(f32::INFINITY);
            let mut hi = glam::Vec3::splat(f32::NEG_INFINITY);
            for &t in range {
                for &v in &mesh.triangles[t as usize] {
                    let p = mesh.positions[v as usize];
                    lo = lo.min(p);
                    hi = hi.max(p);
                    let a = attribute(t, v);
                    let new_word = [p.x.to_bits(), p.y.to_bits(), p.z.to_bits(), a];
                    let (slot_attribute, slot_index) = slot[v as usize];
                    let local = if slot_index == NONE {
                        let local = words.len() as u32;
                        slot[v as usize] = (a, local);
                        touched.push(v);
                        words.push(new_word);
                        local
                    } else if slot_attribute == a {
                        slot_index
                    } else {
                        *overflow.entry((v, a)).or_insert_with(|| {
                            words.push(new_word);
                            words.len() as u32 - 1
                        })
                    };
                    indices.push(local);
                }
            }
            let first = (r * per_range) as u32;
            ranges.push(DrawRange {
                buffer,
                primitives: first..first + range.len() as u32,
                min: lo,
                max: hi,
            });
        }
        buffers.push(init_buffer(ctx, label, &words, wgpu::BufferUsages::VERTEX));
        index_buffers.push(init_buffer(ctx, label, &indices, wgpu::BufferUsages::INDEX));
    }
    VertexBuffers {
        buffers,
        index_buffers,
        ranges,
    }
}

fn triangle_centroids(mesh: &CpuMesh) -> Vec<glam::Vec3> {
    mesh.triangles
        .iter()
        .map(|t| {
            t.iter()
                .map(|&i| mesh.positions[i as usize])
                .sum::<glam::Vec3>()
                / 3.0
        })
        .collect()
}

fn upload_semantic(ctx: &GpuContext, mesh: &CpuMesh, max_buffer: u64) -> VertexBuffers {
    debug_assert_eq!(SEMANTIC_VERTEX_BYTES, 16);
    let order = spatial_order(&triangle_centroids(mesh));
    build_indexed_triangle_buffers(
        ctx,
        "semantic vertices",
        mesh,
        &order,
        max_buffer,
        |t, _| mesh.triangle_instance_ids[t as usize],
    )
}

fn upload_vertex_colors(ctx: &GpuContext, mesh: &CpuMesh, max_buffer: u64) -> VertexBuffers {
    debug_assert_eq!(COLOR_VERTEX_BYTES, 16);
    let order = spatial_order(&triangle_centroids(mesh));
    build_indexed_triangle_buffers(ctx, "colour vertices", mesh, &order, max_buffer, |_, v| {
        let [r, g, b] = mesh.colors[v as usize];
        u32::from_le_bytes([r, g, b, 255])
    })
}

fn limit_error(ctx: &GpuContext, what: String, needed: u64, limit: u64) -> RenderError {
    RenderError::Limit {
        what,
        needed,
        limit,
        adapter: ctx.adapter_name().to_owned(),
    }
}

fn upload_ptex(
    ctx: &GpuContext,
    ptex: &PtexScene,
    max_buffer: u64,
    options: &UploadOptions,
    limits: &wgpu::Limits,
) -> Result<ColorGpu, RenderError> {
    debug_assert_eq!(PTEX_VERTEX_BYTES, 16);
    let tile_size = ptex.tile_size;
    let max_dimension = options
        .max_texture_dimension
        .min(limits.max_texture_dimension_2d);
    if tile_size > max_dimension {
        return Err(limit_error(
            ctx,
            "a PTex tile side (texels)".to_owned(),
            u64::from(tile_size),
            u64::from(max_dimension),
        ));
    }
    // Vertex buffers hold 4 corners per quad; the shared index buffer 6 indices per quad.
    let largest_buffer = ptex
        .sub_meshes
        .iter()
        .map(|s| s.faces.len().min(primitives_per_buffer(max_buffer, 4)))
        .max()
        .unwrap_or(0)
        .max(1);
    let indices: Vec<u32> = (0..largest_buffer as u32)
        .flat_map(|q| {
            let v = 4 * q;
            [v, v + 1, v + 2, v, v + 2, v + 3]
        })
        .collect();
    let quad_indices = init_buffer(
        ctx,
        "ptex quad indices",
        &indices,
        wgpu::BufferUsages::INDEX,
    );
    drop(indices);
    let mut sub_meshes = Vec::new();
    for (index, sub) in ptex.sub_meshes.iter().enumerate() {
        if sub.faces.is_empty() {
            continue;
        }
        let num_faces = u32::try_from(sub.faces.len()).map_err(|_| {
            limit_error(
                ctx,
                format!("faces of PTex sub-mesh {index}"),
                sub.faces.len() as u64,
                u64::from(u32::MAX),
            )
        })?;
        let layout = AtlasLayout::new(num_faces, tile_size, max_dimension).ok_or_else(|| {
            limit_error(
                ctx,
                "a PTex tile side".to_owned(),
                u64::from(tile_size),
                u64::from(max_dimension),
            )
        })?;
        if layout.num_layers > limits.max_texture_array_layers {
            return Err(limit_error(
                ctx,
                format!("texture array layers of PTex atlas {index}"),
                u64::from(layout.num_layers),
                u64::from(limits.max_texture_array_layers),
            ));
        }
        let adjacency_bytes = 4 * sub.adjacency.len() as u64;
        let storage_limit = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        if adjacency_bytes > storage_limit {
            return Err(limit_error(
                ctx,
                format!("adjacency table of PTex sub-mesh {index} (bytes)"),
                adjacency_bytes,
                storage_limit,
            ));
        }
        let atlas_view = upload_atlas(ctx, sub, tile_size, layout);
        let adjacency = init_buffer(
            ctx,
            "ptex adjacency",
            &sub.adjacency,
            wgpu::BufferUsages::STORAGE,
        );
        // Quads in spatial order; each corner carries its face id j (position in the block).
        let order = ptex.drawing_order(sub);
        let vertices =
            build_vertex_buffers(ctx, "ptex vertices", &order, 4, max_buffer, |j, words| {
                for &v in &ptex.quads[sub.faces[j as usize] as usize] {
                    let p = ptex.positions[v as usize];
                    words.push([p.x.to_bits(), p.y.to_bits(), p.z.to_bits(), j]);
                }
            });
        let tone = options.tone_mapping;
        let params: [u32; 8] = [
            0,
            tile_size,
            layout.tiles_per_row,
            layout.rows_per_layer,
            tone.exposure.to_bits(),
            tone.gamma_exponent.to_bits(),
            tone.saturation.to_bits(),
            0,
        ];
        debug_assert_eq!(std::mem::size_of_val(&params) as u64, PTEX_PARAMS_BYTES);
        let params = init_buffer(ctx, "ptex params", &params, wgpu::BufferUsages::UNIFORM);
        let bind_group = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("ptex sub-mesh"),
            layout: &ctx.pipelines.ptex_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: params.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&atlas_view),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: adjacency.as_entire_binding(),
                },
            ],
        });
        sub_meshes.push(PtexSubMeshGpu {
            bind_group,
            vertices,
        });
    }
    Ok(ColorGpu::Ptex {
        sub_meshes,
        quad_indices,
    })
}

/// Re-packs one atlas into an `Rgba16Float` array texture, one row of tiles at a time: face
/// `j`'s tile moves from `((j mod W) S, (j div W) S)` of the file atlas to tile column
/// `j mod tiles_per_row`, tile row `r = j div tiles_per_row`, layer `r div rows_per_layer`.
fn upload_atlas(
    ctx: &GpuContext,
    sub: &PtexSubMesh,
    tile_size: u32,
    layout: AtlasLayout,
) -> wgpu::TextureView {
    let s = tile_size as usize;
    let texture = ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("ptex atlas"),
        size: wgpu::Extent3d {
            width: layout.tiles_per_row * tile_size,
            height: layout.rows_per_layer * tile_size,
            depth_or_array_layers: layout.num_layers,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: ATLAS_FORMAT,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    let file_tiles_per_row = sub.tiles_per_row(tile_size).max(1) as usize;
    let dim = sub.atlas.dim() as usize;
    let source = sub.atlas.halves();
    let row_texels = layout.tiles_per_row as usize * s;
    let mut band = vec![0u16; 4 * row_texels * s];
    let num_faces = sub.faces.len();
    let num_rows = num_faces.div_ceil(layout.tiles_per_row as usize);
    const ONE: u16 = 0x3C00;
    for row in 0..num_rows {
        band.fill(0);
        for column in 0..layout.tiles_per_row as usize {
            let j = row * layout.tiles_per_row as usize + column;
            if j >= num_faces {
                break;
            }
            let source_x = (j % file_tiles_per_row) * s;
            let source_y = (j / file_tiles_per_row) * s;
            for ty in 0..s {
                let src = 3 * ((source_y + ty) * dim + source_x);
                let dst = 4 * (ty * row_texels + column * s);
                let (Some(src), Some(dst)) =
                    (source.get(src..src + 3 * s), band.get_mut(dst..dst + 4 * s))
                else {
                    continue;
                };
                for (d, t) in dst.chunks_exact_mut(4).zip(src.chunks_exact(3)) {
                    d.copy_from_slice(&[t[0], t[1], t[2], ONE]);
                }
            }
        }
        let row = row as u32;
        ctx.queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: 0,
                origin: wgpu::Origin3d {
                    x: 0,
                    y: (row % layout.rows_per_layer) * tile_size,
                    z: row / layout.rows_per_layer,
                },
                aspect: wgpu::TextureAspect::All,
            },
            bytemuck::cast_slice(&band),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(8 * row_texels as u32),
                rows_per_image: Some(tile_size),
            },
            wgpu::Extent3d {
                width: row_texels as u32,
                height: tile_size,
                depth_or_array_layers: 1,
            },
        );
    }
    texture.create_view(&wgpu::TextureViewDescriptor {
        label: Some("ptex atlas"),
        dimension: Some(wgpu::TextureViewDimension::D2Array),
        ..Default::default()
    })
}

#[cfg(test)]
mod tests {
    use super::AtlasLayout;

    #[test]
    fn atlas_layout_by_hand() {
        // 10 faces of 4 texels, max side 8: 2 tiles per row, 5 rows, 2 rows per layer -> 3 layers.
        let l = AtlasLayout::new(10, 4, 8).unwrap();
        assert_eq!((l.tiles_per_row, l.rows_per_layer, l.num_layers), (2, 2, 3));
        // 3 faces, room for 4 per row: one row, one layer.
        let l = AtlasLayout::new(3, 4, 16).unwrap();
        assert_eq!((l.tiles_per_row, l.rows_per_layer, l.num_layers), (3, 1, 1));
        assert!(AtlasLayout::new(3, 32, 16).is_none());
    }
}
