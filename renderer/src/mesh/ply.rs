//! PLY reading: header checks, a direct fast path for the exact Replica binary layout and a
//! general path over `ply-rs-bw` (typed [`PropertyAccess`], no hash map per element) for any
//! other layout or encoding.
//!
//! Accepted layouts (general path):
//! - element `vertex` with `x`, `y`, `z` (`float` or `double`), optional `nx`, `ny`, `nz`
//!   (`float`/`double`; computed from the faces when absent) and optional `red`, `green`, `blue`
//!   (`uchar`, or `float`/`double` in 0..1; white when absent). Other vertex properties are skipped.
//! - element `face` after `vertex`, with a list `vertex_indices` (or `vertex_index`) of any
//!   integer type, and an optional integer scalar `object_id` (the instance id). Other face
//!   properties and other elements are skipped.
//!
//! The fast path takes over when the file is `binary_little_endian` with exactly the layout of
//! docs/replica-format.md 2.2/2.3 (27- or 28-byte vertices, `list uchar int|uint vertex_indices`,
//! optional `ushort|int|uint object_id`) and every face is a quad; it gives the same result.

use std::fs::File;
use std::io::{BufRead, BufReader, Read, Seek as _, SeekFrom};
use std::path::{Path, PathBuf};

use ply_rs_bw::parser::{Parser, Reader};
use ply_rs_bw::ply::{
    BeginList, ElementDef, Encoding, Header, PropertyAccess, PropertyAccessResult, PropertyType,
    ScalarType,
};

use super::MeshError;

/// Faces of a PLY file, in file order.
#[derive(Debug)]
pub(crate) enum PlyFaces {
    /// Every face is a quad.
    Quads(Vec<[u32; 4]>),
    /// Faces of any size: face `k` has corners `indices[starts[k]..starts[k + 1]]`.
    Polygons {
        /// `num_faces + 1` offsets into `indices`.
        starts: Vec<u32>,
        /// All corners of all faces.
        indices: Vec<u32>,
    },
}

impl PlyFaces {
    pub(crate) fn len(&self) -> usize {
        match self {
            Self::Quads(q) => q.len(),
            Self::Polygons { starts, .. } => starts.len().saturating_sub(1),
        }
    }
}

/// The validated content of a PLY mesh file: every index in range, every position finite.
#[derive(Debug)]
pub(crate) struct PlyData {
    pub(crate) path: PathBuf,
    pub(crate) positions: Vec<[f32; 3]>,
    pub(crate) normals: Option<Vec<[f32; 3]>>,
    pub(crate) colors: Option<Vec<[u8; 3]>>,
    pub(crate) faces: PlyFaces,
    /// One per face when the file has `object_id`.
    pub(crate) object_ids: Option<Vec<u32>>,
}

/// How PLY files are read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PlyOptions {
    /// Reject any encoding but `binary_little_endian` (Replica's loaders do).
    pub require_binary_little_endian: bool,
    /// Use the direct reader for the exact Replica layout when the header matches. `false`
    /// forces the general `ply-rs-bw` path (for cross-checking and benchmarks); the result is
    /// the same.
    pub fast_path: bool,
}

impl PlyOptions {
    /// Replica files: binary little endian required, fast path on.
    pub const REPLICA: Self = Self {
        require_binary_little_endian: true,
        fast_path: true,
    };
    /// Any PLY encoding, fast path on.
    pub const GENERIC: Self = Self {
        require_binary_little_endian: false,
        fast_path: true,
    };
}

