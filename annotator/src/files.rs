//! The dataset files the annotator reads and writes, in the published ReplicaSSG layout, and
//! the atomic, change-detecting way it writes them.
//!
//! Writers reproduce Python's `json.dump(obj, f, indent=4)` (what the published labeller wrote):
//! four-space indentation, no trailing newline.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use glam::{DMat3, DQuat, DVec3};
use serde::{Deserialize, Serialize};

/// An error reading or writing a dataset file. Messages name the file and what was expected.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// The file could not be read.
    #[error("cannot read {path:?}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The IO error.
        source: std::io::Error,
    },
    /// The file is not the JSON we expected.
    #[error("malformed JSON at line {line}, column {column} of {path:?}: {message}")]
    Json {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What serde expected.
        message: String,
    },
    /// The file parsed but its contents are inconsistent.
    #[error("invalid contents at {place} of {path:?}: {message}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Where (a JSON path).
        place: String,
        /// What was expected.
        message: String,
    },
    /// Writing (temporary file, sync, rename) failed.
    #[error("cannot write {path:?}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// The IO error.
        source: std::io::Error,
    },
}

/// Reads and parses a JSON file.
///
/// # Errors
/// When the file cannot be read or does not parse as `T`.
pub fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<(T, Vec<u8>), FileError> {
    let bytes = fs::read(path).map_err(|source| FileError::Read {
        path: path.to_owned(),
        source,
    })?;
    let value = parse_json(path, &bytes)?;
    Ok((value, bytes))
}

/// Parses JSON bytes that came from `path` (only used in messages).
///
/// # Errors
/// When the bytes do not parse as `T`.
pub fn parse_json<T: for<'de> Deserialize<'de>>(path: &Path, bytes: &[u8]) -> Result<T, FileError> {
    serde_json::from_slice(bytes).map_err(|e| FileError::Json {
        path: path.to_owned(),
        line: e.line(),
        column: e.column(),
        message: e.to_string(),
    })
}

/// Serializes like Python's `json.dump(value, f, indent=4)`, through `schema::io`'s printer
/// (floats as Python's `repr`, `ensure_ascii`), without a trailing newline.
#[must_use]
pub fn to_python_json<T: Serialize>(value: &T) -> Vec<u8> {
    match serde_json::to_value(value) {
        Ok(v) => schema::io::to_python_json(&v, schema::io::JsonStyle::Indent(4)).into_bytes(),
        // Plain data structs with string keys always convert.
        Err(_) => Vec::new(),
    }
}

/// Writes `bytes` to `path` atomically and durably: a temporary file in the same folder, written,
/// flushed and synced, renamed over the target, then the folder synced. A kill at any moment
/// leaves either the old or the new file, never a partial one.
///
/// # Errors
/// When any step fails; the target is then unchanged.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    let err = |source| FileError::Write {
        path: path.to_owned(),
        source,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_owned(),
        _ => PathBuf::from("."),
    };
    fs::create_dir_all(&dir).map_err(err)?;
    schema::io::write_durable_with(path, |out| out.write_all(bytes)).map_err(err)?;
    Ok(())
}

/// Paths of a dataset root.
#[derive(Clone, Debug)]
pub struct DatasetPaths {
    /// The dataset root.
    pub root: PathBuf,
}

