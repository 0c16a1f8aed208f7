//! Errors of mesh loading, writing and validation.

use std::path::PathBuf;

/// A structural problem of an in-memory mesh, found by [`crate::CpuMesh::sanity_check`] or
/// [`crate::mesh::ReplicaQuadMesh::sanity_check`].
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SanityError {
    /// A per-vertex or per-face array has the wrong length.
    #[error("{array} has {actual} entries, expected {expected} (one per {per})")]
    LengthMismatch {
        /// Name of the array (`normals`, `colors`, ...).
        array: &'static str,
        /// Its length.
        actual: usize,
        /// The length it must have.
        expected: usize,
        /// What it is indexed by (`vertex`, `triangle`, `quad`).
        per: &'static str,
    },
    /// A face refers to a vertex that does not exist.
    #[error(
        "{face_kind} {face} corner {corner} refers to vertex {vertex}, but there are only {num_vertices} vertices"
    )]
    IndexOutOfRange {
        /// `triangle` or `quad`.
        face_kind: &'static str,
        /// Index of the face.
        face: usize,
        /// Corner of the face (0-based).
        corner: usize,
        /// The offending vertex index.
        vertex: u32,
        /// Number of vertices of the mesh.
        num_vertices: usize,
    },
    /// A position or normal is NaN or infinite.
    #[error("{array} of vertex {vertex} is not finite: {value:?}")]
    NonFinite {
        /// `positions` or `normals`.
        array: &'static str,
        /// Index of the vertex.
        vertex: usize,
        /// The value found.
        value: [f32; 3],
    },
    /// A triangle's source face is not below `num_source_faces`.
    #[error(
        "triangle {triangle} comes from source face {source_face}, but num_source_faces is {num_source_faces}"
    )]
    SourceFaceOutOfRange {
        /// Index of the triangle.
        triangle: usize,
        /// Its source face.
        source_face: u32,
        /// The declared number of source faces.
        num_source_faces: u32,
    },
    /// More vertices than 32-bit (or, for the PLY writer, signed 32-bit) indices can address.
    #[error("{num_vertices} vertices are more than {max} indices can address")]
    TooManyVertices {
        /// Number of vertices.
        num_vertices: usize,
        /// The largest allowed count.
        max: usize,
    },
}

