//! Meshes cut into spatial clusters once at load: the unit of frustum culling and of the
//! parallel binning jobs of the CPU rasteriser.

use std::ops::Range;

use glam::Vec3;
use rayon::prelude::*;

use crate::mesh::MeshBounds;
use crate::spatial::spatial_order;

/// Triangles per cluster (a culling unit).
pub(crate) const TRIANGLES_PER_CLUSTER: usize = 512;

/// Triangles per meshlet: a run of consecutive triangles of one cluster (a cluster holds 16),
/// the unit of visibility between frames and of occlusion culling. Counted on the bench scene
/// (`docs/cpu-renderer.md`): the triangles of the runs holding a winning pixel are 637,000 per
/// frame in runs of 512, 396,000 in runs of 32.
pub(crate) const TRIANGLES_PER_MESHLET: usize = 32;

/// Meshlets per cluster (a cluster's triangles are a whole number of meshlets, the last
/// cluster's excepted).
pub(crate) const MESHLETS_PER_CLUSTER: usize = TRIANGLES_PER_CLUSTER / TRIANGLES_PER_MESHLET;
const _: () = assert!(TRIANGLES_PER_CLUSTER.is_multiple_of(TRIANGLES_PER_MESHLET));

/// Clusters per binning job at most; jobs are the unit of parallel work when binning.
const CLUSTERS_PER_JOB: usize = 8;

/// A run of spatially close triangles with their own vertices and bounding box.
#[derive(Clone, Debug)]
pub(crate) struct Cluster {
    /// Triangles `triangles[range]` of the cluster mesh.
    pub triangles: Range<usize>,
    /// Vertices `positions[range]` used by the cluster's triangles (no other cluster uses them).
    pub vertices: Range<usize>,
    /// The union of its meshlets' boxes.
    pub bounds: MeshBounds,
}

/// A triangle mesh in cluster order: every cluster owns a contiguous range of triangles and of
/// vertices (vertices shared across clusters are duplicated).
#[derive(Clone, Debug, Default)]
pub(crate) struct ClusterMesh {
    pub positions: Vec<Vec3>,
    /// Per vertex, only for vertex-colour meshes.
    pub colors: Vec<[u8; 3]>,
    /// Indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
    /// Per triangle: the instance id (semantic mesh), the source triangle (vertex-colour mesh)
    /// or the slot of its PTex tile, `2 rank + odd` (`texels.rs`).
    pub payload: Vec<u32>,
    pub clusters: Vec<Cluster>,
    /// The box of meshlet `m`, which holds triangles `m * TRIANGLES_PER_MESHLET ..` (at most
    /// that many).
    pub meshlets: Vec<MeshBounds>,
    /// Consecutive clusters binned by one parallel job, with their vertex range.
    pub jobs: Vec<(Range<usize>, Range<usize>)>,
}