impl DatasetPaths {
    /// `ROOT/ReplicaSSG/relationships.json`.
    #[must_use]
    pub fn relationships(&self) -> PathBuf {
        self.root.join("ReplicaSSG").join("relationships.json")
    }
    /// `ROOT/ReplicaSSG/objects.json`.
    #[must_use]
    pub fn objects(&self) -> PathBuf {
        self.root.join("ReplicaSSG").join("objects.json")
    }
    /// `ROOT/ReplicaSSG/replica_to_visual_genome.json`.
    #[must_use]
    pub fn mapping(&self) -> PathBuf {
        self.root
            .join("ReplicaSSG")
            .join("replica_to_visual_genome.json")
    }
    /// `ROOT/ReplicaSSG/trajectories.json`.
    #[must_use]
    pub fn trajectories(&self) -> PathBuf {
        self.root.join("ReplicaSSG").join("trajectories.json")
    }
    /// `ROOT/data/<scene>`.
    #[must_use]
    pub fn scene_dir(&self, scene: &str) -> PathBuf {
        self.root.join("data").join(scene)
    }
    /// `ROOT/data/<scene>/habitat/info_semantic.json`.
    #[must_use]
    pub fn info_semantic(&self, scene: &str) -> PathBuf {
        self.scene_dir(scene)
            .join("habitat")
            .join("info_semantic.json")
    }
    /// `ROOT/data/<scene>/habitat/mesh_semantic.ply`.
    #[must_use]
    pub fn mesh_semantic(&self, scene: &str) -> PathBuf {
        self.scene_dir(scene)
            .join("habitat")
            .join("mesh_semantic.ply")
    }
    /// `ROOT/data/<scene>/mesh.ply`.
    #[must_use]
    pub fn mesh(&self, scene: &str) -> PathBuf {
        self.scene_dir(scene).join("mesh.ply")
    }
    /// The annotator's own folder (journal, review sidecars): `ROOT/annotator/`. The published
    /// files are never touched by what lives here.
    #[must_use]
    pub fn annotator_dir(&self) -> PathBuf {
        self.root.join("annotator")
    }
    /// `ROOT/annotator/journal.jsonl`: the journal shared by every instance in earlier
    /// versions, still recovered at start. Each instance now has its own
    /// ([`crate::journal::Journal::for_instance`]).
    #[must_use]
    pub fn journal(&self) -> PathBuf {
        self.annotator_dir().join("journal.jsonl")
    }
    /// `ROOT/annotator/review/<scene>.json`.
    #[must_use]
    pub fn review(&self, scene: &str) -> PathBuf {
        self.annotator_dir()
            .join("review")
            .join(format!("{scene}.json"))
    }

    /// Every scene of the dataset: the scans of `objects.json` and the folders of `data/`, sorted.
    #[must_use]
    pub fn scene_names(&self, objects: Option<&ObjectsDoc>) -> Vec<String> {
        let mut names: Vec<String> = objects
            .map(|o| o.scans.iter().map(|s| s.scan.clone()).collect())
            .unwrap_or_default();
        if let Ok(entries) = fs::read_dir(self.root.join("data")) {
            for entry in entries.flatten() {
                if entry.path().is_dir()
                    && let Some(name) = entry.file_name().to_str()
                {
                    names.push(name.to_owned());
                }
            }
        }
        names.sort();
        names.dedup();
        names
    }
}

/// One relationship triplet `[subject, object, predicate_index, predicate]`.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(from = "(u32, u32, u32, String)", into = "(u32, u32, u32, String)")]
pub struct Triplet {
    /// Subject instance id.
    pub subject: u32,
    /// Object instance id.
    pub object: u32,
    /// Index into `VisualGenome_rel`.
    pub predicate_index: u32,
    /// The predicate's name.
    pub predicate: String,
}

impl From<(u32, u32, u32, String)> for Triplet {
    fn from((subject, object, predicate_index, predicate): (u32, u32, u32, String)) -> Self {
        Self {
            subject,
            object,
            predicate_index,
            predicate,
        }
    }
}

impl From<Triplet> for (u32, u32, u32, String) {
    fn from(t: Triplet) -> Self {
        (t.subject, t.object, t.predicate_index, t.predicate)
    }
}

impl Triplet {
    /// `subject predicate object`, as the published labeller read them.
    #[must_use]
    pub fn text(&self) -> String {
        format!("{} {} {}", self.subject, self.predicate, self.object)
    }
    /// Same subject, object and predicate (the index follows from the name).
    #[must_use]
    pub fn same(&self, other: &Self) -> bool {
        self.subject == other.subject
            && self.object == other.object
            && self.predicate == other.predicate
    }
}

/// The relationships of one scan.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ScanRelationships {
    /// Scene name.
    pub scan: String,
    /// Its triplets, in file order.
    pub relationships: Vec<Triplet>,
}

/// `relationships.json`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RelationshipsDoc {
    /// One entry per scan.
    pub scans: Vec<ScanRelationships>,
}