/// Reads and validates a PLY mesh file, streaming (the file is never held in memory whole).
pub(crate) fn read_ply_data(path: &Path, options: PlyOptions) -> Result<PlyData, MeshError> {
    let path_buf = || path.to_path_buf();
    let io = |action| {
        move |source| MeshError::Io {
            action,
            source,
            path: path.to_path_buf(),
        }
    };
    let file = File::open(path).map_err(io("open"))?;
    let file_len = file.metadata().map_err(io("read"))?.len();
    if file_len == 0 {
        return Err(MeshError::EmptyFile { path: path_buf() });
    }
    let mut reader = Reader::new(BufReader::with_capacity(1 << 16, file));
    let header = Parser::<SkipElement>::new()
        .read_header(&mut reader)
        .map_err(|e| MeshError::PlyHeader {
            message: header_message(&e.to_string()),
            path: path_buf(),
        })?;
    let data_offset = reader.get_mut().stream_position().map_err(io("read"))?;
    if options.require_binary_little_endian && header.encoding != Encoding::BinaryLittleEndian {
        return Err(MeshError::NotBinaryLittleEndian {
            found: header.encoding.to_string(),
            path: path_buf(),
        });
    }
    let layout = MeshLayout::from_header(path, &header)?;
    if let Some(fast) = FastLayout::from_header(&header).filter(|_| options.fast_path) {
        let available = file_len.saturating_sub(data_offset);
        if let Some(parsed) = read_fast(path, reader.get_mut(), available, &fast)? {
            return Ok(parsed);
        }
        // Some face is not a quad: start over on the general path.
        reader
            .get_mut()
            .seek(SeekFrom::Start(data_offset))
            .map_err(io("read"))?;
    }
    read_general(path, &mut reader, &header, &layout)
}

/// `ply-rs-bw`'s header error (`Line N: what\n\tString: 'the line'\n\tError: <Debug dump>`) on
/// one line: `Line N: what (the line reads "...")`, without the parser's internal state.
fn header_message(raw: &str) -> String {
    let without_dump = raw.split("\n\tError: ").next().unwrap_or(raw);
    let (what, line) = match without_dump.split_once("\n\tString: ") {
        Some((what, line)) => (what, Some(line)),
        None => (without_dump, None),
    };
    let what = what.replace("\n\t", " ").replace('\n', " ");
    match line {
        Some(line) => {
            let line = line.strip_prefix('\'').unwrap_or(line);
            let line = line.strip_suffix('\'').unwrap_or(line);
            format!(
                "{what} (the line reads {:?})",
                line.trim_end_matches(['\r', '\n'])
            )
        }
        None => what,
    }
}

// ---------------------------------------------------------------------------------------------
// Header checks.

/// What the general path reads, checked against the header.
struct MeshLayout {
    has_normals: bool,
    has_colors: bool,
    has_object_id: bool,
}

fn type_name(t: &PropertyType) -> String {
    fn scalar(s: &ScalarType) -> &'static str {
        match s {
            ScalarType::Char => "char",
            ScalarType::UChar => "uchar",
            ScalarType::Short => "short",
            ScalarType::UShort => "ushort",
            ScalarType::Int => "int",
            ScalarType::UInt => "uint",
            ScalarType::Float => "float",
            ScalarType::Double => "double",
        }
    }
    match t {
        PropertyType::Scalar(s) => scalar(s).to_owned(),
        PropertyType::List(c, s) => format!("list {} {}", scalar(c), scalar(s)),
    }
}

fn is_integer(s: &ScalarType) -> bool {
    !matches!(s, ScalarType::Float | ScalarType::Double)
}