impl ClusterMesh {
    /// Builds the clusters from triangles given in drawing order by `corners(i)` (source vertex
    /// indices) and `payload(i)` for `i` in `order`.
    pub(crate) fn build(
        positions: &[Vec3],
        colors: Option<&[[u8; 3]]>,
        order: &[u32],
        corners: impl Fn(u32) -> [u32; 3],
        payload: impl Fn(u32) -> u32,
    ) -> Self {
        const UNSEEN: u32 = u32::MAX;
        // local[v] = (cluster, new index) of source vertex v.
        let mut local: Vec<(u32, u32)> = vec![(UNSEEN, 0); positions.len()];
        let mut mesh = Self {
            triangles: Vec::with_capacity(order.len()),
            payload: Vec::with_capacity(order.len()),
            ..Self::default()
        };
        let mut ranges = Vec::with_capacity(order.len().div_ceil(TRIANGLES_PER_CLUSTER));
        for (c, chunk) in order.chunks(TRIANGLES_PER_CLUSTER).enumerate() {
            let c = c as u32;
            let first_triangle = mesh.triangles.len();
            let first_vertex = mesh.positions.len();
            for &t in chunk {
                let triangle = corners(t).map(|v| {
                    let slot = &mut local[v as usize];
                    if slot.0 != c {
                        let p = positions[v as usize];
                        *slot = (c, mesh.positions.len() as u32);
                        mesh.positions.push(p);
                        if let Some(colors) = colors {
                            mesh.colors.push(colors[v as usize]);
                        }
                    }
                    slot.1
                });
                mesh.triangles.push(triangle);
                mesh.payload.push(payload(t));
            }
            ranges.push((
                first_triangle..mesh.triangles.len(),
                first_vertex..mesh.positions.len(),
            ));
        }
        // A chunk of triangles has corners, so every box exists.
        let empty = MeshBounds {
            min: Vec3::splat(f32::INFINITY),
            max: Vec3::splat(f32::NEG_INFINITY),
        };
        mesh.meshlets = mesh
            .triangles
            .par_chunks(TRIANGLES_PER_MESHLET)
            .map(|triangles| {
                let corners = triangles.iter().flatten();
                MeshBounds::enclosing(corners.map(|&v| mesh.positions[v as usize])).unwrap_or(empty)
            })
            .collect();
        mesh.clusters = ranges
            .into_iter()
            .map(|(triangles, vertices)| {
                let meshlets = &mesh.meshlets[triangles.start / TRIANGLES_PER_MESHLET
                    ..triangles.end.div_ceil(TRIANGLES_PER_MESHLET)];
                let bounds = meshlets.iter().copied().reduce(MeshBounds::union);
                Cluster {
                    triangles,
                    vertices,
                    bounds: bounds.unwrap_or(empty),
                }
            })
            .collect();
        let num_clusters = mesh.clusters.len();
        let mut start = 0;
        while start < num_clusters {
            let end = (start + CLUSTERS_PER_JOB).min(num_clusters);
            let vertices = mesh.clusters[start].vertices.start..mesh.clusters[end - 1].vertices.end;
            mesh.jobs.push((start..end, vertices));
            start = end;
        }
        mesh
    }

    /// Triangles of a [`crate::CpuMesh`]-like triangle list in spatial (Morton) order of their
    /// centroids: the order the GPU renderer draws them in.
    pub(crate) fn from_triangles(
        positions: &[Vec3],
        triangles: &[[u32; 3]],
        colors: Option<&[[u8; 3]]>,
        payload: impl Fn(u32) -> u32,
    ) -> Self {
        let centroids: Vec<Vec3> = triangles
            .iter()
            .map(|t| t.iter().map(|&i| positions[i as usize]).sum::<Vec3>() / 3.0)
            .collect();
        let order = spatial_order(&centroids);
        drop(centroids);
        Self::build(
            positions,
            colors,
            &order,
            |t| triangles[t as usize],
            payload,
        )
    }
}

/// Two meshes made of the same triangles in different drawing orders: every triangle of one
/// has a twin in the other with the same corner positions (bit for bit) in the same order, so
/// both set up into the same fragments, and one pass can render both.
#[derive(Clone, Debug)]
pub(crate) struct TwinOrder {
    /// Per triangle of the first mesh, its twin's index (drawing order) in the second.
    pub color_of_semantic: Vec<u32>,
}

impl TwinOrder {
    /// The twins of `first`'s triangles in `second`, when every triangle of each has exactly
    /// one (equal triangle counts, no triangle repeated); `None` otherwise.
    pub(crate) fn find(first: &ClusterMesh, second: &ClusterMesh) -> Option<Self> {
        if first.triangles.len() != second.triangles.len() || first.triangles.is_empty() {
            return None;
        }
        // Both meshes' triangles sorted by their corner bits: twins meet at the same rank.
        let keyed = |mesh: &ClusterMesh| -> Vec<([u32; 9], u32)> {
            let mut keys: Vec<([u32; 9], u32)> = mesh
                .triangles
                .par_iter()
                .enumerate()
                .map(|(i, t)| {
                    let p = t.map(|v| mesh.positions[v as usize]);
                    let key = [
                        p[0].x, p[0].y, p[0].z, p[1].x, p[1].y, p[1].z, p[2].x, p[2].y, p[2].z,
                    ]
                    .map(f32::to_bits);
                    (key, i as u32)
                })
                .collect();
            keys.par_sort_unstable();
            keys
        };
        let (a, b) = rayon::join(|| keyed(first), || keyed(second));
        if a.windows(2).any(|w| w[0].0 == w[1].0) {
            return None;
        }
        let mut color_of_semantic = vec![0; a.len()];
        for ((key_a, i), (key_b, j)) in a.iter().zip(&b) {
            if key_a != key_b {
                return None;
            }
            color_of_semantic[*i as usize] = *j;
        }
        Some(Self { color_of_semantic })
    }
}
