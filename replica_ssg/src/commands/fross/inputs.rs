//! Minimal private readers of the dataset files `fross` and `eval` need (split lists, the
//! `2DSG/` COCO files and `rel.json`, `_info.txt`, 16-bit PGM depth, `pose.txt`, the class
//! mapping, `objects.json`, `relationships.json` and the ascii instance cloud).
//!
//! They live here until the `schema` readers land; errors name the file and the place.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow, bail};
use glam::{DMat3, DVec3};
use schema::{Intrinsics, Pose};
use serde::Deserialize;

/// The split names and their files.
pub fn split_file(root: &Path, split: &str) -> Result<PathBuf> {
    let name = match split {
        "test" => "test_scans.txt",
        "val" | "validation" => "validation_scans.txt",
        "train" => "train_scans.txt",
        other => bail!("unknown split {other:?}: expected test, val or train"),
    };
    Ok(root.join("ReplicaSSG").join(name))
}

/// The scenes of a split, in file order.
pub fn read_split(root: &Path, split: &str) -> Result<Vec<String>> {
    let path = split_file(root, split)?;
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    Ok(text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .map(str::to_owned)
        .collect())
}

/// The 2DSG file name of a split (`val` for the validation split).
pub fn coco_split_name(split: &str) -> &str {
    match split {
        "validation" => "val",
        other => other,
    }
}

#[derive(Deserialize)]
struct CocoImage {
    id: u64,
    file_name: String,
}

#[derive(Deserialize)]
struct CocoAnnotation {
    image_id: u64,
    category_id: u32,
    bbox: [f64; 4],
}

#[derive(Deserialize)]
struct CocoFile {
    images: Vec<CocoImage>,
    annotations: Vec<CocoAnnotation>,
}

/// One image of a 2DSG file: its scene, frame index, boxes and relationships.
#[derive(Clone, Debug, Default)]
pub struct GtFrame {
    /// Frame index.
    pub frame: u32,
    /// `(category_id, [x, y, w, h])` in annotation order.
    pub boxes: Vec<(u32, [i64; 4])>,
    /// `[s, o, predicate]` indexing `boxes`.
    pub relationships: Vec<[u32; 3]>,
}

/// Splits `<scene>-<frame:06>.jpg`.
fn parse_file_name(name: &str) -> Option<(&str, u32)> {
    let stem = name.rsplit_once('.').map_or(name, |(s, _)| s);
    let (scene, frame) = stem.rsplit_once('-')?;
    Some((scene, frame.parse().ok()?))
}

fn json_error(path: &Path, e: &serde_json::Error) -> anyhow::Error {
    anyhow!(
        "{}: line {}, column {}: {e}",
        path.display(),
        e.line(),
        e.column()
    )
}

