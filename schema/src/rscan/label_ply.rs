//! A scan's `labels.instances.annotated.v2.ply` (docs/3rscan.md section 3): the refined mesh
//! with per-vertex `red green blue` (the object's `ply_color`), `objectId`, `globalId`, `NYU40`,
//! `Eigen13`, `RIO27`, and triangle faces.
//!
//! The writer writes ASCII (`format ascii 1.0`); the reader reads ASCII with the properties in
//! any order (missing `globalId`, `NYU40`, `Eigen13`, `RIO27` read as 0). Rendering reads the
//! same file through `renderer::mesh::load_ply`, which takes binary files too.

use std::fmt::Write as _;
use std::path::Path;

use crate::error::{Result, SchemaError};
use crate::io;

/// One vertex.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LabelVertex {
    /// Position, metres.
    pub position: [f32; 3],
    /// `red green blue`: the object's `ply_color`.
    pub color: [u8; 3],
    /// `objectId` (the `objects.json` id; 0 = unlabelled).
    pub object_id: u16,
    /// `globalId`.
    pub global_id: u16,
    /// `NYU40`.
    pub nyu40: u8,
    /// `Eigen13`.
    pub eigen13: u8,
    /// `RIO27`.
    pub rio27: u8,
}

/// The whole file.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct LabelMesh {
    /// Vertices in file order.
    pub vertices: Vec<LabelVertex>,
    /// Triangles as vertex indices.
    pub faces: Vec<[u32; 3]>,
}

/// The vertex properties, in the order the writer writes them.
const VERTEX_PROPERTIES: [(&str, &str); 11] = [
    ("float", "x"),
    ("float", "y"),
    ("float", "z"),
    ("uchar", "red"),
    ("uchar", "green"),
    ("uchar", "blue"),
    ("ushort", "objectId"),
    ("ushort", "globalId"),
    ("uchar", "NYU40"),
    ("uchar", "Eigen13"),
    ("uchar", "RIO27"),
];

/// Properties every file must have (by index into [`VERTEX_PROPERTIES`]).
const REQUIRED: [usize; 7] = [0, 1, 2, 3, 4, 5, 6];

impl LabelMesh {
    /// File name inside a scan folder.
    pub const FILE_NAME: &'static str = "labels.instances.annotated.v2.ply";

    /// The file's text.
    #[must_use]
    pub fn to_text(&self) -> String {
        let mut out = String::with_capacity(64 * self.vertices.len() + 16 * self.faces.len());
        out.push_str("ply\nformat ascii 1.0\n");
        let _ = writeln!(out, "element vertex {}", self.vertices.len());
        for (kind, name) in VERTEX_PROPERTIES {
            let _ = writeln!(out, "property {kind} {name}");
        }
        let _ = writeln!(out, "element face {}", self.faces.len());
        out.push_str("property list uchar int vertex_indices\nend_header\n");
        for v in &self.vertices {
            let [x, y, z] = v.position;
            let [r, g, b] = v.color;
            let _ = writeln!(
                out,
                "{x} {y} {z} {r} {g} {b} {} {} {} {} {}",
                v.object_id, v.global_id, v.nyu40, v.eigen13, v.rio27
            );
        }
        for [a, b, c] in &self.faces {
            let _ = writeln!(out, "3 {a} {b} {c}");
        }
        out
    }

    /// Writes the file atomically.
    ///
    /// # Errors
    /// [`SchemaError::Write`].
    pub fn write(&self, path: &Path) -> Result<()> {
        io::write_atomic(path, self.to_text().as_bytes())
    }

    /// Reads the file.
    ///
    /// # Errors
    /// Read or parse errors naming the file and the line.
    pub fn read(path: &Path) -> Result<Self> {
        Self::parse(&io::read_text(path)?, path)
    }

