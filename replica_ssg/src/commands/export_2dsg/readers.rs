//! Minimal readers of the dataset files export-2dsg needs (the mapping, `objects.json`,
//! `relationships.json`, the split lists, `_info.txt` and `bb.txt`).
//!
//! Private stand-ins until the `schema` readers land; they check what the export relies on and
//! name the file, the JSON path or line, and what was expected.

use std::path::{Path, PathBuf};

use serde_json::Value;

use super::Export2dsgError;

/// The part of `replica_to_visual_genome.json` the export uses.
#[derive(Debug)]
pub struct Mapping {
    /// `Replica2VisualGenome`: Replica class to Visual Genome class (or `"unknown"`).
    pub replica_to_visual_genome: std::collections::HashMap<String, String>,
    /// `VisualGenome_list`: the object classes.
    pub classes: Vec<String>,
    /// `VisualGenome_rel`: the predicates.
    pub predicates: Vec<String>,
}

/// One scene's objects: `(instance id, Replica label)`.
pub type SceneObjects = (String, Vec<(u32, String)>);
/// One scene's relationships: `(subject id, object id, predicate name)`.
pub type SceneRelationships = (String, Vec<(u32, u32, String)>);

/// One line of a `bb.txt`: instance id and inclusive pixel extremes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BoxLine {
    /// Instance id.
    pub id: u32,
    /// Minimum column.
    pub x1: i64,
    /// Minimum row.
    pub y1: i64,
    /// Maximum column.
    pub x2: i64,
    /// Maximum row.
    pub y2: i64,
}

fn io_error(path: &Path, source: std::io::Error) -> Export2dsgError {
    Export2dsgError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn json_error(path: &Path, json_path: String, expected: &str) -> Export2dsgError {
    Export2dsgError::Json {
        path: path.to_path_buf(),
        json_path,
        expected: expected.to_owned(),
    }
}

fn read_json(path: &Path) -> Result<Value, Export2dsgError> {
    let text = std::fs::read_to_string(path).map_err(|source| io_error(path, source))?;
    serde_json::from_str(&text).map_err(|source| Export2dsgError::JsonSyntax {
        path: path.to_path_buf(),
        line: source.line(),
        column: source.column(),
        message: source.to_string(),
    })
}

fn field<'a>(
    path: &Path,
    value: &'a Value,
    json_path: &str,
    key: &str,
) -> Result<&'a Value, Export2dsgError> {
    value
        .get(key)
        .ok_or_else(|| json_error(path, format!("{json_path}.{key}"), "a present key"))
}

fn array<'a>(
    path: &Path,
    value: &'a Value,
    json_path: &str,
) -> Result<&'a Vec<Value>, Export2dsgError> {
    value
        .as_array()
        .ok_or_else(|| json_error(path, json_path.to_owned(), "an array"))
}

fn string(path: &Path, value: &Value, json_path: &str) -> Result<String, Export2dsgError> {
    value
        .as_str()
        .map(str::to_owned)
        .ok_or_else(|| json_error(path, json_path.to_owned(), "a string"))
}

fn instance_id(path: &Path, value: &Value, json_path: &str) -> Result<u32, Export2dsgError> {
    value
        .as_u64()
        .and_then(|id| u32::try_from(id).ok())
        .ok_or_else(|| {
            json_error(
                path,
                json_path.to_owned(),
                "a non-negative integer instance id",
            )
        })
}

fn string_list(
    path: &Path,
    value: &Value,
    json_path: &str,
) -> Result<Vec<String>, Export2dsgError> {
    array(path, value, json_path)?
        .iter()
        .enumerate()
        .map(|(index, item)| string(path, item, &format!("{json_path}[{index}]")))
        .collect()
}

/// Reads `replica_to_visual_genome.json`.
pub fn read_mapping(path: &Path) -> Result<Mapping, Export2dsgError> {
    let root = read_json(path)?;
    let table = field(path, &root, "$", "Replica2VisualGenome")?
        .as_object()
        .ok_or_else(|| json_error(path, "$.Replica2VisualGenome".into(), "an object"))?;
    let mut replica_to_visual_genome = std::collections::HashMap::with_capacity(table.len());
    for (key, value) in table {
        let json_path = format!("$.Replica2VisualGenome.{key}");
        replica_to_visual_genome.insert(key.clone(), string(path, value, &json_path)?);
    }
    let classes = string_list(
        path,
        field(path, &root, "$", "VisualGenome_list")?,
        "$.VisualGenome_list",
    )?;
    let predicates = string_list(
        path,
        field(path, &root, "$", "VisualGenome_rel")?,
        "$.VisualGenome_rel",
    )?;
    Ok(Mapping {
        replica_to_visual_genome,
        classes,
        predicates,
    })
}

