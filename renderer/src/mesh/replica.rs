//! Replica's quad meshes (`mesh.ply`, `habitat/mesh_semantic.ply`): the in-memory quad type, the
//! writer with the byte layout of docs/replica-format.md 2.2/2.3, and the reader.

use std::path::Path;

use glam::{DVec3, Vec3};

use super::cpu_mesh::{MeshBounds, check_finite, check_indices, check_len, vertex_normals};
use super::ply::{PlyData, PlyFaces, PlyOptions, read_ply_data};
use super::{CpuMesh, MeshError, SanityError};

/// Header of `mesh.ply` (docs/replica-format.md 2.2), without the counts.
const VERTEX_PROPERTIES: &str = "property float x\nproperty float y\nproperty float z\n\
property float nx\nproperty float ny\nproperty float nz\n\
property uchar red\nproperty uchar green\nproperty uchar blue\n";

/// Bytes per vertex record: 6 `f32` + 3 `u8`.
pub const VERTEX_RECORD_BYTES: usize = 27;
/// Bytes per `mesh.ply` face record: `u8` count + 4 `i32`.
pub const MESH_FACE_RECORD_BYTES: usize = 17;
/// Bytes per `mesh_semantic.ply` face record: `u8` count + 4 `i32` + `u16` object id.
pub const SEMANTIC_FACE_RECORD_BYTES: usize = 19;

/// A Replica quad mesh with per-vertex normals and colours and a per-quad object (instance) id,
/// quads in file order.
///
/// Write it as `mesh.ply` with [`Self::write_mesh_ply`] (the ids are not stored there) or as
/// `habitat/mesh_semantic.ply` with [`Self::write_semantic_ply`]; read either with
/// [`Self::read_ply`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReplicaQuadMesh {
    /// Vertex positions (metres, Replica z-up world).
    pub positions: Vec<[f32; 3]>,
    /// Per-vertex normals.
    pub normals: Vec<[f32; 3]>,
    /// Per-vertex RGB colours.
    pub colors: Vec<[u8; 3]>,
    /// Quads as vertex indices; edge `e` runs from corner `e` to corner `(e + 1) % 4`.
    pub quads: Vec<[u32; 4]>,
    /// Object (instance) id of every quad (0 = void). All 0 when read from a file without
    /// `object_id` (`mesh.ply`).
    pub quad_object_ids: Vec<u16>,
}

impl ReplicaQuadMesh {
    /// Number of vertices.
    pub fn num_vertices(&self) -> usize {
        self.positions.len()
    }

    /// Number of quads.
    pub fn num_quads(&self) -> usize {
        self.quads.len()
    }

    /// Checks array lengths, index ranges and that positions and normals are finite.
    ///
    /// # Errors
    /// The first problem found, naming the array and index.
    pub fn sanity_check(&self) -> Result<(), SanityError> {
        let num_vertices = self.positions.len();
        check_len("normals", self.normals.len(), num_vertices, "vertex")?;
        check_len("colors", self.colors.len(), num_vertices, "vertex")?;
        check_len(
            "quad_object_ids",
            self.quad_object_ids.len(),
            self.quads.len(),
            "quad",
        )?;
        check_finite("positions", &self.positions)?;
        check_finite("normals", &self.normals)?;
        check_indices("quad", &self.quads, num_vertices)
    }

    /// Bounding box of the vertex positions, `None` without vertices.
    pub fn bounds(&self) -> Option<MeshBounds> {
        MeshBounds::enclosing(self.positions.iter().map(|&p| Vec3::from_array(p)))
    }

    /// The centroid (mean of the four corners, summed in f64) of every quad, in file order.
    /// Out-of-range indices (a mesh that fails [`Self::sanity_check`]) give NaN.
    pub fn quad_centroids(&self) -> Vec<Vec3> {
        self.quads
            .iter()
            .map(|quad| {
                let sum = quad.iter().fold(DVec3::ZERO, |acc, &i| {
                    acc + self
                        .positions
                        .get(i as usize)
                        .map_or(DVec3::NAN, |p| Vec3::from_array(*p).as_dvec3())
                });
                (sum * 0.25).as_vec3()
            })
            .collect()
    }