impl MeshLayout {
    fn from_header(path: &Path, header: &Header) -> Result<Self, MeshError> {
        let path_buf = || path.to_path_buf();
        let position = |name: &str| header.elements.get_index_of(name);
        let Some(vertex_pos) = position("vertex") else {
            return Err(MeshError::MissingElement {
                element: "vertex",
                path: path_buf(),
            });
        };
        let Some(face_pos) = position("face") else {
            return Err(MeshError::MissingElement {
                element: "face",
                path: path_buf(),
            });
        };
        if face_pos < vertex_pos {
            return Err(MeshError::ElementOrder {
                first: "face".to_owned(),
                second: "vertex".to_owned(),
                path: path_buf(),
            });
        }
        let vertex = &header.elements[vertex_pos];
        let face = &header.elements[face_pos];

        let wrong_type = |element: &'static str, property: &str, t: &PropertyType, expected| {
            MeshError::PropertyType {
                element,
                property: property.to_owned(),
                found: type_name(t),
                expected,
                path: path_buf(),
            }
        };
        // A group of scalar properties that must all be present (`required`) or all absent.
        let group = |names: [&'static str; 3], required: bool, floats_only: bool| {
            let mut present = 0;
            for name in names {
                if let Some(p) = vertex.properties.get(name) {
                    present += 1;
                    let ok = match &p.data_type {
                        PropertyType::Scalar(ScalarType::Float | ScalarType::Double) => true,
                        PropertyType::Scalar(ScalarType::UChar) => !floats_only,
                        PropertyType::Scalar(_) | PropertyType::List(..) => false,
                    };
                    if !ok {
                        let expected = if floats_only {
                            "float or double"
                        } else {
                            "uchar, float or double"
                        };
                        return Err(wrong_type("vertex", name, &p.data_type, expected));
                    }
                }
            }
            if present == 0 && !required {
                return Ok(false);
            }
            match names.iter().find(|n| !vertex.properties.contains_key(**n)) {
                Some(missing) => Err(MeshError::MissingProperty {
                    element: "vertex",
                    property: missing,
                    path: path_buf(),
                }),
                None => Ok(true),
            }
        };
        group(["x", "y", "z"], true, true)?;
        let has_normals = group(["nx", "ny", "nz"], false, true)?;
        let has_colors = group(["red", "green", "blue"], false, false)?;

