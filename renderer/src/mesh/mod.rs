//! CPU mesh loading: Replica PLY, glTF 2.0 and OBJ, all into [`CpuMesh`], and the Replica PLY
//! writer ([`ReplicaQuadMesh`]).
//!
//! - [`load_mesh`] dispatches on the extension (`.ply`, `.gltf`, `.glb`, `.obj`).
//! - [`load_replica_ply`]: Replica `mesh.ply` (instance id 0 everywhere) or
//!   `habitat/mesh_semantic.ply` (per-face `object_id`, `ushort`, `int` or `uint`);
//!   `binary_little_endian` required. [`load_ply`] accepts any PLY encoding and triangles or
//!   polygons too. Faces: quad `k` becomes triangles `2k` = (v0, v1, v2) and `2k + 1` =
//!   (v0, v2, v3); other sizes are fan-triangulated (v0, vi, vi+1) (docs/replica-format.md 2.1).
//! - [`ReplicaQuadMesh::read_ply`] reads the same files into quads in file order (PTex, per-face
//!   centroids); [`ReplicaQuadMesh::write_mesh_ply`] / [`ReplicaQuadMesh::write_semantic_ply`]
//!   write them byte for byte in the layout of docs/replica-format.md 2.2/2.3.
//!
//! - [`load_gltf`]: glTF 2.0 nodes and primitives, instance ids from node `extras`
//!   `{"instance_id": n}`; details on [`load_gltf`].
//! - [`load_textured_obj`]: a textured OBJ (3RScan's `mesh.refined.v2.obj`), colours sampled
//!   from its `map_Kd` texture per vertex; [`TexturedObj`] writes one.
//! - [`load_obj`]: one instance per object/group, ids from the sidecar
//!   `<file>.instances.json` (`{"name": id, ...}`), else 1, 2, 3, ... in file order.
//!
//! Non-finite positions are errors; non-finite normals in a file are replaced by computed
//! (area-weighted) normals. Every loader ends with [`CpuMesh::sanity_check`]. Errors are [`MeshError`]s that name the file
//! and the element/index at fault; malformed input never panics.

mod cpu_mesh;
mod error;
mod gltf;
mod obj;
mod obj_write;
mod ply;
mod replica;

use std::path::Path;

pub use self::gltf::load_gltf;
pub use cpu_mesh::{CpuMesh, MeshBounds};
pub use error::{MeshError, SanityError};
pub use obj::{load_obj, load_textured_obj, obj_sidecar_path};
pub use obj_write::{TexturedObj, TexturedObjFiles};
pub use ply::PlyOptions;
pub use replica::{
    MESH_FACE_RECORD_BYTES, ReplicaQuadMesh, SEMANTIC_FACE_RECORD_BYTES, VERTEX_RECORD_BYTES,
};

/// Loads a Replica PLY (`mesh.ply` or `habitat/mesh_semantic.ply`, `binary_little_endian`) into a
/// triangle mesh.
///
/// # Errors
/// See [`MeshError`]; in particular [`MeshError::NotBinaryLittleEndian`] for ASCII files.
pub fn load_replica_ply(path: &Path) -> Result<CpuMesh, MeshError> {
    load_ply_with(path, PlyOptions::REPLICA)
}

/// Loads any PLY triangle/polygon mesh (ASCII or binary) into a triangle mesh. Per-face
/// `object_id` becomes the instance id (0 when absent); missing normals are computed, missing
/// colours are white.
///
/// # Errors
/// See [`MeshError`].
pub fn load_ply(path: &Path) -> Result<CpuMesh, MeshError> {
    load_ply_with(path, PlyOptions::GENERIC)
}

/// Loads a PLY file into a triangle mesh with explicit [`PlyOptions`].
///
/// # Errors
/// See [`MeshError`].
pub fn load_ply_with(path: &Path, options: PlyOptions) -> Result<CpuMesh, MeshError> {
    replica::ply_data_into_cpu_mesh(ply::read_ply_data(path, options)?)
}

/// Loads a mesh by extension: `.ply` ([`load_ply`]), `.gltf`/`.glb` and `.obj` (case-insensitive).
///
/// # Errors
/// [`MeshError::UnsupportedExtension`] for other extensions, else the loader's error.
pub fn load_mesh(path: &Path) -> Result<CpuMesh, MeshError> {
    let extension = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    match extension.as_str() {
        "ply" => load_ply(path),
        "gltf" | "glb" => load_gltf(path),
        "obj" => load_obj(path),
        _ => Err(MeshError::UnsupportedExtension {
            extension,
            path: path.to_path_buf(),
        }),
    }
}
