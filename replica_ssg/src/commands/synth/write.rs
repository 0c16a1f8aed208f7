//! Writing a generated scene: the Replica scene folder (`mesh.ply`, `habitat/*`, `textures/*`)
//! and its entries in `ROOT/ReplicaSSG/`, merged with what is already there.

use std::path::{Path, PathBuf};

use renderer::mesh::ReplicaQuadMesh;
use schema::io::{JsonStyle, float_value, read_json, to_python_json, write_atomic};
use serde_json::{Map, Value, json};

use super::SynthError;
use super::SynthScene;
use super::layout::REPLICA_CLASSES;

/// The published `replica_to_visual_genome.json`, byte for byte.
pub const PUBLISHED_MAPPING: &str = include_str!("../../../data/replica_to_visual_genome.json");

/// The Replica class to Visual Genome mapping and predicate list in use.
#[derive(Clone, Debug)]
pub struct Mapping {
    replica_to_vg: Map<String, Value>,
    predicates: Vec<String>,
}

impl Mapping {
    /// Parses a mapping document.
    ///
    /// # Errors
    /// [`SynthError::Mapping`] when `Replica2VisualGenome` or `VisualGenome_rel` is missing.
    pub fn from_value(value: &Value, path: &Path) -> Result<Self, SynthError> {
        let bad = |what: &str| SynthError::Mapping {
            message: what.to_owned(),
            path: path.to_path_buf(),
        };
        let replica_to_vg = value
            .get("Replica2VisualGenome")
            .and_then(Value::as_object)
            .ok_or_else(|| bad("expected an object at $.Replica2VisualGenome"))?
            .clone();
        let predicates = value
            .get("VisualGenome_rel")
            .and_then(Value::as_array)
            .ok_or_else(|| bad("expected an array at $.VisualGenome_rel"))?
            .iter()
            .enumerate()
            .map(|(i, p)| {
                p.as_str()
                    .map(str::to_owned)
                    .ok_or_else(|| bad(&format!("expected a string at $.VisualGenome_rel[{i}]")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            replica_to_vg,
            predicates,
        })
    }

    /// The published mapping.
    ///
    /// # Panics
    /// Never: the embedded file is valid (checked by the tests).
    #[must_use]
    pub fn published() -> Self {
        let value: Value =
            serde_json::from_str(PUBLISHED_MAPPING).expect("the embedded mapping is valid JSON");
        Self::from_value(&value, Path::new("replica_to_visual_genome.json"))
            .expect("the embedded mapping has both lists")
    }

    /// Whether the class maps to a Visual Genome class (not `"unknown"`, not missing).
    #[must_use]
    pub fn is_annotatable(&self, class_name: &str) -> bool {
        self.replica_to_vg
            .get(class_name)
            .and_then(Value::as_str)
            .is_some_and(|vg| vg != "unknown")
    }

    /// Index of a predicate in `VisualGenome_rel`.
    #[must_use]
    pub fn predicate_index(&self, predicate: &str) -> Option<usize> {
        self.predicates.iter().position(|p| p == predicate)
    }
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> SynthError + '_ {
    move |source| SynthError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn create_dir(path: &Path) -> Result<(), SynthError> {
    std::fs::create_dir_all(path).map_err(io_error(path))
}

fn floats<const N: usize>(values: [f64; N]) -> Value {
    Value::Array(values.into_iter().map(float_value).collect())
}

/// `habitat/info_semantic.json` of a scene: all 101 Replica classes, one object per instance
/// with its oriented box (`rotation` x, y, z, w; world centre = R (center + translation)), and
/// `id_to_label` with one class id per instance id 0..=K (0 for the void id 0).
#[must_use]
pub fn info_semantic_value(scene: &SynthScene) -> Value {
    let classes: Vec<Value> = REPLICA_CLASSES
        .iter()
        .zip(1..)
        .map(|(name, id)| json!({"id": id, "name": name}))
        .collect();
    let objects: Vec<Value> = scene
        .layout
        .objects
        .iter()
        .map(|object| {
            let obb = object.oriented_box();
            let local_center = obb.rotation.inverse() * obb.center;
            // Split the local centre between `translation` (rounded to centimetres) and
            // `center`, so that readers must apply both.
            let translation = (local_center * 100.0).round() / 100.0;
            let center = local_center - translation;
            let q = obb.rotation;
            json!({
                "id": object.id,
                "class_id": object.class_id,
                "class_name": object.class_name,
                "oriented_bbox": {
                    "abb": {
                        "center": floats(center.to_array()),
                        "sizes": floats(obb.sizes.to_array()),
                    },
                    "orientation": {
                        "rotation": floats([q.x, q.y, q.z, q.w]),
                        "translation": floats(translation.to_array()),
                    },
                },
            })
        })
        .collect();
    let mut id_to_label = vec![Value::from(0)];
    id_to_label.extend(scene.layout.objects.iter().map(|o| Value::from(o.class_id)));
    json!({"classes": classes, "objects": objects, "id_to_label": id_to_label})
}

/// Paths of the files written for one scene.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct WrittenFiles {
    /// Every file written, in writing order.
    pub paths: Vec<PathBuf>,
}

impl WrittenFiles {
    fn put(&mut self, path: PathBuf, bytes: &[u8]) -> Result<(), SynthError> {
        write_atomic(&path, bytes)?;
        self.paths.push(path);
        Ok(())
    }
}

/// Writes `ROOT/data/<scene>/`: `mesh.ply`, `habitat/mesh_semantic.ply`,
/// `habitat/info_semantic.json`, `habitat/sorted_faces.bin`, `textures/parameters.json` and
/// `textures/<i>-color-ptex.hdr`.
///
/// # Errors
/// [`SynthError`] on any IO failure, naming the file.
pub fn write_scene_folder(
    root: &Path,
    scene: &SynthScene,
    files: &mut WrittenFiles,
) -> Result<(), SynthError> {
    let folder = root.join("data").join(&scene.name);
    let habitat = folder.join("habitat");
    let textures = folder.join("textures");
    create_dir(&habitat)?;
    create_dir(&textures)?;

    let mesh = &scene.mesh;
    let mut ply = ReplicaQuadMesh {
        positions: mesh.positions.iter().map(|p| p.to_array()).collect(),
        normals: mesh.normals.iter().map(|n| n.to_array()).collect(),
        colors: mesh.colors.clone(),
        quads: mesh.quads.clone(),
        quad_object_ids: mesh.quad_object_ids.clone(),
    };
    let mesh_path = folder.join("mesh.ply");
    ply.write_mesh_ply(&mesh_path)?;
    files.paths.push(mesh_path);
    // The semantic mesh: same geometry, vertex colours = the class colour of the vertex's object.
    let mut vertex_ids = vec![0_u16; ply.positions.len()];
    for (quad, &id) in mesh.quads.iter().zip(&mesh.quad_object_ids) {
        for &v in quad {
            vertex_ids[v as usize] = id;
        }
    }
    ply.colors = vertex_ids
        .iter()
        .map(|&id| {
            let class_id = scene
                .layout
                .objects
                .get(usize::from(id).wrapping_sub(1))
                .map_or(0, |o| o.class_id);
            class_color(class_id)
        })
        .collect();
    let semantic_path = habitat.join("mesh_semantic.ply");
    ply.write_semantic_ply(&semantic_path)?;
    files.paths.push(semantic_path);

    let info = to_python_json(&info_semantic_value(scene), JsonStyle::Indent(4));
    files.put(habitat.join("info_semantic.json"), info.as_bytes())?;
    files.put(
        habitat.join("sorted_faces.bin"),
        &super::ptex::sorted_faces_bytes(&scene.ptex_blocks),
    )?;

    let parameters = json!({
        "splitSize": float_value(scene.split_size_m),
        "tileSize": scene.tile_size,
    });
    files.put(
        textures.join("parameters.json"),
        to_python_json(&parameters, JsonStyle::Indent(4)).as_bytes(),
    )?;
    let mut object_colors = vec![[128_u8; 3]];
    object_colors.extend(scene.layout.objects.iter().map(|o| o.color));
    for (i, block) in scene.ptex_blocks.iter().enumerate() {
        let atlas = super::ptex::build_atlas(mesh, &object_colors, block, scene.tile_size);
        files.put(textures.join(format!("{i}-color-ptex.hdr")), &atlas)?;
    }
    Ok(())
}

/// A saturated colour per class id (golden-ratio hues), for the semantic mesh's vertex colours.
#[must_use]
pub fn class_color(class_id: i32) -> [u8; 3] {
    if class_id <= 0 {
        return [0, 0, 0];
    }
    let hue = (f64::from(class_id) * 0.618_033_988_749_895).fract() * 6.0;
    let value = if class_id % 2 == 0 { 0.95 } else { 0.75 };
    let saturation = 0.75;
    let chroma = value * saturation;
    let x = chroma * (1.0 - (hue % 2.0 - 1.0).abs());
    let (r, g, b) = match hue as u32 {
        0 => (chroma, x, 0.0),
        1 => (x, chroma, 0.0),
        2 => (0.0, chroma, x),
        3 => (0.0, x, chroma),
        4 => (x, 0.0, chroma),
        _ => (chroma, 0.0, x),
    };
    let m = value - chroma;
    [r, g, b].map(|c| ((c + m) * 255.0).round().clamp(0.0, 255.0) as u8)
}

/// Reads a JSON file if it exists.
fn read_existing(path: &Path) -> Result<Option<Value>, SynthError> {
    if path.exists() {
        Ok(Some(read_json(path)?))
    } else {
        Ok(None)
    }
}

/// Replaces the entry of `scene` in a `{"scans": [{"scan": name, <key>: [...]}]}` document (or
/// appends it), keeping every other scan as it was.
fn merge_scans(
    existing: Option<Value>,
    scene: &str,
    key: &str,
    entries: Value,
    path: &Path,
) -> Result<Value, SynthError> {
    let mut document = existing.unwrap_or_else(|| json!({"scans": []}));
    let Some(scans) = document.get_mut("scans").and_then(Value::as_array_mut) else {
        return Err(SynthError::Existing {
            place: "$.scans".to_owned(),
            message: "expected an array".to_owned(),
            path: path.to_path_buf(),
        });
    };
    let entry = json!({"scan": scene, key: entries});
    match scans
        .iter()
        .position(|s| s.get("scan").and_then(Value::as_str) == Some(scene))
    {
        Some(index) => scans[index] = entry,
        None => scans.push(entry),
    }
    Ok(document)
}

/// Writes the scene's entries into `ROOT/ReplicaSSG/`: `objects.json`, `relationships.json`,
/// `trajectories.json` (replacing an existing entry of the same scene, keeping the others), the
/// published mapping when none is there, and the split files (the scene goes into
/// `split_file` unless some split already lists it). Returns the mapping in use.
///
/// # Errors
/// [`SynthError`] on IO failures or malformed existing files.
pub fn write_annotations(
    root: &Path,
    scene: &SynthScene,
    split_file: &str,
    files: &mut WrittenFiles,
) -> Result<(), SynthError> {
    let folder = root.join("ReplicaSSG");
    create_dir(&folder)?;
    let mapping_path = folder.join("replica_to_visual_genome.json");
    let mapping = match read_existing(&mapping_path)? {
        Some(value) => Mapping::from_value(&value, &mapping_path)?,
        None => {
            files.put(mapping_path.clone(), PUBLISHED_MAPPING.as_bytes())?;
            Mapping::published()
        }
    };

    let objects_path = folder.join("objects.json");
    let mut objects = vec![json!({"label": "unknown", "id": "0"})];
    objects.extend(
        scene
            .layout
            .objects
            .iter()
            .map(|o| json!({"label": o.class_name, "id": o.id.to_string()})),
    );
    let document = merge_scans(
        read_existing(&objects_path)?,
        &scene.name,
        "objects",
        Value::Array(objects),
        &objects_path,
    )?;
    files.put(
        objects_path,
        to_python_json(&document, JsonStyle::Indent(4)).as_bytes(),
    )?;

    let relationships_path = folder.join("relationships.json");
    let mut relationships = Vec::with_capacity(scene.relationships.len());
    for r in &scene.relationships {
        let index = mapping
            .predicate_index(r.predicate)
            .ok_or_else(|| SynthError::Mapping {
                message: format!("predicate {:?} is not in $.VisualGenome_rel", r.predicate),
                path: mapping_path.clone(),
            })?;
        relationships.push(json!([r.subject, r.object, index, r.predicate]));
    }
    let document = merge_scans(
        read_existing(&relationships_path)?,
        &scene.name,
        "relationships",
        Value::Array(relationships),
        &relationships_path,
    )?;
    files.put(
        relationships_path,
        to_python_json(&document, JsonStyle::Indent(4)).as_bytes(),
    )?;

    let trajectories_path = folder.join("trajectories.json");
    let mut document = read_existing(&trajectories_path)?.unwrap_or_else(|| json!({}));
    let Some(map) = document.as_object_mut() else {
        return Err(SynthError::Existing {
            place: "$".to_owned(),
            message: "expected an object of scenes".to_owned(),
            path: trajectories_path,
        });
    };
    let keyframes: Vec<Value> = scene
        .keyframes
        .iter()
        .map(|k| json!({"translation": floats(k.translation), "rotation": floats(k.rotation)}))
        .collect();
    map.insert(scene.name.clone(), Value::Array(keyframes));
    files.put(
        trajectories_path,
        to_python_json(&document, JsonStyle::Indent(4)).as_bytes(),
    )?;

    write_splits(&folder, &scene.name, split_file, files)
}

/// Names of the three split files.
pub const SPLIT_FILES: [&str; 3] = ["train_scans.txt", "validation_scans.txt", "test_scans.txt"];

fn write_splits(
    folder: &Path,
    scene: &str,
    split_file: &str,
    files: &mut WrittenFiles,
) -> Result<(), SynthError> {
    let mut listed = false;
    let mut contents = Vec::with_capacity(SPLIT_FILES.len());
    for name in SPLIT_FILES {
        let path = folder.join(name);
        let text = if path.exists() {
            std::fs::read_to_string(&path).map_err(io_error(&path))?
        } else {
            String::new()
        };
        listed |= text.lines().any(|line| line.trim() == scene);
        contents.push((path, text));
    }
    for (path, text) in contents {
        let is_target = path.file_name().is_some_and(|n| n == split_file);
        if is_target && !listed {
            // The published files separate names by "\n" with no newline after the last.
            let mut text = text.trim_end_matches('\n').to_owned();
            if !text.is_empty() {
                text.push('\n');
            }
            text.push_str(scene);
            files.put(path, text.as_bytes())?;
        } else if !path.exists() {
            files.put(path, text.as_bytes())?;
        }
    }
    Ok(())
}