/// Reads `objects.json`: per scan, `(id, label)` with the string ids parsed.
pub fn read_objects(path: &Path) -> Result<Vec<SceneObjects>, Export2dsgError> {
    let root = read_json(path)?;
    let scans = array(path, field(path, &root, "$", "scans")?, "$.scans")?;
    let mut out = Vec::with_capacity(scans.len());
    for (scan_index, scan) in scans.iter().enumerate() {
        let scan_path = format!("$.scans[{scan_index}]");
        let name = string(
            path,
            field(path, scan, &scan_path, "scan")?,
            &format!("{scan_path}.scan"),
        )?;
        let objects_path = format!("{scan_path}.objects");
        let objects = array(
            path,
            field(path, scan, &scan_path, "objects")?,
            &objects_path,
        )?;
        let mut entries = Vec::with_capacity(objects.len());
        for (object_index, object) in objects.iter().enumerate() {
            let object_path = format!("{objects_path}[{object_index}]");
            let label = string(
                path,
                field(path, object, &object_path, "label")?,
                &format!("{object_path}.label"),
            )?;
            let id_path = format!("{object_path}.id");
            let id_text = string(path, field(path, object, &object_path, "id")?, &id_path)?;
            let id = id_text.parse::<u32>().map_err(|_| {
                json_error(path, id_path, "a string holding a non-negative integer id")
            })?;
            entries.push((id, label));
        }
        out.push((name, entries));
    }
    Ok(out)
}

/// Reads `relationships.json`: per scan, `(subject, object, predicate name)`.
pub fn read_relationships(path: &Path) -> Result<Vec<SceneRelationships>, Export2dsgError> {
    let root = read_json(path)?;
    let scans = array(path, field(path, &root, "$", "scans")?, "$.scans")?;
    let mut out = Vec::with_capacity(scans.len());
    for (scan_index, scan) in scans.iter().enumerate() {
        let scan_path = format!("$.scans[{scan_index}]");
        let name = string(
            path,
            field(path, scan, &scan_path, "scan")?,
            &format!("{scan_path}.scan"),
        )?;
        let list_path = format!("{scan_path}.relationships");
        let list = array(
            path,
            field(path, scan, &scan_path, "relationships")?,
            &list_path,
        )?;
        let mut entries = Vec::with_capacity(list.len());
        for (index, relationship) in list.iter().enumerate() {
            let item_path = format!("{list_path}[{index}]");
            let items = array(path, relationship, &item_path)?;
            if items.len() != 4 {
                return Err(json_error(
                    path,
                    item_path,
                    "[subject_id, object_id, predicate_index, \"predicate\"]",
                ));
            }
            let subject = instance_id(path, &items[0], &format!("{item_path}[0]"))?;
            let object = instance_id(path, &items[1], &format!("{item_path}[1]"))?;
            let predicate = string(path, &items[3], &format!("{item_path}[3]"))?;
            entries.push((subject, object, predicate));
        }
        out.push((name, entries));
    }
    Ok(out)
}

/// Reads a split list (`*_scans.txt`): one scene per line, surrounding whitespace removed, empty
/// lines skipped. A missing file is an empty split.
pub fn read_split(path: &Path) -> Result<Vec<String>, Export2dsgError> {
    let text = match std::fs::read_to_string(path) {
        Ok(text) => text,
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(source) => return Err(io_error(path, source)),
    };
    Ok(text
        .lines()
        .map(str::trim)
        .filter(|line| !line.is_empty())
        .map(str::to_owned)
        .collect())
}