    /// Parses an ASCII file; `path` is used in messages.
    ///
    /// # Errors
    /// [`SchemaError::TextLine`] naming the line for a malformed header (another format, a
    /// missing required property, no `vertex_indices` list), a vertex line without a number per
    /// property or out of its type's range, a face that is not a triangle or indexes a missing
    /// vertex, or fewer lines than the header announces.
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let error = |line: usize, expected: &str, found: &str| {
            SchemaError::text_line(line, expected, found, path)
        };
        let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
        let mut next = |expected: &str| {
            lines
                .next()
                .ok_or_else(|| error(text.lines().count() + 1, expected, "end of file"))
        };
        let (n, first) = next("`ply`")?;
        if first.trim() != "ply" {
            return Err(error(n, "`ply`", first));
        }
        let mut num_vertices = None;
        let mut num_faces = None;
        let mut element = "";
        // Column of every known vertex property, and the number of vertex columns.
        let mut columns: [Option<usize>; 11] = [None; 11];
        let mut num_columns = 0;
        let mut has_face_list = false;
        loop {
            let (n, line) = next("`end_header`")?;
            let words: Vec<&str> = line.split_whitespace().collect();
            match words.as_slice() {
                ["end_header"] => break,
                ["format", format, _] => {
                    if *format != "ascii" {
                        return Err(error(
                            n,
                            "`format ascii 1.0` (binary label PLYs: convert them, e.g. with \
                             plyfile, or render them through render-3rscan, which reads both)",
                            line,
                        ));
                    }
                }
                ["comment" | "obj_info", ..] => {}
                ["element", name, count] => {
                    let count: usize = count
                        .parse()
                        .map_err(|_| error(n, "an element count", line))?;
                    element = match *name {
                        "vertex" => {
                            num_vertices = Some(count);
                            "vertex"
                        }
                        "face" => {
                            num_faces = Some(count);
                            "face"
                        }
                        _ => return Err(error(n, "only `vertex` and `face` elements", line)),
                    };
                }
                ["property", "list", _, _, name] if element == "face" => {
                    if *name != "vertex_indices" && *name != "vertex_index" {
                        return Err(error(n, "the face list `vertex_indices`", line));
                    }
                    has_face_list = true;
                }
                ["property", _, name] if element == "vertex" => {
                    if let Some(slot) = VERTEX_PROPERTIES.iter().position(|(_, p)| p == name) {
                        columns[slot] = Some(num_columns);
                    }
                    num_columns += 1;
                }
                _ => return Err(error(n, "a PLY header line", line)),
            }
        }
        let (Some(num_vertices), Some(num_faces)) = (num_vertices, num_faces) else {
            return Err(error(
                1,
                "`element vertex N` and `element face M`",
                "header",
            ));
        };
        if let Some(&missing) = REQUIRED.iter().find(|&&slot| columns[slot].is_none()) {
            return Err(error(
                1,
                &format!("a vertex property `{}`", VERTEX_PROPERTIES[missing].1),
                "header without it",
            ));
        }
        if !has_face_list {
            return Err(error(
                1,
                "a face property `list uchar int vertex_indices`",
                "header",
            ));
        }
        // Counts come from the file: allocate no more than its lines can hold.
        let mut vertices = Vec::with_capacity(num_vertices.min(text.len() / 12));
        let mut values = vec![""; num_columns];
        for _ in 0..num_vertices {
            let (n, line) = next("a vertex line")?;
            let mut count = 0;
            for (slot, word) in values.iter_mut().zip(line.split_whitespace()) {
                *slot = word;
                count += 1;
            }
            if count != num_columns || line.split_whitespace().count() != num_columns {
                return Err(error(n, &format!("{num_columns} vertex values"), line));
            }
            let get = |slot: usize| columns[slot].map(|c| values[c]);
            let float = |slot: usize| -> Result<f32> {
                get(slot)
                    .and_then(|w| w.parse::<f32>().ok())
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| {
                        error(n, &format!("a finite {}", VERTEX_PROPERTIES[slot].1), line)
                    })
            };
            let int = |slot: usize, max: u32| -> Result<u32> {
                match get(slot) {
                    None => Ok(0),
                    Some(word) => word
                        .parse::<u32>()
                        .ok()
                        .filter(|v| *v <= max)
                        .ok_or_else(|| {
                            error(
                                n,
                                &format!("{} in 0..={max}", VERTEX_PROPERTIES[slot].1),
                                line,
                            )
                        }),
                }
            };
            #[expect(clippy::cast_possible_truncation, reason = "range checked by int()")]
            vertices.push(LabelVertex {
                position: [float(0)?, float(1)?, float(2)?],
                color: [int(3, 255)? as u8, int(4, 255)? as u8, int(5, 255)? as u8],
                object_id: int(6, 65535)? as u16,
                global_id: int(7, 65535)? as u16,
                nyu40: int(8, 255)? as u8,
                eigen13: int(9, 255)? as u8,
                rio27: int(10, 255)? as u8,
            });
        }
        let mut faces = Vec::with_capacity(num_faces.min(text.len() / 8));
        for _ in 0..num_faces {
            let (n, line) = next("a face line")?;
            let numbers: Vec<u32> = line
                .split_whitespace()
                .map(str::parse)
                .collect::<std::result::Result<_, _>>()
                .map_err(|_| error(n, "a face `3 a b c`", line))?;
            let [3, a, b, c] = numbers.as_slice() else {
                return Err(error(n, "a triangle `3 a b c`", line));
            };
            if [a, b, c].iter().any(|&&v| v as usize >= num_vertices) {
                return Err(error(
                    n,
                    &format!("vertex indices below {num_vertices}"),
                    line,
                ));
            }
            faces.push([*a, *b, *c]);
        }
        Ok(Self { vertices, faces })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_errors() {
        let vertex = |x: f32, id: u16| LabelVertex {
            position: [x, 0.5, -1.25],
            color: [174, 199, 232],
            object_id: id,
            global_id: 2,
            nyu40: 5,
            eigen13: 4,
            rio27: 3,
        };
        let mesh = LabelMesh {
            vertices: vec![vertex(0.1, 1), vertex(1.0, 1), vertex(2.0, 7)],
            faces: vec![[0, 1, 2]],
        };
        let path = Path::new("labels.ply");
        let text = mesh.to_text();
        assert_eq!(LabelMesh::parse(&text, path).expect("parses"), mesh);
        let bad = text.replace("3 0 1 2", "3 0 1 9");
        let message = LabelMesh::parse(&bad, path).expect_err("index").to_string();
        // 17 header lines (11 vertex properties), 3 vertices, then the face on line 21.
        assert!(message.contains("line 21"), "{message}");
        let binary = text.replace("format ascii", "format binary_little_endian");
        assert!(LabelMesh::parse(&binary, path).is_err());
        let without_id = text.replace("property ushort objectId\n", "");
        let message = LabelMesh::parse(&without_id, path)
            .expect_err("no objectId")
            .to_string();
        assert!(message.contains("objectId"), "{message}");
    }
}