/// Reads `2DSG/<split>.json` and `2DSG/rel.json`: per scene, its frames sorted by index.
pub fn read_gt_2dsg(root: &Path, split: &str) -> Result<HashMap<String, Vec<GtFrame>>> {
    let split = coco_split_name(split);
    let coco_path = root.join("2DSG").join(format!("{split}.json"));
    let bytes =
        std::fs::read(&coco_path).with_context(|| format!("reading {}", coco_path.display()))?;
    let coco: CocoFile = serde_json::from_slice(&bytes).map_err(|e| json_error(&coco_path, &e))?;
    drop(bytes);
    let rel_path = root.join("2DSG").join("rel.json");
    let bytes =
        std::fs::read(&rel_path).with_context(|| format!("reading {}", rel_path.display()))?;
    let mut rel: HashMap<String, serde_json::Value> =
        serde_json::from_slice(&bytes).map_err(|e| json_error(&rel_path, &e))?;
    let rel_split: HashMap<String, Vec<[u32; 3]>> = match rel.remove(split) {
        Some(value) => serde_json::from_value(value)
            .map_err(|e| anyhow!("{}: \"{split}\": {e}", rel_path.display()))?,
        None => HashMap::new(),
    };

    let mut by_image: HashMap<u64, (String, GtFrame)> = HashMap::with_capacity(coco.images.len());
    for (index, image) in coco.images.iter().enumerate() {
        let (scene, frame) = parse_file_name(&image.file_name).ok_or_else(|| {
            anyhow!(
                "{}: images[{index}].file_name: expected \"<scene>-<frame:06>.jpg\", found {:?}",
                coco_path.display(),
                image.file_name
            )
        })?;
        let relationships = rel_split
            .get(&image.id.to_string())
            .cloned()
            .unwrap_or_default();
        by_image.insert(
            image.id,
            (
                scene.to_owned(),
                GtFrame {
                    frame,
                    boxes: Vec::new(),
                    relationships,
                },
            ),
        );
    }
    for (index, a) in coco.annotations.iter().enumerate() {
        let Some((_, frame)) = by_image.get_mut(&a.image_id) else {
            bail!(
                "{}: annotations[{index}].image_id: expected the id of an image, found {}",
                coco_path.display(),
                a.image_id
            );
        };
        let b = a.bbox.map(|v| v as i64);
        frame.boxes.push((a.category_id, b));
    }
    let mut scenes: HashMap<String, Vec<GtFrame>> = HashMap::new();
    for (_, (scene, frame)) in by_image {
        let box_count = frame.boxes.len();
        if let Some(r) = frame
            .relationships
            .iter()
            .find(|r| r[0] as usize >= box_count || r[1] as usize >= box_count)
        {
            bail!(
                "{}: relationship {r:?} of {scene} frame {}: expected indices below {box_count} (its annotations)",
                rel_path.display(),
                frame.frame
            );
        }
        scenes.entry(scene).or_default().push(frame);
    }
    for frames in scenes.values_mut() {
        frames.sort_by_key(|f| f.frame);
    }
    Ok(scenes)
}

/// What `_info.txt` says about depth.
#[derive(Clone, Copy, Debug)]
pub struct SequenceInfo {
    /// Depth intrinsics (and size).
    pub intrinsics: Intrinsics,
    /// Depth units per metre (`m_depthShift`).
    pub depth_shift: f64,
}

/// Reads `data/<scene>/sequence/_info.txt`.
pub fn read_info(sequence: &Path) -> Result<SequenceInfo> {
    let path = sequence.join("_info.txt");
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let mut values: HashMap<&str, &str> = HashMap::new();
    for line in text.lines() {
        if let Some((k, v)) = line.split_once('=') {
            values.insert(k.trim(), v.trim());
        }
    }
    let get = |key: &str| {
        values
            .get(key)
            .copied()
            .ok_or_else(|| anyhow!("{}: expected a line \"{key} = ...\"", path.display()))
    };
    let number = |key: &str| -> Result<f64> {
        get(key)?
            .parse::<f64>()
            .map_err(|e| anyhow!("{}: {key}: expected a number ({e})", path.display()))
    };
    let matrix: Vec<f64> = get("m_calibrationDepthIntrinsic")?
        .split_whitespace()
        .map(str::parse::<f64>)
        .collect::<Result<_, _>>()
        .map_err(|e| {
            anyhow!(
                "{}: m_calibrationDepthIntrinsic: expected 16 numbers ({e})",
                path.display()
            )
        })?;
    if matrix.len() != 16 {
        bail!(
            "{}: m_calibrationDepthIntrinsic: expected 16 numbers, found {}",
            path.display(),
            matrix.len()
        );
    }
    let width = number("m_depthWidth")?;
    let height = number("m_depthHeight")?;
    Ok(SequenceInfo {
        intrinsics: Intrinsics {
            width: width as u32,
            height: height as u32,
            fx: matrix[0],
            fy: matrix[5],
            cx: matrix[2],
            cy: matrix[6],
        },
        depth_shift: number("m_depthShift").unwrap_or(1000.0),
    })
}