        let Some(indices) = ["vertex_indices", "vertex_index"]
            .iter()
            .find_map(|n| face.properties.get(*n))
        else {
            return Err(MeshError::MissingProperty {
                element: "face",
                property: "vertex_indices",
                path: path_buf(),
            });
        };
        match &indices.data_type {
            PropertyType::List(count, index) if is_integer(count) && is_integer(index) => {}
            t => {
                return Err(wrong_type(
                    "face",
                    &indices.name,
                    t,
                    "a list of integers (e.g. list uchar int)",
                ));
            }
        }
        let has_object_id = match face.properties.get("object_id") {
            None => false,
            Some(p) => match &p.data_type {
                PropertyType::Scalar(s) if is_integer(s) => true,
                t => {
                    return Err(wrong_type(
                        "face",
                        "object_id",
                        t,
                        "an integer scalar (ushort, int or uint)",
                    ));
                }
            },
        };
        Ok(Self {
            has_normals,
            has_colors,
            has_object_id,
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Fast path: the exact Replica binary layout.

struct FastLayout {
    num_vertices: usize,
    num_faces: usize,
    vertex_stride: usize,
    signed_indices: bool,
    object_id: Option<ScalarType>,
    face_stride: usize,
}

impl FastLayout {
    fn from_header(header: &Header) -> Option<Self> {
        if header.encoding != Encoding::BinaryLittleEndian || header.elements.len() != 2 {
            return None;
        }
        let (vertex, face) = (&header.elements[0], &header.elements[1]);
        if vertex.name != "vertex" || face.name != "face" {
            return None;
        }
        let float = PropertyType::Scalar(ScalarType::Float);
        let uchar = PropertyType::Scalar(ScalarType::UChar);
        let expected: [(&str, &PropertyType); 9] = [
            ("x", &float),
            ("y", &float),
            ("z", &float),
            ("nx", &float),
            ("ny", &float),
            ("nz", &float),
            ("red", &uchar),
            ("green", &uchar),
            ("blue", &uchar),
        ];
        let props: Vec<_> = vertex.properties.values().collect();
        let vertex_stride = match props.len() {
            9 => 27,
            10 if props[9].name == "alpha" && props[9].data_type == uchar => 28,
            _ => return None,
        };
        if !props
            .iter()
            .zip(expected)
            .all(|(p, (name, t))| p.name == name && &p.data_type == t)
        {
            return None;
        }
        let face_props: Vec<_> = face.properties.values().collect();
        let first = face_props.first()?;
        let signed_indices = match (&first.name[..], &first.data_type) {
            ("vertex_indices", PropertyType::List(ScalarType::UChar, ScalarType::Int)) => true,
            ("vertex_indices", PropertyType::List(ScalarType::UChar, ScalarType::UInt)) => false,
            _ => return None,
        };
        let (object_id, id_bytes) = match face_props.get(1) {
            None => (None, 0),
            Some(p) if p.name == "object_id" && face_props.len() == 2 => match &p.data_type {
                PropertyType::Scalar(ScalarType::UShort) => (Some(ScalarType::UShort), 2),
                PropertyType::Scalar(ScalarType::Int) => (Some(ScalarType::Int), 4),
                PropertyType::Scalar(ScalarType::UInt) => (Some(ScalarType::UInt), 4),
                _ => return None,
            },
            Some(_) => return None,
        };
        Some(Self {
            num_vertices: vertex.count,
            num_faces: face.count,
            vertex_stride,
            signed_indices,
            object_id,
            face_stride: 17 + id_bytes,
        })
    }
}

fn f32_at(c: &[u8], o: usize) -> f32 {
    f32::from_le_bytes([c[o], c[o + 1], c[o + 2], c[o + 3]])
}

fn u32_at(c: &[u8], o: usize) -> u32 {
    u32::from_le_bytes([c[o], c[o + 1], c[o + 2], c[o + 3]])
}

/// Records per read of the fast path (about 100 kB of vertices).
const BLOCK_RECORDS: usize = 4096;

/// Parses the payload (`available` bytes after the header) of a file with the exact Replica
/// layout, reading blocks of records. `Ok(None)` if some face is not a quad (the general path
/// then reads the file).
fn read_fast<R: Read>(
    path: &Path,
    input: &mut R,
    available: u64,
    layout: &FastLayout,
) -> Result<Option<PlyData>, MeshError> {
    let path_buf = || path.to_path_buf();
    let io = |source| MeshError::Io {
        action: "read",
        source,
        path: path.to_path_buf(),
    };
    let (vertex_stride, face_stride) = (layout.vertex_stride, layout.face_stride);
    let vertex_bytes = (layout.num_vertices as u64).saturating_mul(vertex_stride as u64);
    let face_bytes = (layout.num_faces as u64).saturating_mul(face_stride as u64);
    let needed = vertex_bytes.saturating_add(face_bytes);
    let truncated = |element, index, count| MeshError::Truncated {
        element,
        index,
        count,
        available,
        needed,
        path: path_buf(),
    };
    if available < vertex_bytes {
        let index = usize::try_from(available / vertex_stride as u64).unwrap_or(usize::MAX);
        return Err(truncated("vertex", index, layout.num_vertices));
    }
    let mut block = vec![0_u8; BLOCK_RECORDS * vertex_stride.max(face_stride)];

    // Vertices. `vertex_bytes <= available` bounds the allocations by the file size.
    let num_vertices = layout.num_vertices;
    let mut positions = Vec::with_capacity(num_vertices);
    let mut normals = Vec::with_capacity(num_vertices);
    let mut colors = Vec::with_capacity(num_vertices);
    while positions.len() < num_vertices {
        let n = (num_vertices - positions.len()).min(BLOCK_RECORDS);
        let bytes = &mut block[..n * vertex_stride];
        input.read_exact(bytes).map_err(io)?;
        for c in bytes.chunks_exact(vertex_stride) {
            let position = [f32_at(c, 0), f32_at(c, 4), f32_at(c, 8)];
            if !position.iter().all(|v| v.is_finite()) {
                return Err(MeshError::NonFinitePosition {
                    vertex: positions.len(),
                    position,
                    path: path_buf(),
                });
            }
            positions.push(position);
            normals.push([f32_at(c, 12), f32_at(c, 16), f32_at(c, 20)]);
            colors.push([c[24], c[25], c[26]]);
        }
    }

    // Faces: as many complete records as the file holds.
    let face_available = available - vertex_bytes;
    let complete_faces = layout
        .num_faces
        .min(usize::try_from(face_available / face_stride as u64).unwrap_or(usize::MAX));
    let mut quads = Vec::with_capacity(complete_faces);
    let mut object_ids = layout
        .object_id
        .as_ref()
        .map(|_| Vec::with_capacity(complete_faces));
    let max_index = if layout.signed_indices {
        num_vertices.min(i32::MAX as usize)
    } else {
        num_vertices
    };
    while quads.len() < complete_faces {
        let n = (complete_faces - quads.len()).min(BLOCK_RECORDS);
        let bytes = &mut block[..n * face_stride];
        input.read_exact(bytes).map_err(io)?;
        for c in bytes.chunks_exact(face_stride) {
            let face = quads.len();
            if c[0] != 4 {
                return Ok(None);
            }
            let quad = [u32_at(c, 1), u32_at(c, 5), u32_at(c, 9), u32_at(c, 13)];
            if let Some(corner) = quad.iter().position(|&v| v as usize >= max_index) {
                let raw = quad[corner];
                let vertex = if layout.signed_indices {
                    // Reinterpret the two's-complement bits of an `int` index.
                    i64::from(i32::from_le_bytes(raw.to_le_bytes()))
                } else {
                    i64::from(raw)
                };
                return Err(MeshError::FaceIndexOutOfRange {
                    face,
                    corner,
                    vertex,
                    num_vertices,
                    path: path_buf(),
                });
            }
            quads.push(quad);
            if let (Some(ids), Some(id_type)) = (object_ids.as_mut(), &layout.object_id) {
                let id = match id_type {
                    ScalarType::UShort => u32::from(u16::from_le_bytes([c[17], c[18]])),
                    ScalarType::Int => {
                        let v = i32::from_le_bytes([c[17], c[18], c[19], c[20]]);
                        u32::try_from(v).map_err(|_| MeshError::ObjectIdRange {
                            face,
                            value: i64::from(v),
                            max: u64::from(u32::MAX),
                            path: path_buf(),
                        })?
                    }
                    _ => u32_at(c, 17),
                };
                ids.push(id);
            }
        }
    }
    if quads.len() < layout.num_faces {
        // A shorter, non-quad face at the end looks like truncation to the fixed stride.
        let mut count = [0_u8; 1];
        if face_available > (quads.len() * face_stride) as u64 {
            input.read_exact(&mut count).map_err(io)?;
            if count[0] != 4 {
                return Ok(None);
            }
        }
        return Err(truncated("face", quads.len(), layout.num_faces));
    }
    Ok(Some(PlyData {
        path: path_buf(),
        positions,
        normals: Some(normals),
        colors: Some(colors),
        faces: PlyFaces::Quads(quads),
        object_ids,
    }))
}

// ---------------------------------------------------------------------------------------------
// General path over ply-rs-bw.

/// Discards every property (elements other than `vertex` and `face`).
struct SkipElement;

impl PropertyAccess for SkipElement {
    fn new() -> Self {
        Self
    }
}

/// One vertex, filled through the typed setters.
#[derive(Default)]
struct PlyVertex {
    position: [f32; 3],
    normal: [f32; 3],
    color: [u8; 3],
}

impl PlyVertex {
    fn set_real(&mut self, name: &str, value: f64) -> PropertyAccessResult {
        #[expect(
            clippy::cast_possible_truncation,
            reason = "double coordinates are narrowed to f32; overflow becomes inf and is reported"
        )]
        let v = value as f32;
        match name {
            "x" => self.position[0] = v,
            "y" => self.position[1] = v,
            "z" => self.position[2] = v,
            "nx" => self.normal[0] = v,
            "ny" => self.normal[1] = v,
            "nz" => self.normal[2] = v,
            "red" | "green" | "blue" => {
                #[expect(
                    clippy::cast_possible_truncation,
                    clippy::cast_sign_loss,
                    reason = "clamped to 0..=255 before the cast"
                )]
                let c = (value.clamp(0.0, 1.0) * 255.0).round() as u8;
                return self.set_uchar(name, c);
            }
            _ => return PropertyAccessResult::Ignored,
        }
        PropertyAccessResult::Set
    }
}

