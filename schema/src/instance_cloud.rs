//! `data/<scene>/labels.instances.annotated.v2.ply`: the evaluation point cloud, one vertex per
//! `mesh_semantic.ply` face (its centroid), a colour per instance and the face's instance id.
//!
//! Ascii PLY with `x y z` (float), `red green blue` (uchar) and `objectId` (ushort), written like
//! the published `extract_instance_ply.py` (plyfile): floats as C's `%.18g` of the float32 value.

use std::fmt::Write as _;
use std::path::Path;

use glam::Vec3;

use crate::error::{Result, SchemaError};
use crate::io;

/// One point of the cloud.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InstancePoint {
    /// Position in the Replica world frame (metres), float32 as in the file.
    pub position: Vec3,
    /// Display colour of the instance.
    pub color: [u8; 3],
    /// Instance id (`objectId`).
    pub object_id: u16,
}

/// The whole cloud.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct InstanceCloud {
    /// Points in file order.
    pub points: Vec<InstancePoint>,
}

/// The kinds of the seven properties, in the order of [`PROPERTY_NAMES`].
const PROPERTY_NAMES: [&str; 7] = ["x", "y", "z", "red", "green", "blue", "objectId"];

impl InstanceCloud {
    /// File name inside `data/<scene>/`.
    pub const FILE_NAME: &'static str = "labels.instances.annotated.v2.ply";

