//! The one in-memory mesh type every loader produces.

use glam::Vec3;

/// A triangle mesh on the CPU, in the file's own coordinates (Replica: metres, z up).
///
/// Every loader (Replica PLY, glTF, OBJ) produces this type and then calls
/// `sanity_check` so that later stages can index without checks.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CpuMesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Per-vertex normals (same length as `positions`).
    pub normals: Vec<Vec3>,
    /// Per-vertex colours, RGB 8 bit (same length as `positions`).
    pub colors: Vec<[u8; 3]>,
    /// Triangles as vertex indices, counter-clockwise from the front.
    pub triangles: Vec<[u32; 3]>,
    /// Instance id of every triangle (0 = void / unlabelled).
    pub triangle_instance_ids: Vec<u32>,
    /// For every triangle, the index of the face of the source file it came from
    /// (a Replica quad `k` becomes triangles `2k` = (v0, v1, v2) and `2k + 1` = (v0, v2, v3)).
    pub triangle_source_faces: Vec<u32>,
    /// Number of faces (polygons) of the source file.
    pub num_source_faces: u32,
}