/// Reads a binary 16-bit PGM (P5, big-endian) into metres (`value / depth_shift`).
pub fn read_depth_pgm(path: &Path, depth_shift: f64, out: &mut Vec<f64>) -> Result<(u32, u32)> {
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    let mut fields = Vec::with_capacity(4);
    let mut position = 0usize;
    while fields.len() < 4 {
        // skip whitespace and comments
        while position < bytes.len() {
            if bytes[position] == b'#' {
                while position < bytes.len() && bytes[position] != b'\n' {
                    position += 1;
                }
            } else if bytes[position].is_ascii_whitespace() {
                position += 1;
            } else {
                break;
            }
        }
        let start = position;
        while position < bytes.len() && !bytes[position].is_ascii_whitespace() {
            position += 1;
        }
        if start == position {
            bail!(
                "{}: byte {start}: expected a PGM header field",
                path.display()
            );
        }
        fields.push(String::from_utf8_lossy(&bytes[start..position]).into_owned());
    }
    position += 1; // the single whitespace after maxval
    if fields[0] != "P5" {
        bail!(
            "{}: expected a binary PGM (P5), found {:?}",
            path.display(),
            fields[0]
        );
    }
    let parse = |i: usize, what: &str| -> Result<u32> {
        fields[i]
            .parse()
            .map_err(|e| anyhow!("{}: header {what}: expected a number ({e})", path.display()))
    };
    let (width, height, maxval) = (parse(1, "width")?, parse(2, "height")?, parse(3, "maxval")?);
    let count = width as usize * height as usize;
    out.clear();
    out.reserve(count);
    if maxval > 255 {
        let data = bytes.get(position..position + 2 * count).ok_or_else(|| {
            anyhow!(
                "{}: expected {} bytes of 16-bit pixels after the header",
                path.display(),
                2 * count
            )
        })?;
        out.extend(
            data.chunks_exact(2)
                .map(|c| f64::from(u16::from_be_bytes([c[0], c[1]])) / depth_shift),
        );
    } else {
        let data = bytes.get(position..position + count).ok_or_else(|| {
            anyhow!(
                "{}: expected {count} bytes of 8-bit pixels after the header",
                path.display()
            )
        })?;
        out.extend(data.iter().map(|&c| f64::from(c) / depth_shift));
    }
    Ok((width, height))
}

/// Reads a `pose.txt` (4 lines of 4 numbers, camera-to-world).
pub fn read_pose(path: &Path) -> Result<Pose> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let values: Vec<f64> = text
        .split_whitespace()
        .map(str::parse::<f64>)
        .collect::<Result<_, _>>()
        .map_err(|e| anyhow!("{}: expected 16 numbers ({e})", path.display()))?;
    if values.len() != 16 {
        bail!(
            "{}: expected 16 numbers, found {}",
            path.display(),
            values.len()
        );
    }
    if values.iter().any(|v| !v.is_finite()) {
        bail!("{}: expected finite numbers", path.display());
    }
    let rotation = DMat3::from_cols_array_2d(&[
        [values[0], values[4], values[8]],
        [values[1], values[5], values[9]],
        [values[2], values[6], values[10]],
    ]);
    Ok(Pose {
        rotation,
        translation: DVec3::new(values[3], values[7], values[11]),
    })
}

/// The class mapping file.
#[derive(Clone, Debug, Deserialize)]
pub struct Mapping {
    /// Replica class to Visual Genome class (or "unknown").
    #[serde(rename = "Replica2VisualGenome")]
    pub replica_to_vg: HashMap<String, String>,
    /// The 150 object classes.
    #[serde(rename = "VisualGenome_list")]
    pub classes: Vec<String>,
    /// The 50 predicates.
    #[serde(rename = "VisualGenome_rel")]
    pub predicates: Vec<String>,
}

fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T> {
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_slice(&bytes).map_err(|e| json_error(path, &e))
}

/// Reads `ReplicaSSG/replica_to_visual_genome.json`.
pub fn read_mapping(root: &Path) -> Result<Mapping> {
    read_json(
        &root
            .join("ReplicaSSG")
            .join("replica_to_visual_genome.json"),
    )
}

#[derive(Deserialize)]
struct ObjectsFile {
    scans: Vec<ObjectsScan>,
}
#[derive(Deserialize)]
struct ObjectsScan {
    scan: String,
    objects: Vec<ObjectEntry>,
}
#[derive(Deserialize)]
struct ObjectEntry {
    label: String,
    id: String,
}