/// Reads `m_colorWidth` and `m_colorHeight` from a sequence's `_info.txt`.
pub fn read_color_size(path: &Path) -> Result<(u32, u32), Export2dsgError> {
    let text = std::fs::read_to_string(path).map_err(|source| io_error(path, source))?;
    let mut width = None;
    let mut height = None;
    for (index, line) in text.lines().enumerate() {
        let Some((key, value)) = line.split_once('=') else {
            continue;
        };
        let slot = match key.trim() {
            "m_colorWidth" => &mut width,
            "m_colorHeight" => &mut height,
            _ => continue,
        };
        let parsed = value
            .trim()
            .parse::<u32>()
            .map_err(|_| Export2dsgError::Line {
                path: path.to_path_buf(),
                line: index + 1,
                message: format!(
                    "expected `{} = <non-negative integer>`, found {line:?}",
                    key.trim()
                ),
            })?;
        *slot = Some(parsed);
    }
    let missing = |key: &str| Export2dsgError::Line {
        path: path.to_path_buf(),
        line: text.lines().count(),
        message: format!("no `{key} = ...` line in the file"),
    };
    Ok((
        width.ok_or_else(|| missing("m_colorWidth"))?,
        height.ok_or_else(|| missing("m_colorHeight"))?,
    ))
}

/// Reads a `bb.txt` into `out` (cleared first): lines `id x1 y1 x2 y2` with `x1 <= x2`, `y1 <= y2`
/// and each id at most once. Blank lines are skipped.
pub fn read_boxes(
    path: &Path,
    text: &mut String,
    out: &mut Vec<BoxLine>,
) -> Result<(), Export2dsgError> {
    text.clear();
    out.clear();
    {
        use std::io::Read as _;
        let mut file = std::fs::File::open(path).map_err(|source| io_error(path, source))?;
        file.read_to_string(text)
            .map_err(|source| io_error(path, source))?;
    }
    let line_error = |line: usize, message: String| Export2dsgError::Line {
        path: path.to_path_buf(),
        line,
        message,
    };
    for (index, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let mut fields = line.split_whitespace();
        let mut numbers = [0_i64; 5];
        for slot in &mut numbers {
            let Some(field) = fields.next() else {
                return Err(line_error(
                    index + 1,
                    format!("expected 5 integers `id x1 y1 x2 y2`, found {line:?}"),
                ));
            };
            *slot = field.parse::<i64>().map_err(|_| {
                line_error(
                    index + 1,
                    format!("expected 5 integers `id x1 y1 x2 y2`, found {field:?} in {line:?}"),
                )
            })?;
        }
        if fields.next().is_some() {
            return Err(line_error(
                index + 1,
                format!("expected 5 integers `id x1 y1 x2 y2`, found more in {line:?}"),
            ));
        }
        let [id, x1, y1, x2, y2] = numbers;
        let id = u32::try_from(id).map_err(|_| {
            line_error(
                index + 1,
                format!("expected a non-negative instance id, found {id}"),
            )
        })?;
        if x2 < x1 || y2 < y1 {
            return Err(line_error(
                index + 1,
                format!("expected x1 <= x2 and y1 <= y2, found {line:?}"),
            ));
        }
        if out.iter().any(|previous| previous.id == id) {
            return Err(line_error(
                index + 1,
                format!("instance id {id} appears twice"),
            ));
        }
        out.push(BoxLine { id, x1, y1, x2, y2 });
    }
    Ok(())
}

/// The frames of a sequence folder: `(frame number, digits as in the name, bb.txt path)` of every
/// `frame-XXXXXX.bb.txt`, in frame order.
pub fn list_box_files(sequence: &Path) -> Result<Vec<(u64, String, PathBuf)>, Export2dsgError> {
    let entries = std::fs::read_dir(sequence).map_err(|source| io_error(sequence, source))?;
    let mut frames = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|source| io_error(sequence, source))?;
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        let Some(digits) = name
            .strip_prefix("frame-")
            .and_then(|rest| rest.strip_suffix(".bb.txt"))
        else {
            continue;
        };
        if digits.is_empty() || !digits.bytes().all(|byte| byte.is_ascii_digit()) {
            continue;
        }
        let Ok(number) = digits.parse::<u64>() else {
            continue;
        };
        frames.push((number, digits.to_owned(), entry.path()));
    }
    frames.sort_unstable_by(|a, b| a.0.cmp(&b.0).then_with(|| a.1.cmp(&b.1)));
    Ok(frames)
}
