//! Writing a generated scene: the Replica scene folder (`mesh.ply`, `habitat/*`, `textures/*`)
//! and its entries in `ROOT/ReplicaSSG/`, merged with what is already there.

use std::path::{Path, PathBuf};

use glam::DVec3;
use renderer::mesh::ReplicaQuadMesh;
use schema::info_semantic::{InfoSemantic, OrientedBbox, SemanticClass, SemanticObject};
use schema::io::{JsonStyle, float_value, to_python_json, write_atomic};
use schema::layout::DatasetLayout;
use schema::mapping::ClassMapping;
use schema::objects::{InstanceId, ObjectsFile, ScanObjects};
use schema::relationships::{Relationship, RelationshipsFile, ScanRelationships};
use schema::splits::{SceneList, Split};
use schema::trajectories::Trajectories;
use serde_json::json;

use super::layout::REPLICA_CLASSES;
use super::scene::{PUBLISHED_MAPPING, SynthError, SynthScene, published_mapping};

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> SynthError + '_ {
    move |source| SynthError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn create_dir(path: &Path) -> Result<(), SynthError> {
    std::fs::create_dir_all(path).map_err(io_error(path))
}

/// `habitat/info_semantic.json` of a scene: all 101 Replica classes, one object per instance
/// with its oriented box (`rotation` x, y, z, w; world centre = R (center + translation)), and
/// `id_to_label` with one class id per instance id 0..=K (0 for the void id 0).
#[must_use]
pub fn info_semantic(scene: &SynthScene) -> InfoSemantic {
    let classes = REPLICA_CLASSES
        .iter()
        .zip(1..)
        .map(|(name, id)| SemanticClass {
            id,
            name: (*name).to_owned(),
        })
        .collect();
    let objects = scene
        .layout
        .objects
        .iter()
        .map(|object| {
            let obb = object.oriented_box();
            let local_center = obb.rotation.inverse() * obb.center;
            // Split the local centre between `translation` (rounded to centimetres) and
            // `center`, so that readers must apply both.
            let translation: DVec3 = (local_center * 100.0).round() / 100.0;
            SemanticObject {
                id: u32::from(object.id),
                class_id: object.class_id,
                class_name: object.class_name.to_owned(),
                oriented_bbox: OrientedBbox {
                    abb_center: local_center - translation,
                    abb_sizes: obb.sizes,
                    rotation: obb.rotation,
                    translation,
                },
            }
        })
        .collect();
    let mut id_to_label = vec![0];
    id_to_label.extend(scene.layout.objects.iter().map(|o| o.class_id));
    InfoSemantic {
        classes,
        objects,
        id_to_label,
    }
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
    let layout = DatasetLayout::new(root);
    let habitat = layout.habitat_dir(&scene.name);
    let textures = layout.textures_dir(&scene.name);
    create_dir(&habitat)?;
    create_dir(&textures)?;

    let mesh = &scene.mesh;
    let mut ply = ReplicaQuadMesh {
        positions: mesh.positions.iter().map(glam::Vec3::to_array).collect(),
        normals: mesh.normals.iter().map(glam::Vec3::to_array).collect(),
        colors: mesh.colors.clone(),
        quads: mesh.quads.clone(),
        quad_object_ids: mesh.quad_object_ids.clone(),
    };
    let mesh_path = layout.mesh_ply(&scene.name);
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
    let semantic_path = layout.mesh_semantic_ply(&scene.name);
    ply.write_semantic_ply(&semantic_path)?;
    files.paths.push(semantic_path);

    let info_path = layout.info_semantic_json(&scene.name);
    info_semantic(scene).write(&info_path)?;
    files.paths.push(info_path);
    files.put(
        layout.sorted_faces_bin(&scene.name),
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
    // The hue in turns is the fractional part of `class_id` golden ratios (positive, so taking
    // it modulo 1 is the same as `fract`).
    let value = if class_id % 2 == 0 { 0.95 } else { 0.75 };
    renderer::overlay::hsv_color(f64::from(class_id) * 0.618_033_988_749_895, 0.75, value)
}

/// The annotation files already in `ROOT/ReplicaSSG/`, read (and checked) before anything is
/// written, so that a malformed existing file leaves the dataset untouched.
#[derive(Debug)]
pub struct ExistingAnnotations {
    layout: DatasetLayout,
    /// `None` when there is no mapping yet (the published one is written).
    mapping: Option<ClassMapping>,
    objects: ObjectsFile,
    relationships: RelationshipsFile,
    trajectories: Trajectories,
    /// Per split: its file, whether it exists, and its list.
    splits: Vec<(Split, PathBuf, bool, SceneList)>,
}

impl ExistingAnnotations {
    /// Reads the mapping, `objects.json`, `relationships.json`, `trajectories.json` and the
    /// split files of `root` (each empty when absent).
    ///
    /// # Errors
    /// [`SynthError`] naming the first existing file that cannot be read or parsed.
    pub fn read(root: &Path) -> Result<Self, SynthError> {
        let layout = DatasetLayout::new(root);
        let mapping_path = layout.mapping_json();
        let mapping = if mapping_path.exists() {
            Some(ClassMapping::read(&mapping_path)?)
        } else {
            None
        };
        let objects = read_or_default(&layout.objects_json(), ObjectsFile::read)?;
        let relationships = read_or_default(&layout.relationships_json(), RelationshipsFile::read)?;
        let trajectories = read_or_default(&layout.trajectories_json(), Trajectories::read)?;
        let mut splits = Vec::with_capacity(Split::ALL.len());
        for candidate in Split::ALL {
            let path = layout.split_file(candidate);
            let exists = path.exists();
            // The published split files have no newline after the last name.
            let list = if exists {
                SceneList::read(&path)?
            } else {
                SceneList {
                    scenes: Vec::new(),
                    trailing_newline: false,
                }
            };
            splits.push((candidate, path, exists, list));
        }
        Ok(Self {
            layout,
            mapping,
            objects,
            relationships,
            trajectories,
            splits,
        })
    }
}

/// Writes the scene's entries into `ROOT/ReplicaSSG/`: `objects.json`, `relationships.json`,
/// `trajectories.json` (replacing an existing entry of the same scene, keeping the others), the
/// published mapping when none is there, and the split files (the scene goes into `split`
/// unless some split already lists it; missing split files are created empty).
///
/// # Errors
/// [`SynthError`] on IO failures, malformed existing files, or a mapping without one of the
/// scene's predicates.
pub fn write_annotations(
    root: &Path,
    scene: &SynthScene,
    split: Split,
    files: &mut WrittenFiles,
) -> Result<(), SynthError> {
    let existing = ExistingAnnotations::read(root)?;
    merge_annotations(existing, scene, split, files)
}

/// Merges the scene's entries into annotation files read by [`ExistingAnnotations::read`] and
/// writes them (see [`write_annotations`]). Nothing is written when the mapping lacks one of
/// the scene's predicates.
///
/// # Errors
/// [`SynthError`] on IO failures or a mapping without one of the scene's predicates.
pub fn merge_annotations(
    existing: ExistingAnnotations,
    scene: &SynthScene,
    split: Split,
    files: &mut WrittenFiles,
) -> Result<(), SynthError> {
    let ExistingAnnotations {
        layout,
        mapping,
        mut objects,
        mut relationships,
        mut trajectories,
        splits,
    } = existing;
    let mapping_path = layout.mapping_json();
    let write_mapping = mapping.is_none();
    let mapping = mapping.unwrap_or_else(published_mapping);

    let mut list = Vec::with_capacity(scene.relationships.len());
    for r in &scene.relationships {
        let predicate_index =
            mapping
                .predicate_index(r.predicate)
                .ok_or_else(|| SynthError::Mapping {
                    message: format!("predicate {:?} is not in $.VisualGenome_rel", r.predicate),
                    path: mapping_path.clone(),
                })?;
        list.push(Relationship {
            subject: InstanceId(u32::from(r.subject)),
            object: InstanceId(u32::from(r.object)),
            predicate_index,
            predicate: r.predicate.to_owned(),
        });
    }

    create_dir(layout.annotations_dir())?;
    if write_mapping {
        files.put(mapping_path, PUBLISHED_MAPPING.as_bytes())?;
    }

    // objects.json: as the published extract_objects.py builds it from info_semantic.json.
    let objects_path = layout.objects_json();
    let entry = ScanObjects::from_info_semantic(&scene.name, &info_semantic(scene));
    match objects.scans.iter_mut().find(|s| s.scan == scene.name) {
        Some(existing) => *existing = entry,
        None => objects.scans.push(entry),
    }
    objects.write(&objects_path)?;
    files.paths.push(objects_path);

    let relationships_path = layout.relationships_json();
    let entry = ScanRelationships {
        scan: scene.name.clone(),
        relationships: list,
    };
    match relationships
        .scans
        .iter_mut()
        .find(|s| s.scan == scene.name)
    {
        Some(existing) => *existing = entry,
        None => relationships.scans.push(entry),
    }
    relationships.write(&relationships_path)?;
    files.paths.push(relationships_path);

    let trajectories_path = layout.trajectories_json();
    trajectories.set_scene(&scene.name, scene.keyframes.clone());
    trajectories.write(&trajectories_path)?;
    files.paths.push(trajectories_path);

    write_splits(&scene.name, split, splits, files)
}

/// Reads a file with `read` if it exists, else the empty default.
fn read_or_default<T: Default>(
    path: &Path,
    read: impl FnOnce(&Path) -> schema::error::Result<T>,
) -> Result<T, SynthError> {
    if path.exists() {
        Ok(read(path)?)
    } else {
        Ok(T::default())
    }
}

fn write_splits(
    scene: &str,
    split: Split,
    lists: Vec<(Split, PathBuf, bool, SceneList)>,
    files: &mut WrittenFiles,
) -> Result<(), SynthError> {
    let listed = lists.iter().any(|(_, _, _, list)| list.contains(scene));
    for (candidate, path, exists, mut list) in lists {
        if candidate == split && !listed {
            list.scenes.push(scene.to_owned());
            list.write(&path)?;
            files.paths.push(path);
        } else if !exists {
            list.write(&path)?;
            files.paths.push(path);
        }
    }
    Ok(())
}