impl PropertyAccess for PlyVertex {
    fn new() -> Self {
        Self::default()
    }

    fn set_float(&mut self, name: &str, value: f32) -> PropertyAccessResult {
        self.set_real(name, f64::from(value))
    }

    fn set_double(&mut self, name: &str, value: f64) -> PropertyAccessResult {
        self.set_real(name, value)
    }

    fn set_uchar(&mut self, name: &str, value: u8) -> PropertyAccessResult {
        match name {
            "red" => self.color[0] = value,
            "green" => self.color[1] = value,
            "blue" => self.color[2] = value,
            _ => return PropertyAccessResult::Ignored,
        }
        PropertyAccessResult::Set
    }
}

/// One face, filled through the typed setters. Only one of the index lists is used, depending
/// on the declared index type.
#[derive(Default)]
struct PlyFace {
    indices_u32: Vec<u32>,
    indices_i32: Vec<i32>,
    object_id: i64,
}

fn is_indices(name: &str) -> bool {
    name == "vertex_indices" || name == "vertex_index"
}

impl PlyFace {
    fn set_small_list(
        &mut self,
        name: &str,
        values: impl Iterator<Item = i32>,
    ) -> PropertyAccessResult {
        if !is_indices(name) {
            return PropertyAccessResult::Ignored;
        }
        self.indices_i32.clear();
        self.indices_i32.extend(values);
        PropertyAccessResult::Set
    }