/// Everything that can go wrong when loading or writing a mesh file.
///
/// Messages name what is wrong, where (element, index, property) and the file, last.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// The file could not be read or written.
    #[error("I/O error ({action}) for {path:?}")]
    Io {
        /// What was being done (`read`, `create temporary file`, `write`, `rename`).
        action: &'static str,
        /// The OS error.
        source: std::io::Error,
        /// The file.
        path: PathBuf,
    },
    /// The file has zero bytes.
    #[error("file is empty (0 bytes), expected a mesh: {path:?}")]
    EmptyFile {
        /// The file.
        path: PathBuf,
    },
    /// The extension is not one of `.ply`, `.gltf`, `.glb`, `.obj`.
    #[error(
        "unsupported mesh file extension {extension:?} (expected .ply, .gltf, .glb or .obj) for {path:?}"
    )]
    UnsupportedExtension {
        /// The extension found (empty if none).
        extension: String,
        /// The file.
        path: PathBuf,
    },
    /// The PLY header could not be parsed.
    #[error("invalid PLY header: {message} in {path:?}")]
    PlyHeader {
        /// The parser's message.
        message: String,
        /// The file.
        path: PathBuf,
    },
    /// The PLY payload (element data) could not be parsed.
    #[error("invalid PLY data in element '{element}': {message} in {path:?}")]
    PlyPayload {
        /// The element being read.
        element: String,
        /// The parser's message.
        message: String,
        /// The file.
        path: PathBuf,
    },
    /// The PLY file is not `binary_little_endian` where Replica requires it.
    #[error("PLY format is {found}, but Replica meshes must be binary_little_endian in {path:?}")]
    NotBinaryLittleEndian {
        /// The format found (`ascii`, `binary_big_endian`).
        found: String,
        /// The file.
        path: PathBuf,
    },
    /// A required PLY element is missing.
    #[error("PLY header has no element '{element}' in {path:?}")]
    MissingElement {
        /// The element name.
        element: &'static str,
        /// The file.
        path: PathBuf,
    },
    /// The `face` element is declared before the `vertex` element.
    #[error(
        "PLY element '{first}' is declared before element '{second}'; expected 'vertex' first, then 'face' in {path:?}"
    )]
    ElementOrder {
        /// The element that comes first.
        first: String,
        /// The element that should have come first.
        second: String,
        /// The file.
        path: PathBuf,
    },
    /// A required PLY property is missing.
    #[error("PLY element '{element}' has no property '{property}' in {path:?}")]
    MissingProperty {
        /// The element.
        element: &'static str,
        /// The property expected.
        property: &'static str,
        /// The file.
        path: PathBuf,
    },
    /// A PLY property has a type the loader does not accept.
    #[error(
        "PLY property '{property}' of element '{element}' has type {found}, expected {expected} in {path:?}"
    )]
    PropertyType {
        /// The element.
        element: &'static str,
        /// The property.
        property: String,
        /// The type found in the header.
        found: String,
        /// The types accepted.
        expected: &'static str,
        /// The file.
        path: PathBuf,
    },
    /// The binary payload ends early.
    #[error(
        "file is truncated: it ends inside {element} {index} of {count} ({available} bytes of data after the header, {needed} needed) in {path:?}"
    )]
    Truncated {
        /// The element being read.
        element: &'static str,
        /// Index of the first incomplete element.
        index: usize,
        /// Number of elements declared.
        count: usize,
        /// Payload bytes present.
        available: u64,
        /// Payload bytes needed.
        needed: u64,
        /// The file.
        path: PathBuf,
    },
    /// A vertex position is NaN or infinite.
    #[error("vertex {vertex} has a non-finite position {position:?} in {path:?}")]
    NonFinitePosition {
        /// Index of the vertex.
        vertex: usize,
        /// The position read.
        position: [f32; 3],
        /// The file.
        path: PathBuf,
    },
    /// A face refers to a vertex that does not exist (or a negative index).
    #[error(
        "face {face} corner {corner} refers to vertex {vertex}, but there are only {num_vertices} vertices in {path:?}"
    )]
    FaceIndexOutOfRange {
        /// Index of the face.
        face: usize,
        /// Corner within the face.
        corner: usize,
        /// The index read.
        vertex: i64,
        /// Number of vertices.
        num_vertices: usize,
        /// The file.
        path: PathBuf,
    },
    /// A face has a vertex count that is not allowed here.
    #[error("face {face} has {num_corners} vertices, expected {expected} in {path:?}")]
    FaceSize {
        /// Index of the face.
        face: usize,
        /// Its number of corners.
        num_corners: usize,
        /// What was expected (`4 (a quad)`, `at least 3`).
        expected: &'static str,
        /// The file.
        path: PathBuf,
    },
    /// A face `object_id` is negative or too large.
    #[error("face {face} has object_id {value}, expected 0..={max} in {path:?}")]
    ObjectIdRange {
        /// Index of the face.
        face: usize,
        /// The value read.
        value: i64,
        /// The largest allowed id.
        max: u64,
        /// The file.
        path: PathBuf,
    },
    /// A mesh about to be written, or just loaded, is inconsistent.
    #[error("invalid mesh {path:?}")]
    Sanity {
        /// What is wrong.
        source: SanityError,
        /// The file.
        path: PathBuf,
    },
    /// The glTF file could not be imported.
    #[error("cannot import glTF {path:?}")]
    Gltf {
        /// The gltf crate's error.
        source: ::gltf::Error,
        /// The file.
        path: PathBuf,
    },
    /// A glTF primitive is unusable.
    #[error("glTF mesh {mesh} primitive {primitive} (node {node}): {problem} in {path:?}")]
    GltfPrimitive {
        /// Node index.
        node: usize,
        /// Mesh index.
        mesh: usize,
        /// Primitive index within the mesh.
        primitive: usize,
        /// What is wrong.
        problem: String,
        /// The file.
        path: PathBuf,
    },
    /// A glTF node is unusable (bad `extras.instance_id`, a cycle in the node tree).
    #[error("glTF node {node}: {problem} in {path:?}")]
    GltfNode {
        /// Node index.
        node: usize,
        /// What is wrong.
        problem: String,
        /// The file.
        path: PathBuf,
    },
    /// The OBJ file could not be loaded.
    #[error("cannot load OBJ {path:?}")]
    Obj {
        /// The tobj error.
        source: ::tobj::LoadError,
        /// The file.
        path: PathBuf,
    },
    /// The OBJ's material library (`mtllib`) is missing or malformed.
    #[error(
        "cannot load the material library {mtl:?} of the OBJ (needed for its texture): {message} in {path:?}"
    )]
    ObjMaterial {
        /// The `mtllib` named in the OBJ (empty if it names none).
        mtl: String,
        /// What tobj reported.
        message: String,
        /// The OBJ file.
        path: PathBuf,
    },
    /// A texture image (`map_Kd`) is missing or cannot be decoded.
    #[error("cannot load texture {texture:?} of material {material:?}: {message} (OBJ {path:?})")]
    Texture {
        /// The texture file.
        texture: PathBuf,
        /// The material naming it.
        material: String,
        /// What went wrong.
        message: String,
        /// The OBJ file.
        path: PathBuf,
    },
    /// A textured object has no texture coordinates (`vt`) on its faces.
    #[error(
        "object {object:?} uses texture {texture:?} but its faces have no texture coordinates (`f v/vt`) in {path:?}"
    )]
    TexCoords {
        /// The object/group name.
        object: String,
        /// The texture file.
        texture: PathBuf,
        /// The OBJ file.
        path: PathBuf,
    },
    /// An OBJ face or line index is 0, or reaches past the elements it can refer to.
    #[error(
        "line {line}: {kind} index {index} is out of range: {available} can be referred to there (OBJ indices start at 1; a negative one counts back from the last read) in {path:?}"
    )]
    ObjIndex {
        /// The line (1-based).
        line: usize,
        /// `vertex`, `texture coordinate` or `normal`.
        kind: &'static str,
        /// The index read.
        index: i64,
        /// How many elements of that kind the index may refer to (the file's count for a
        /// positive index, the count read so far for a negative one).
        available: usize,
        /// The OBJ file.
        path: PathBuf,
    },
    /// The OBJ instance sidecar JSON is malformed.
    #[error(
        "invalid OBJ instance sidecar (expected a JSON object mapping object/group names to unsigned integer instance ids): {message} in {path:?}"
    )]
    ObjSidecar {
        /// What is wrong.
        message: String,
        /// The sidecar file.
        path: PathBuf,
    },
}