impl RelationshipsDoc {
    /// The triplets of `scan` (empty when the scan has none).
    #[must_use]
    pub fn scan(&self, scan: &str) -> &[Triplet] {
        self.scans
            .iter()
            .find(|s| s.scan == scan)
            .map_or(&[], |s| &s.relationships)
    }
    /// The triplets of `scan`, the scan added at the end when missing.
    pub fn scan_mut(&mut self, scan: &str) -> &mut Vec<Triplet> {
        let index = if let Some(i) = self.scans.iter().position(|s| s.scan == scan) {
            i
        } else {
            self.scans.push(ScanRelationships {
                scan: scan.to_owned(),
                relationships: Vec::new(),
            });
            self.scans.len() - 1
        };
        &mut self.scans[index].relationships
    }
}

/// One object of `objects.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObjectEntry {
    /// Replica class (or `"unknown"`).
    pub label: String,
    /// Instance id, as a string.
    pub id: String,
}

/// The objects of one scan.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScanObjects {
    /// Scene name.
    pub scan: String,
    /// One entry per instance id.
    pub objects: Vec<ObjectEntry>,
}

/// `objects.json`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ObjectsDoc {
    /// One entry per scan.
    pub scans: Vec<ScanObjects>,
}

/// `replica_to_visual_genome.json`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MappingDoc {
    /// Replica class to Visual Genome class or `"unknown"`, in file order.
    #[serde(rename = "Replica2VisualGenome")]
    pub replica_to_vg: serde_json::Map<String, serde_json::Value>,
    /// The 150 Visual Genome object classes.
    #[serde(rename = "VisualGenome_list")]
    pub vg_classes: Vec<String>,
    /// The 50 Visual Genome predicates.
    #[serde(rename = "VisualGenome_rel")]
    pub vg_predicates: Vec<String>,
}

impl MappingDoc {
    /// The Visual Genome class of a Replica class; `None` when unmapped or `"unknown"`.
    #[must_use]
    pub fn vg_class(&self, replica_class: &str) -> Option<&str> {
        match self.replica_to_vg.get(replica_class)?.as_str()? {
            "unknown" => None,
            s => Some(s),
        }
    }
    /// The raw mapping value (`"unknown"` included), `None` when the class is not in the map.
    #[must_use]
    pub fn raw(&self, replica_class: &str) -> Option<String> {
        self.replica_to_vg
            .get(replica_class)
            .and_then(|v| v.as_str())
            .map(str::to_owned)
    }
    /// Sets (or, with `None`, removes) a class's mapping; new classes go at the end.
    pub fn set(&mut self, replica_class: &str, value: Option<&str>) {
        match value {
            Some(v) => {
                self.replica_to_vg.insert(
                    replica_class.to_owned(),
                    serde_json::Value::String(v.to_owned()),
                );
            }
            None => {
                self.replica_to_vg.shift_remove(replica_class);
            }
        }
    }
    /// Index of a predicate in `VisualGenome_rel`.
    #[must_use]
    pub fn predicate_index(&self, predicate: &str) -> Option<u32> {
        self.vg_predicates
            .iter()
            .position(|p| p == predicate)
            .and_then(|i| u32::try_from(i).ok())
    }
}

/// One camera keyframe of `trajectories.json`: the colour sensor's pose in habitat-sim's world
/// frame (y up; camera looks along its local -z), rotation stored `w, x, y, z`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Keyframe {
    /// Camera centre, habitat world.
    pub translation: [f64; 3],
    /// Camera-to-world rotation quaternion `w, x, y, z`.
    pub rotation: [f64; 4],
}

/// `trajectories.json`: scene name to keyframes, in file order.
pub type TrajectoriesDoc = serde_json::Map<String, serde_json::Value>;

/// Reads the keyframes of one scene from a trajectories document.
///
/// # Errors
/// When the scene's entry is not a list of keyframes.
pub fn keyframes_of(
    doc: &TrajectoriesDoc,
    scene: &str,
    path: &Path,
) -> Result<Vec<Keyframe>, FileError> {
    let Some(value) = doc.get(scene) else {
        return Ok(Vec::new());
    };
    serde_json::from_value(value.clone()).map_err(|e| FileError::Invalid {
        path: path.to_owned(),
        place: format!("$.{scene}"),
        message: format!("expected a list of {{translation, rotation}}: {e}"),
    })
}