    fn set_id(&mut self, name: &str, value: i64) -> PropertyAccessResult {
        if name == "object_id" {
            self.object_id = value;
            PropertyAccessResult::Set
        } else {
            PropertyAccessResult::Ignored
        }
    }
}

impl PropertyAccess for PlyFace {
    fn new() -> Self {
        Self::default()
    }

    fn begin_list_uint(&mut self, name: &str, _len: usize) -> BeginList<'_, u32> {
        if is_indices(name) {
            BeginList::Fill(&mut self.indices_u32)
        } else {
            BeginList::UseSetter
        }
    }

    fn begin_list_int(&mut self, name: &str, _len: usize) -> BeginList<'_, i32> {
        if is_indices(name) {
            BeginList::Fill(&mut self.indices_i32)
        } else {
            BeginList::UseSetter
        }
    }

    fn set_list_uchar(&mut self, name: &str, value: Vec<u8>) -> PropertyAccessResult {
        self.set_small_list(name, value.into_iter().map(i32::from))
    }

    fn set_list_char(&mut self, name: &str, value: Vec<i8>) -> PropertyAccessResult {
        self.set_small_list(name, value.into_iter().map(i32::from))
    }

    fn set_list_ushort(&mut self, name: &str, value: Vec<u16>) -> PropertyAccessResult {
        self.set_small_list(name, value.into_iter().map(i32::from))
    }

    fn set_list_short(&mut self, name: &str, value: Vec<i16>) -> PropertyAccessResult {
        self.set_small_list(name, value.into_iter().map(i32::from))
    }

    fn set_uchar(&mut self, name: &str, value: u8) -> PropertyAccessResult {
        self.set_id(name, i64::from(value))
    }

    fn set_char(&mut self, name: &str, value: i8) -> PropertyAccessResult {
        self.set_id(name, i64::from(value))
    }

    fn set_ushort(&mut self, name: &str, value: u16) -> PropertyAccessResult {
        self.set_id(name, i64::from(value))
    }

    fn set_short(&mut self, name: &str, value: i16) -> PropertyAccessResult {
        self.set_id(name, i64::from(value))
    }

    fn set_int(&mut self, name: &str, value: i32) -> PropertyAccessResult {
        self.set_id(name, i64::from(value))
    }

    fn set_uint(&mut self, name: &str, value: u32) -> PropertyAccessResult {
        self.set_id(name, i64::from(value))
    }
}

fn payload_error(
    path: &Path,
    element: &ElementDef,
    e: &ply_rs_bw::parser::ParseError,
) -> MeshError {
    MeshError::PlyPayload {
        element: element.name.clone(),
        message: e.to_string(),
        path: path.to_path_buf(),
    }
}