    /// Parses an ascii PLY; the vertex element must have the properties `x y z` (float or
    /// double), `red green blue` (uchar) and `objectId` (ushort or an integer type with values
    /// that fit 16 bits), in any order, other properties being skipped. `path` is used in
    /// messages.
    ///
    /// # Errors
    /// [`SchemaError::TextLine`] naming the line for a bad header, a missing property, a value
    /// that does not parse or does not fit its type, or fewer vertex lines than declared.
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let error = |line: usize, expected: &str, found: &str| {
            SchemaError::text_line(line, expected, found, path)
        };
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(index, line)| (index + 1, line));
        match lines.next() {
            Some((_, "ply")) => {}
            Some((line, found)) => return Err(error(line, "the magic line `ply`", found)),
            None => return Err(error(1, "the magic line `ply`", "end of file")),
        }
        let mut num_vertices: Option<usize> = None;
        let mut in_vertex = false;
        let mut num_properties = 0_usize;
        // Column of each named property inside a vertex line.
        let mut columns: [Option<usize>; 7] = [None; 7];
        let mut header_end = 0;
        for (line, content) in lines.by_ref() {
            let words: Vec<&str> = content.split_ascii_whitespace().collect();
            match words.as_slice() {
                ["format", "ascii", "1.0"] => {}
                ["format", ..] => {
                    return Err(error(line, "`format ascii 1.0`", content));
                }
                ["comment" | "obj_info", ..] | [] => {}
                ["element", "vertex", count] => {
                    num_vertices = Some(
                        count
                            .parse()
                            .map_err(|_| error(line, "a vertex count", content))?,
                    );
                    in_vertex = true;
                }
                ["element", ..] => in_vertex = false,
                ["property", kind, name] if in_vertex => {
                    if let Some(slot) = PROPERTY_NAMES.iter().position(|known| known == name) {
                        let type_ok = match slot {
                            0..=2 => matches!(*kind, "float" | "float32" | "double" | "float64"),
                            3..=5 => matches!(*kind, "uchar" | "uint8"),
                            _ => matches!(
                                *kind,
                                "ushort" | "uint16" | "uint" | "uint32" | "int" | "int32"
                            ),
                        };
                        if !type_ok {
                            return Err(error(
                                line,
                                &format!("a numeric type fitting property {name}"),
                                content,
                            ));
                        }
                        columns[slot] = Some(num_properties);
                    }
                    num_properties += 1;
                }
                ["property", "list", ..] if in_vertex => {
                    return Err(error(line, "scalar vertex properties", content));
                }
                ["property", ..] => {}
                ["end_header"] => {
                    header_end = line;
                    break;
                }
                _ => return Err(error(line, "a PLY header line", content)),
            }
        }
        if header_end == 0 {
            return Err(error(text.lines().count(), "`end_header`", "end of file"));
        }
        let Some(num_vertices) = num_vertices else {
            return Err(error(
                header_end,
                "an `element vertex N` line",
                "end_header",
            ));
        };
        let mut column_of = [0_usize; 7];
        for (slot, (column, name)) in column_of.iter_mut().zip(columns.iter().zip(PROPERTY_NAMES)) {
            *slot = column.ok_or_else(|| {
                error(
                    header_end,
                    &format!("a vertex property {name}"),
                    "end_header",
                )
            })?;
        }
        // Each vertex line holds at least one byte per property plus its separators, so the
        // text bounds the count: a header claiming more is reported below as missing lines
        // instead of driving the allocation.
        let mut points =
            Vec::with_capacity(num_vertices.min(text.len() / (2 * num_properties.max(1))));
        let mut values = vec![""; num_properties];
        for _ in 0..num_vertices {
            let Some((line, content)) = lines.next() else {
                return Err(error(
                    text.lines().count() + 1,
                    &format!("{num_vertices} vertex lines"),
                    "end of file",
                ));
            };
            let mut count = 0;
            for word in content.split_ascii_whitespace() {
                if let Some(slot) = values.get_mut(count) {
                    *slot = word;
                }
                count += 1;
            }
            if count != num_properties {
                return Err(error(
                    line,
                    &format!("{num_properties} values per vertex"),
                    content,
                ));
            }
            let float = |slot: usize| -> Result<f32> {
                let word = values[column_of[slot]];
                word.parse()
                    .ok()
                    .filter(|v: &f32| v.is_finite())
                    .ok_or_else(|| {
                        error(
                            line,
                            &format!("a finite number for {}", PROPERTY_NAMES[slot]),
                            word,
                        )
                    })
            };
            let byte = |slot: usize| -> Result<u8> {
                let word = values[column_of[slot]];
                word.parse()
                    .map_err(|_| error(line, &format!("0..255 for {}", PROPERTY_NAMES[slot]), word))
            };
            let id_word = values[column_of[6]];
            let object_id: u16 = id_word
                .parse()
                .map_err(|_| error(line, "an objectId in 0..65535", id_word))?;
            points.push(InstancePoint {
                position: Vec3::new(float(0)?, float(1)?, float(2)?),
                color: [byte(3)?, byte(4)?, byte(5)?],
                object_id,
            });
        }
        Ok(Self { points })
    }

    /// Reads the file.
    ///
    /// # Errors
    /// Read or parse errors naming the file and the line.
    pub fn read(path: &Path) -> Result<Self> {
        Self::parse(&io::read_text(path)?, path)
    }

    /// The file's text: the published header and one line `x y z red green blue objectId` per
    /// point, floats as `%.18g` of the float32 value.
    #[must_use]
    pub fn to_text(&self) -> String {
        let mut out = String::with_capacity(200 + self.points.len() * 64);
        let _ = write!(
            out,
            "ply\nformat ascii 1.0\nelement vertex {}\nproperty float x\nproperty float y\n\
             property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n\
             property ushort objectId\nend_header\n",
            self.points.len()
        );
        let mut formatter = io::FloatFormatter::new();
        for point in &self.points {
            for value in point.position.to_array() {
                formatter.push_c_format_g(&mut out, f64::from(value), 18);
                out.push(' ');
            }
            let [red, green, blue] = point.color;
            let _ = writeln!(out, "{red} {green} {blue} {}", point.object_id);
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
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reordered_properties_are_read() {
        let text = "ply\nformat ascii 1.0\ncomment x\nelement vertex 1\nproperty ushort objectId\n\
                    property float x\nproperty float y\nproperty float z\nproperty uchar red\n\
                    property uchar green\nproperty uchar blue\nend_header\n7 1 2 3 4 5 6\n";
        let cloud = InstanceCloud::parse(text, Path::new("c.ply")).unwrap();
        assert_eq!(
            cloud.points,
            [InstancePoint {
                position: Vec3::new(1.0, 2.0, 3.0),
                color: [4, 5, 6],
                object_id: 7,
            }]
        );
    }

    #[test]
    fn short_body_names_the_line() {
        let text = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n\
                    property float z\nproperty uchar red\nproperty uchar green\n\
                    property uchar blue\nproperty ushort objectId\nend_header\n0 0 0 1 2 3 4\n";
        let message = InstanceCloud::parse(text, Path::new("c.ply"))
            .unwrap_err()
            .to_string();
        assert!(message.contains("line 13"), "{message}");
        assert!(message.contains("2 vertex lines"), "{message}");
    }

    const HEADER: &str = "ply\nformat ascii 1.0\nelement vertex COUNT\nproperty float x\n\
        property float y\nproperty float z\nproperty uchar red\nproperty uchar green\n\
        property uchar blue\nproperty ushort objectId\nend_header\n";

    #[test]
    fn a_huge_vertex_count_is_an_error_not_an_allocation() {
        // `Vec::with_capacity(10^18)` aborted ("capacity overflow") before any line was read.
        let text = HEADER.replace("COUNT", "1000000000000000000") + "0 0 0 1 2 3 4\n";
        let message = InstanceCloud::parse(&text, Path::new("c.ply"))
            .unwrap_err()
            .to_string();
        assert!(message.contains("vertex lines"), "{message}");
    }

    #[test]
    fn non_finite_positions_name_the_line() {
        for word in ["nan", "inf", "-inf", "1e39"] {
            let text = HEADER.replace("COUNT", "1") + &format!("0 {word} 0 1 2 3 4\n");
            let message = InstanceCloud::parse(&text, Path::new("c.ply"))
                .expect_err(word)
                .to_string();
            assert!(message.contains("line 12"), "{word}: {message}");
            assert!(message.contains("finite number for y"), "{word}: {message}");
        }
    }
}