/// Stores the keyframes of one scene (removing the scene when empty).
pub fn set_keyframes(doc: &mut TrajectoriesDoc, scene: &str, keyframes: &[Keyframe]) {
    if keyframes.is_empty() {
        doc.shift_remove(scene);
    } else if let Ok(v) = serde_json::to_value(keyframes) {
        doc.insert(scene.to_owned(), v);
    }
}

/// Replica-to-habitat rotation `H` (`p_h = (x, z, -y)`).
pub const HABITAT_FROM_REPLICA: DMat3 = DMat3::from_cols_array(&[
    1.0, 0.0, 0.0, // column x
    0.0, 0.0, -1.0, // column y
    0.0, 1.0, 0.0, // column z
]);

/// OpenCV-from-GL camera axes flip `F = diag(1, -1, -1)`.
pub const CV_FROM_GL: DMat3 =
    DMat3::from_cols_array(&[1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0]);

impl Keyframe {
    /// The keyframe as a Replica-world, OpenCV-axes camera pose:
    /// `R_pose = Hᵀ R_q F`, `t = Hᵀ p`.
    #[must_use]
    pub fn to_pose(&self) -> schema::Pose {
        let [w, x, y, z] = self.rotation;
        let q = DQuat::from_xyzw(x, y, z, w).normalize();
        let r_q = DMat3::from_quat(q);
        let h_t = HABITAT_FROM_REPLICA.transpose();
        schema::Pose {
            rotation: h_t * r_q * CV_FROM_GL,
            translation: h_t * DVec3::from_array(self.translation),
        }
    }

    /// The keyframe of a Replica-world, OpenCV-axes camera pose (inverse of [`Self::to_pose`]).
    #[must_use]
    pub fn from_pose(pose: &schema::Pose) -> Self {
        let r_q = HABITAT_FROM_REPLICA * pose.rotation * CV_FROM_GL;
        let q = DQuat::from_mat3(&r_q).normalize();
        let q = if q.w < 0.0 { -q } else { q };
        let p = HABITAT_FROM_REPLICA * pose.translation;
        Self {
            translation: p.to_array(),
            rotation: [q.w, q.x, q.y, q.z],
        }
    }
}

/// `info_semantic.json` (the parts the annotator uses).
#[derive(Clone, Debug, Default, Deserialize)]
pub struct InfoSemantic {
    /// Classes `{id, name}`.
    #[serde(default)]
    pub classes: Vec<InfoClass>,
    /// Labelled instances.
    #[serde(default)]
    pub objects: Vec<InfoObject>,
    /// Class id per instance id.
    #[serde(default)]
    pub id_to_label: Vec<i64>,
}

/// A class of `info_semantic.json`.
#[derive(Clone, Debug, Deserialize)]
pub struct InfoClass {
    /// Class id.
    pub id: i64,
    /// Class name.
    pub name: String,
}

/// An instance of `info_semantic.json`.
#[derive(Clone, Debug, Deserialize)]
pub struct InfoObject {
    /// Instance id.
    pub id: u32,
    /// Class id.
    #[serde(default)]
    pub class_id: i64,
    /// Class name.
    #[serde(default)]
    pub class_name: Option<String>,
    /// Oriented box.
    #[serde(default)]
    pub oriented_bbox: Option<InfoObb>,
}

/// `oriented_bbox`.
#[derive(Clone, Debug, Deserialize)]
pub struct InfoObb {
    /// Axis-aligned box in the box frame.
    pub abb: InfoAbb,
    /// Box-to-world transform.
    pub orientation: InfoOrientation,
}

/// `abb`.
#[derive(Clone, Debug, Deserialize)]
pub struct InfoAbb {
    /// Centre in the box frame.
    pub center: [f64; 3],
    /// Full edge lengths.
    pub sizes: [f64; 3],
}

/// `orientation`: world = R (p + t), quaternion stored `x, y, z, w`.
#[derive(Clone, Debug, Deserialize)]
pub struct InfoOrientation {
    /// Quaternion `x, y, z, w`.
    pub rotation: [f64; 4],
    /// Translation applied before the rotation.
    pub translation: [f64; 3],
}

/// An oriented box in the Replica world frame (z up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Obb {
    /// World centre.
    pub center: DVec3,
    /// Half edge lengths along the box axes.
    pub half_extents: DVec3,
    /// Box axes in the world (columns).
    pub rotation: DMat3,
}