fn read_general<R: BufRead>(
    path: &Path,
    reader: &mut Reader<R>,
    header: &Header,
    layout: &MeshLayout,
) -> Result<PlyData, MeshError> {
    let path_buf = || path.to_path_buf();
    let mut vertices = Vec::new();
    let mut faces = Vec::new();
    for element in header.elements.values() {
        match element.name.as_str() {
            "vertex" => {
                vertices = Parser::<PlyVertex>::new()
                    .read_payload_for_element(reader, element, header)
                    .map_err(|e| payload_error(path, element, &e))?;
            }
            "face" => {
                faces = Parser::<PlyFace>::new()
                    .read_payload_for_element(reader, element, header)
                    .map_err(|e| payload_error(path, element, &e))?;
                // Nothing after the faces is needed.
                break;
            }
            _ => {
                Parser::<SkipElement>::new()
                    .read_payload_for_element(reader, element, header)
                    .map_err(|e| payload_error(path, element, &e))?;
            }
        }
    }

    let num_vertices = vertices.len();
    let mut positions = Vec::with_capacity(num_vertices);
    let mut normals = layout.has_normals.then(|| Vec::with_capacity(num_vertices));
    let mut colors = layout.has_colors.then(|| Vec::with_capacity(num_vertices));
    for (vertex, v) in vertices.iter().enumerate() {
        if !v.position.iter().all(|c| c.is_finite()) {
            return Err(MeshError::NonFinitePosition {
                vertex,
                position: v.position,
                path: path_buf(),
            });
        }
        positions.push(v.position);
        if let Some(n) = normals.as_mut() {
            n.push(v.normal);
        }
        if let Some(c) = colors.as_mut() {
            c.push(v.color);
        }
    }
    drop(vertices);

    let mut starts = Vec::with_capacity(faces.len() + 1);
    starts.push(0_u32);
    let mut indices = Vec::with_capacity(faces.len() * 4);
    let mut object_ids = layout
        .has_object_id
        .then(|| Vec::with_capacity(faces.len()));
    let mut all_quads = true;
    let out_of_range = |face, corner, vertex| MeshError::FaceIndexOutOfRange {
        face,
        corner,
        vertex,
        num_vertices,
        path: path_buf(),
    };
    for (face, f) in faces.iter().enumerate() {
        let num_corners = f.indices_u32.len() + f.indices_i32.len();
        if num_corners < 3 {
            return Err(MeshError::FaceSize {
                face,
                num_corners,
                expected: "at least 3",
                path: path_buf(),
            });
        }
        all_quads &= num_corners == 4;
        for (corner, &v) in f.indices_u32.iter().enumerate() {
            if v as usize >= num_vertices {
                return Err(out_of_range(face, corner, i64::from(v)));
            }
            indices.push(v);
        }
        for (corner, &v) in f.indices_i32.iter().enumerate() {
            match u32::try_from(v) {
                Ok(u) if (u as usize) < num_vertices => indices.push(u),
                _ => return Err(out_of_range(face, corner, i64::from(v))),
            }
        }
        let end = u32::try_from(indices.len()).map_err(|_| MeshError::FaceSize {
            face,
            num_corners,
            expected: "fewer than 2^32 face corners in total",
            path: path_buf(),
        })?;
        starts.push(end);
        if let Some(ids) = object_ids.as_mut() {
            let id = u32::try_from(f.object_id).map_err(|_| MeshError::ObjectIdRange {
                face,
                value: f.object_id,
                max: u64::from(u32::MAX),
                path: path_buf(),
            })?;
            ids.push(id);
        }
    }
    let faces = if all_quads {
        PlyFaces::Quads(
            indices
                .chunks_exact(4)
                .map(|q| [q[0], q[1], q[2], q[3]])
                .collect(),
        )
    } else {
        PlyFaces::Polygons { starts, indices }
    };
    Ok(PlyData {
        path: path_buf(),
        positions,
        normals,
        colors,
        faces,
        object_ids,
    })
}