    /// Converts into a triangle mesh: quad `k` becomes triangles `2k` = (v0, v1, v2) and
    /// `2k + 1` = (v0, v2, v3), both with the quad's object id and source face `k`.
    pub fn into_cpu_mesh(self) -> CpuMesh {
        let num_quads = self.quads.len();
        let mut triangles = Vec::with_capacity(2 * num_quads);
        let mut triangle_instance_ids = Vec::with_capacity(2 * num_quads);
        let mut triangle_source_faces = Vec::with_capacity(2 * num_quads);
        for (k, ([a, b, c, d], &id)) in self.quads.iter().zip(&self.quad_object_ids).enumerate() {
            triangles.push([*a, *b, *c]);
            triangles.push([*a, *c, *d]);
            triangle_instance_ids.push(u32::from(id));
            triangle_instance_ids.push(u32::from(id));
            #[expect(
                clippy::cast_possible_truncation,
                reason = "quads come from files with at most u32::MAX faces"
            )]
            let k = k as u32;
            triangle_source_faces.push(k);
            triangle_source_faces.push(k);
        }
        CpuMesh {
            // These collects reuse the allocations ([f32; 3] and Vec3 have the same layout).
            positions: self.positions.into_iter().map(Vec3::from_array).collect(),
            normals: self.normals.into_iter().map(Vec3::from_array).collect(),
            colors: self.colors,
            triangles,
            triangle_instance_ids,
            triangle_source_faces,
            num_source_faces: u32::try_from(num_quads).unwrap_or(u32::MAX),
        }
    }

    /// Reads `mesh.ply` or `habitat/mesh_semantic.ply`: `binary_little_endian`, every face a
    /// quad. The exact Replica layout takes a direct fast path; other layouts (extra
    /// properties, doubles, alpha, ...) go through `ply-rs-bw`. Missing normals are computed
    /// (area-weighted), missing colours are white, a missing `object_id` gives 0.
    ///
    /// # Errors
    /// [`MeshError`] naming the file and the element/index at fault: not binary little endian,
    /// missing or mistyped properties, truncated data, a face that is not a quad, out-of-range
    /// indices, non-finite positions, object ids above 65535.
    pub fn read_ply(path: &Path) -> Result<Self, MeshError> {
        Self::read_ply_with(path, PlyOptions::REPLICA)
    }

    /// [`Self::read_ply`] with explicit options (e.g. `fast_path: false` to force `ply-rs-bw`,
    /// `require_binary_little_endian: false` to accept ASCII quad meshes).
    ///
    /// # Errors
    /// As [`Self::read_ply`].
    pub fn read_ply_with(path: &Path, options: PlyOptions) -> Result<Self, MeshError> {
        let data = read_ply_data(path, options)?;
        let mesh = Self::from_ply_data(data)?;
        mesh.sanity_check().map_err(|source| MeshError::Sanity {
            source,
            path: path.to_path_buf(),
        })?;
        Ok(mesh)
    }

    fn from_ply_data(data: PlyData) -> Result<Self, MeshError> {
        let PlyData {
            path,
            positions,
            normals,
            colors,
            faces,
            object_ids,
        } = data;
        let quads = match faces {
            PlyFaces::Quads(q) => q,
            PlyFaces::Polygons { starts, .. } => {
                let (face, num_corners) = starts
                    .windows(2)
                    .map(|w| (w[1] - w[0]) as usize)
                    .enumerate()
                    .find(|&(_, n)| n != 4)
                    .unwrap_or((0, 0));
                return Err(MeshError::FaceSize {
                    face,
                    num_corners,
                    expected: "4 (a quad)",
                    path,
                });
            }
        };
        let quad_object_ids = match object_ids {
            None => vec![0; quads.len()],
            Some(ids) => {
                let mut narrow = Vec::with_capacity(ids.len());
                for (face, id) in ids.into_iter().enumerate() {
                    let Ok(id) = u16::try_from(id) else {
                        return Err(MeshError::ObjectIdRange {
                            face,
                            value: i64::from(id),
                            max: u64::from(u16::MAX),
                            path,
                        });
                    };
                    narrow.push(id);
                }
                narrow
            }
        };
        let computed = || {
            let p: Vec<Vec3> = positions.iter().copied().map(Vec3::from_array).collect();
            let t: Vec<[u32; 3]> = quads
                .iter()
                .flat_map(|&[a, b, c, d]| [[a, b, c], [a, c, d]])
                .collect();
            vertex_normals(&p, &t)
        };
        let normals = match normals {
            Some(mut n) => {
                if has_non_finite(&n) {
                    repair_normals(&mut n, &computed());
                }
                n
            }
            None => computed().into_iter().map(|n| n.to_array()).collect(),
        };
        let colors = colors.unwrap_or_else(|| vec![[255; 3]; positions.len()]);
        Ok(Self {
            positions,
            normals,
            colors,
            quads,
            quad_object_ids,
        })
    }

    /// Writes `mesh.ply` (docs/replica-format.md 2.2): `binary_little_endian`, 27-byte vertices
    /// (x y z nx ny nz float, red green blue uchar), 17-byte faces
    /// (`property list uchar int vertex_indices`, always 4). The object ids are not written.
    /// Atomic: a temporary file in the same folder is renamed over `path`.
    ///
    /// # Errors
    /// If the mesh fails [`Self::sanity_check`] (or has more than `i32::MAX` vertices), or on IO
    /// errors.
    pub fn write_mesh_ply(&self, path: &Path) -> Result<(), MeshError> {
        self.write(path, false)
    }

    /// Writes `habitat/mesh_semantic.ply` (docs/replica-format.md 2.3): as [`Self::write_mesh_ply`]
    /// plus `property ushort object_id` after the index list, 19-byte faces.
    ///
    /// # Errors
    /// As [`Self::write_mesh_ply`].
    pub fn write_semantic_ply(&self, path: &Path) -> Result<(), MeshError> {
        self.write(path, true)
    }

    /// The header text written by [`Self::write_mesh_ply`] (`semantic == false`) or
    /// [`Self::write_semantic_ply`].
    pub fn ply_header(&self, semantic: bool) -> String {
        let id_line = if semantic {
            "property ushort object_id\n"
        } else {
            ""
        };
        format!(
            "ply\nformat binary_little_endian 1.0\nelement vertex {}\n{VERTEX_PROPERTIES}\
             element face {}\nproperty list uchar int vertex_indices\n{id_line}end_header\n",
            self.positions.len(),
            self.quads.len()
        )
    }

    fn write(&self, path: &Path, semantic: bool) -> Result<(), MeshError> {
        let sanity = |source| MeshError::Sanity {
            source,
            path: path.to_path_buf(),
        };
        self.sanity_check().map_err(sanity)?;
        if self.positions.len() > i32::MAX as usize {
            return Err(sanity(SanityError::TooManyVertices {
                num_vertices: self.positions.len(),
                max: i32::MAX as usize,
            }));
        }
        let io = |action| {
            move |source| MeshError::Io {
                action,
                source,
                path: path.to_path_buf(),
            }
        };
        schema::io::write_durable_with(path, |out| {
            out.write_all(self.ply_header(semantic).as_bytes())?;
            let mut record = [0_u8; VERTEX_RECORD_BYTES];
            for ((p, n), c) in self.positions.iter().zip(&self.normals).zip(&self.colors) {
                for (i, v) in p.iter().chain(n).enumerate() {
                    record[4 * i..4 * i + 4].copy_from_slice(&v.to_le_bytes());
                }
                record[24..27].copy_from_slice(c);
                out.write_all(&record)?;
            }
            let mut face = [0_u8; SEMANTIC_FACE_RECORD_BYTES];
            face[0] = 4;
            let face_len = if semantic {
                SEMANTIC_FACE_RECORD_BYTES
            } else {
                MESH_FACE_RECORD_BYTES
            };
            for (quad, id) in self.quads.iter().zip(&self.quad_object_ids) {
                for (i, v) in quad.iter().enumerate() {
                    // Indices are below i32::MAX (checked above): the `int` bytes equal the u32 bytes.
                    face[1 + 4 * i..5 + 4 * i].copy_from_slice(&v.to_le_bytes());
                }
                face[17..19].copy_from_slice(&id.to_le_bytes());
                out.write_all(&face[..face_len])?;
            }
            Ok(())
        })
        .map_err(io("write"))?;
        Ok(())
    }
}

