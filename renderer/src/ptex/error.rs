//! Errors reading or assembling PTex data.

use std::path::{Path, PathBuf};

/// Errors reading or assembling PTex data. Messages name the file, the place and what was
/// expected.
#[derive(Debug, thiserror::Error)]
pub enum PtexError {
    /// A file could not be read.
    #[error("cannot read {path:?}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The IO error.
        source: std::io::Error,
    },
    /// `parameters.json` is not valid JSON.
    #[error("invalid JSON at line {line}, column {column} in {path:?}: {message}")]
    Json {
        /// Line of the error (1-based).
        line: usize,
        /// Column of the error (1-based).
        column: usize,
        /// What serde_json reported.
        message: String,
        /// The file.
        path: PathBuf,
    },
    /// A key of `parameters.json` is missing or has the wrong type.
    #[error("key {key:?} in {path:?}: expected {expected}")]
    Parameter {
        /// The JSON key (a top-level key).
        key: &'static str,
        /// What was expected.
        expected: &'static str,
        /// The file.
        path: PathBuf,
    },
    /// An atlas file does not hold `dim x dim` RGB half-float texels.
    #[error("atlas of {num_bytes} bytes is not dim x dim x 6 bytes (RGB half floats) in {path:?}")]
    AtlasSize {
        /// File size in bytes.
        num_bytes: u64,
        /// The file.
        path: PathBuf,
    },
    /// `sorted_faces.bin` ends early.
    #[error(
        "sorted_faces.bin ends at byte {num_bytes}, expected {expected} at byte {offset} in {path:?}"
    )]
    SortedFacesTruncated {
        /// Byte offset where the read started.
        offset: u64,
        /// What was being read.
        expected: &'static str,
        /// File size in bytes.
        num_bytes: u64,
        /// The file.
        path: PathBuf,
    },
    /// The blocks of `sorted_faces.bin` do not cover the faces of `mesh.ply` exactly once.
    #[error(
        "sorted faces: block {block}, position {position}: face {face} {problem} ({num_faces} faces in mesh.ply)"
    )]
    SortedFacesFace {
        /// Block (sub-mesh) index.
        block: usize,
        /// Position within the block.
        position: usize,
        /// The face index found there.
        face: u32,
        /// What is wrong with it.
        problem: &'static str,
        /// Number of faces of `mesh.ply`.
        num_faces: usize,
    },
    /// The blocks do not add up to the face count of `mesh.ply`.
    #[error("sorted faces list {num_listed} faces, mesh.ply has {num_faces}")]
    SortedFacesCount {
        /// Sum of the block sizes.
        num_listed: u64,
        /// Number of faces of `mesh.ply`.
        num_faces: usize,
    },
    /// The number of atlases differs from the number of sub-meshes.
    #[error("{num_atlases} atlases for {num_sub_meshes} sub-meshes")]
    AtlasCount {
        /// Atlases given.
        num_atlases: usize,
        /// Sub-meshes (blocks) given.
        num_sub_meshes: usize,
    },
    /// An atlas has fewer tiles than its sub-mesh has faces, or is smaller than one tile.
    #[error(
        "atlas {sub_mesh} ({dim} x {dim} texels, tile size {tile_size}) holds {num_tiles} tiles, its sub-mesh has {num_faces} faces"
    )]
    AtlasTooSmall {
        /// Sub-mesh index.
        sub_mesh: usize,
        /// Atlas side in texels.
        dim: u32,
        /// Tile side in texels.
        tile_size: u32,
        /// Tiles the atlas holds.
        num_tiles: u64,
        /// Faces of the sub-mesh.
        num_faces: usize,
    },
    /// The mesh given for PTex is not made of quads split as (v0,v1,v2), (v0,v2,v3).
    #[error(
        "mesh face {face}: {problem} (PTex needs a quad mesh, triangles 2k and 2k+1 from quad k)"
    )]
    NotQuads {
        /// Source face index.
        face: usize,
        /// What is wrong.
        problem: &'static str,
    },
    /// A quad refers to a vertex that does not exist.
    #[error("quad {quad}: vertex index {index} out of bounds for {num_vertices} vertices")]
    VertexIndex {
        /// Quad index.
        quad: usize,
        /// The bad index.
        index: u32,
        /// Number of vertices.
        num_vertices: usize,
    },
}

pub(super) fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> PtexError + '_ {
    move |source| PtexError::Io {
        path: path.to_path_buf(),
        source,
    }
}