impl Obb {
    /// The box of an `info_semantic.json` entry: centre `R (c + t)`, orientation `R`.
    #[must_use]
    pub fn from_info(obb: &InfoObb) -> Self {
        let [x, y, z, w] = obb.orientation.rotation;
        let q = DQuat::from_xyzw(x, y, z, w);
        let q = if q.length_squared() > 0.0 {
            q.normalize()
        } else {
            DQuat::IDENTITY
        };
        let r = DMat3::from_quat(q);
        let c = DVec3::from_array(obb.abb.center) + DVec3::from_array(obb.orientation.translation);
        Self {
            center: r * c,
            half_extents: DVec3::from_array(obb.abb.sizes).abs() * 0.5,
            rotation: r,
        }
    }

    /// An axis-aligned box.
    #[must_use]
    pub fn axis_aligned(min: DVec3, max: DVec3) -> Self {
        Self {
            center: (min + max) * 0.5,
            half_extents: (max - min).abs() * 0.5,
            rotation: DMat3::IDENTITY,
        }
    }

    /// The 8 corners in the world.
    #[must_use]
    pub fn corners(&self) -> [DVec3; 8] {
        let mut out = [DVec3::ZERO; 8];
        for (i, c) in out.iter_mut().enumerate() {
            let s = DVec3::new(
                if i & 1 == 0 { -1.0 } else { 1.0 },
                if i & 2 == 0 { -1.0 } else { 1.0 },
                if i & 4 == 0 { -1.0 } else { 1.0 },
            );
            *c = self.center + self.rotation * (s * self.half_extents);
        }
        out
    }

    /// World-axis-aligned bounds `(min, max)`.
    #[must_use]
    pub fn aabb(&self) -> (DVec3, DVec3) {
        let corners = self.corners();
        let mut min = corners[0];
        let mut max = corners[0];
        for c in &corners[1..] {
            min = min.min(*c);
            max = max.max(*c);
        }
        (min, max)
    }

    /// Box volume in cubic metres.
    #[must_use]
    pub fn volume(&self) -> f64 {
        8.0 * self.half_extents.x * self.half_extents.y * self.half_extents.z
    }
}

/// The annotator's per-scene review sidecar (`ROOT/annotator/review/<scene>.json`): pairs marked
/// "considered: no relationship", objects marked done, and rejected suggestions.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ReviewDoc {
    /// Unordered pairs `[a, b]` with `a < b`, sorted.
    #[serde(default)]
    pub considered_pairs: Vec<[u32; 2]>,
    /// Objects marked as looked at, sorted.
    #[serde(default)]
    pub done_objects: Vec<u32>,
    /// Rejected suggestions `subject predicate object`, sorted.
    #[serde(default)]
    pub rejected_suggestions: Vec<String>,
}