/// Converts validated PLY data into a triangle mesh: quads split (v0, v1, v2), (v0, v2, v3),
/// other polygons fan-triangulated (v0, vi, vi+1).
pub(crate) fn ply_data_into_cpu_mesh(data: PlyData) -> Result<CpuMesh, MeshError> {
    let PlyData {
        path,
        positions,
        normals,
        colors,
        faces,
        object_ids,
    } = data;
    let num_faces = faces.len();
    let num_source_faces = u32::try_from(num_faces).map_err(|_| MeshError::Sanity {
        source: SanityError::TooManyVertices {
            num_vertices: num_faces,
            max: u32::MAX as usize,
        },
        path: path.clone(),
    })?;
    let id_of = |face: usize| {
        object_ids
            .as_ref()
            .and_then(|ids| ids.get(face))
            .copied()
            .unwrap_or(0)
    };
    let (triangles, triangle_instance_ids, triangle_source_faces) = match faces {
        PlyFaces::Quads(quads) => {
            let mut triangles = Vec::with_capacity(2 * quads.len());
            let mut ids = Vec::with_capacity(2 * quads.len());
            let mut sources = Vec::with_capacity(2 * quads.len());
            for (k, &[a, b, c, d]) in quads.iter().enumerate() {
                triangles.push([a, b, c]);
                triangles.push([a, c, d]);
                let id = id_of(k);
                ids.extend([id, id]);
                // k < num_faces <= u32::MAX, checked above.
                let k = u32::try_from(k).unwrap_or(u32::MAX);
                sources.extend([k, k]);
            }
            (triangles, ids, sources)
        }
        PlyFaces::Polygons { starts, indices } => {
            let num_triangles = indices.len().saturating_sub(2 * num_faces);
            let mut triangles = Vec::with_capacity(num_triangles);
            let mut ids = Vec::with_capacity(num_triangles);
            let mut sources = Vec::with_capacity(num_triangles);
            for (k, w) in starts.windows(2).enumerate() {
                let Some(corners) = indices.get(w[0] as usize..w[1] as usize) else {
                    continue;
                };
                let id = id_of(k);
                let k = u32::try_from(k).unwrap_or(u32::MAX);
                for pair in corners[1..].windows(2) {
                    triangles.push([corners[0], pair[0], pair[1]]);
                    ids.push(id);
                    sources.push(k);
                }
            }
            (triangles, ids, sources)
        }
    };
    let num_vertices = positions.len();
    let positions: Vec<Vec3> = positions.into_iter().map(Vec3::from_array).collect();
    let normals = match normals {
        Some(mut n) => {
            if has_non_finite(&n) {
                repair_normals(&mut n, &vertex_normals(&positions, &triangles));
            }
            n.into_iter().map(Vec3::from_array).collect()
        }
        None => vertex_normals(&positions, &triangles),
    };
    let mesh = CpuMesh {
        positions,
        normals,
        colors: colors.unwrap_or_else(|| vec![[255; 3]; num_vertices]),
        triangles,
        triangle_instance_ids,
        triangle_source_faces,
        num_source_faces,
    };
    mesh.sanity_check()
        .map_err(|source| MeshError::Sanity { source, path })?;
    Ok(mesh)
}

fn has_non_finite(normals: &[[f32; 3]]) -> bool {
    normals.iter().flatten().any(|c| !c.is_finite())
}

/// Replaces NaN or infinite file normals by the computed ones (a bad normal should not make a
/// whole scene unloadable; positions, in contrast, are rejected).
fn repair_normals(normals: &mut [[f32; 3]], computed: &[Vec3]) {
    for (n, c) in normals.iter_mut().zip(computed) {
        if !n.iter().all(|v| v.is_finite()) {
            *n = c.to_array();
        }
    }
}