/// Reads `ReplicaSSG/objects.json`: per scene, `(id, label)` in file order.
pub fn read_objects(root: &Path) -> Result<HashMap<String, Vec<(u32, String)>>> {
    let path = root.join("ReplicaSSG").join("objects.json");
    let file: ObjectsFile = read_json(&path)?;
    let mut out = HashMap::new();
    for (s, scan) in file.scans.into_iter().enumerate() {
        let mut objects = Vec::with_capacity(scan.objects.len());
        for (o, object) in scan.objects.into_iter().enumerate() {
            let id: u32 = object.id.parse().map_err(|_| {
                anyhow!(
                    "{}: scans[{s}].objects[{o}].id: expected an integer string, found {:?}",
                    path.display(),
                    object.id
                )
            })?;
            objects.push((id, object.label));
        }
        out.insert(scan.scan, objects);
    }
    Ok(out)
}

#[derive(Deserialize)]
struct RelationshipsFile {
    scans: Vec<RelationshipsScan>,
}
#[derive(Deserialize)]
struct RelationshipsScan {
    scan: String,
    relationships: Vec<(u32, u32, u32, String)>,
}

/// Reads `ReplicaSSG/relationships.json`: per scene, `(subject, object, index, name)`.
pub fn read_relationships(root: &Path) -> Result<HashMap<String, Vec<(u32, u32, u32, String)>>> {
    let path = root.join("ReplicaSSG").join("relationships.json");
    let file: RelationshipsFile = read_json(&path)?;
    Ok(file
        .scans
        .into_iter()
        .map(|s| (s.scan, s.relationships))
        .collect())
}

/// Reads the `x y z` and `objectId` of every vertex of an ascii instance cloud.
pub fn read_instance_cloud(path: &Path) -> Result<(Vec<[f64; 3]>, Vec<u32>)> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut lines = text.lines().enumerate();
    let mut vertex_count = None;
    let mut in_vertex = false;
    let mut properties: Vec<String> = Vec::new();
    let mut ascii = false;
    for (number, line) in lines.by_ref() {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["format", "ascii", ..] => ascii = true,
            ["format", other, ..] => bail!(
                "{}: line {}: expected an ascii PLY, found format {other}",
                path.display(),
                number + 1
            ),
            ["element", "vertex", n] => {
                vertex_count = Some(n.parse::<usize>().map_err(|_| {
                    anyhow!(
                        "{}: line {}: expected a vertex count",
                        path.display(),
                        number + 1
                    )
                })?);
                in_vertex = true;
            }
            ["element", ..] => in_vertex = false,
            ["property", .., name] if in_vertex => properties.push((*name).to_owned()),
            ["end_header"] => break,
            _ => {}
        }
    }
    if !ascii {
        bail!(
            "{}: expected \"format ascii 1.0\" in the header",
            path.display()
        );
    }
    let count = vertex_count
        .ok_or_else(|| anyhow!("{}: expected an \"element vertex\" line", path.display()))?;
    let find = |name: &str| {
        properties
            .iter()
            .position(|p| p == name)
            .ok_or_else(|| anyhow!("{}: expected a vertex property {name}", path.display()))
    };
    let (ix, iy, iz, iid) = (find("x")?, find("y")?, find("z")?, find("objectId")?);
    let mut points = Vec::with_capacity(count);
    let mut ids = Vec::with_capacity(count);
    for _ in 0..count {
        let Some((number, line)) = lines.next() else {
            bail!(
                "{}: expected {count} vertices, the file ends after {}",
                path.display(),
                points.len()
            );
        };
        let words: Vec<&str> = line.split_whitespace().collect();
        let field = |i: usize| -> Result<f64> {
            words
                .get(i)
                .and_then(|w| w.parse::<f64>().ok())
                .ok_or_else(|| {
                    anyhow!(
                        "{}: line {}: expected {} numbers",
                        path.display(),
                        number + 1,
                        properties.len()
                    )
                })
        };
        // float32 in the file: widen the float32 value, as the published readers do.
        let single = |i: usize| -> Result<f64> {
            words
                .get(i)
                .and_then(|w| w.parse::<f32>().ok())
                .map(f64::from)
                .ok_or_else(|| {
                    anyhow!(
                        "{}: line {}: expected a float in column {}",
                        path.display(),
                        number + 1,
                        i + 1
                    )
                })
        };
        points.push([single(ix)?, single(iy)?, single(iz)?]);
        ids.push(field(iid)? as u32);
    }
    Ok((points, ids))
}