/// The Replica class of every instance id of one scan, from `objects.json` or, when the scan is
/// not there, from `info_semantic.json`.
#[must_use]
pub fn scene_labels(
    objects: Option<&ObjectsDoc>,
    info: Option<&InfoSemantic>,
    scene: &str,
) -> BTreeMap<u32, String> {
    let mut labels = BTreeMap::new();
    if let Some(scan) = objects.and_then(|o| o.scans.iter().find(|s| s.scan == scene)) {
        for o in &scan.objects {
            if let Ok(id) = o.id.parse::<u32>() {
                labels.insert(id, o.label.clone());
            }
        }
        return labels;
    }
    if let Some(info) = info {
        let names: BTreeMap<i64, &str> = info
            .classes
            .iter()
            .map(|c| (c.id, c.name.as_str()))
            .collect();
        for (id, class) in info.id_to_label.iter().enumerate() {
            let Ok(id) = u32::try_from(id) else { continue };
            let label = names
                .get(class)
                .copied()
                .filter(|_| *class > 0)
                .unwrap_or("unknown");
            labels.insert(id, label.to_owned());
        }
        for o in &info.objects {
            if let Some(name) = &o.class_name {
                labels.entry(o.id).or_insert_with(|| name.clone());
            }
        }
    }
    labels
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn python_json_layout() {
        let doc = RelationshipsDoc {
            scans: vec![ScanRelationships {
                scan: "room_0".into(),
                relationships: vec![Triplet::from((5, 33, 21, "in".to_owned()))],
            }],
        };
        // Python: json.dumps({"scans":[{"scan":"room_0","relationships":[[5,33,21,"in"]]}], indent=4)
        let expected = "{\n    \"scans\": [\n        {\n            \"scan\": \"room_0\",\n            \"relationships\": [\n                [\n                    5,\n                    33,\n                    21,\n                    \"in\"\n                ]\n            ]\n        }\n    ]\n}";
        assert_eq!(String::from_utf8(to_python_json(&doc)).unwrap(), expected);
    }

    #[test]
    fn published_files_roundtrip_byte_for_byte() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../replica_ssg/data");
        let (rels, bytes): (RelationshipsDoc, _) =
            read_json(&dir.join("relationships.json")).unwrap();
        assert!(to_python_json(&rels) == bytes, "relationships.json differs");
        let total: usize = rels.scans.iter().map(|s| s.relationships.len()).sum();
        assert_eq!(total, 581, "the spec's count");
        let (map, bytes): (MappingDoc, _) =
            read_json(&dir.join("replica_to_visual_genome.json")).unwrap();
        // The published mapping ends with a newline (the writer keeps a file's final newline).
        let mut ours = to_python_json(&map);
        ours.push(b'\n');
        assert!(ours == bytes, "replica_to_visual_genome.json differs");
        assert_eq!(map.vg_classes.len(), 150);
        assert_eq!(map.vg_predicates.len(), 50);
        let (traj, bytes): (TrajectoriesDoc, _) =
            read_json(&dir.join("trajectories.json")).unwrap();
        assert!(to_python_json(&traj) == bytes, "trajectories.json differs");
        let k = keyframes_of(&traj, "room_0", Path::new("t")).unwrap();
        assert_eq!(k.len(), 20, "spec 6.1: room_0 has 20 keyframes");
    }

    #[test]
    fn keyframe_pose_roundtrip_and_identity() {
        // Spec 5.3: for the identity habitat rotation R_pose = [[1,0,0],[0,0,1],[0,-1,0]] (rows)
        // and t_pose = (p_x, -p_z, p_y).
        let k = Keyframe {
            translation: [1.0, 2.0, 3.0],
            rotation: [1.0, 0.0, 0.0, 0.0],
        };
        let pose = k.to_pose();
        let rows = pose.rotation.transpose();
        assert!((rows.x_axis - DVec3::new(1.0, 0.0, 0.0)).length() < 1e-12);
        assert!((rows.y_axis - DVec3::new(0.0, 0.0, 1.0)).length() < 1e-12);
        assert!((rows.z_axis - DVec3::new(0.0, -1.0, 0.0)).length() < 1e-12);
        assert!((pose.translation - DVec3::new(1.0, -3.0, 2.0)).length() < 1e-12);
        let q = DQuat::from_rotation_y(0.7) * DQuat::from_rotation_x(-0.2);
        let k = Keyframe {
            translation: [0.5, 1.5, -2.0],
            rotation: [q.w, q.x, q.y, q.z],
        };
        let back = Keyframe::from_pose(&k.to_pose());
        for i in 0..4 {
            assert!((back.rotation[i] - k.rotation[i]).abs() < 1e-12);
        }
        for i in 0..3 {
            assert!((back.translation[i] - k.translation[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn obb_from_info_applies_translation_then_rotation() {
        // Rotation of 90 degrees about z (x, y, z, w) = (0, 0, sin 45, cos 45); centre + t = (1, 0, 0)
        // rotates to (0, 1, 0).
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let info = InfoObb {
            abb: InfoAbb {
                center: [0.5, 0.0, 0.0],
                sizes: [2.0, 1.0, 0.5],
            },
            orientation: InfoOrientation {
                rotation: [0.0, 0.0, s, s],
                translation: [0.5, 0.0, 0.0],
            },
        };
        let obb = Obb::from_info(&info);
        assert!((obb.center - DVec3::new(0.0, 1.0, 0.0)).length() < 1e-12);
        let (min, max) = obb.aabb();
        assert!((max - min - DVec3::new(1.0, 2.0, 0.5)).length() < 1e-12);
    }

    #[test]
    fn atomic_write_replaces_and_leaves_no_temp_files() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.json");
        write_atomic(&path, b"one").unwrap();
        write_atomic(&path, b"two").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"two");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
