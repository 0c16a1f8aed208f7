//! Where the files of a dataset root live (docs/replicassg-formats.md):
//!
//! ```text
//! <root>/data/<scene>/...                 Replica scene, sequence/, labels.instances.annotated.v2.ply
//! <root>/ReplicaSSG/*.json, *_scans.txt   annotations
//! <root>/2DSG/{train,val,test,rel}.json   2D scene graphs
//! ```
//!
//! A root may hold only `ReplicaSSG/`; [`DatasetLayout::detect`] also accepts a folder that
//! directly holds the annotation files (such as `replica_ssg/data`).

use std::path::{Path, PathBuf};

use crate::error::{Result, SchemaError};
use crate::info_semantic::InfoSemantic;
use crate::mapping::ClassMapping;
use crate::objects::ObjectsFile;
use crate::relationships::RelationshipsFile;
use crate::splits::Split;
use crate::trajectories::Trajectories;

pub use crate::scene_name::{MAX_SCENE_NAME_BYTES, check_scene_name};

/// Which dataset and label set a FROSS run or an evaluation works on (FROSS's
/// `--label_categories`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum LabelCategories {
    /// ReplicaSSG: `2DSG/`, `ReplicaSSG/`, Visual Genome classes and predicates.
    #[default]
    Replica,
    /// 3RScan + 3DSSG: `2DSG20/`, `3DSSG_subset/`, the 20 ScanNet classes and 7 predicates,
    /// rendered depth, images turned a quarter (docs/3rscan.md section 7).
    Scannet,
}

/// A per-frame file of a sequence: `frame-%06d.<suffix>`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FrameFile {
    /// `color.jpg`.
    Color,
    /// `depth.pgm` (16-bit millimetres).
    DepthPgm,
    /// `depth.jpg` (visualisation).
    DepthJpg,
    /// `pose.txt` (camera-to-world).
    Pose,
    /// `slam.pose.txt` (converted SLAM trajectory).
    SlamPose,
    /// `bb.txt` (instance boxes).
    Boxes,
}

impl FrameFile {
    /// The suffix after `frame-XXXXXX.`.
    #[must_use]
    pub fn suffix(self) -> &'static str {
        match self {
            Self::Color => "color.jpg",
            Self::DepthPgm => "depth.pgm",
            Self::DepthJpg => "depth.jpg",
            Self::Pose => "pose.txt",
            Self::SlamPose => "slam.pose.txt",
            Self::Boxes => "bb.txt",
        }
    }

    /// `frame-%06d.<suffix>`.
    #[must_use]
    pub fn file_name(self, frame: usize) -> String {
        format!("frame-{frame:06}.{}", self.suffix())
    }
}

/// The paths of a dataset.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DatasetLayout {
    root: PathBuf,
    annotations_dir: PathBuf,
}

impl DatasetLayout {
    /// Name of the annotation folder.
    pub const ANNOTATIONS_DIR: &'static str = "ReplicaSSG";
    /// Name of the 2D scene graph folder.
    pub const TWO_D_SG_DIR: &'static str = "2DSG";
    /// Name of the scene folder.
    pub const DATA_DIR: &'static str = "data";
    /// Name of the evaluation point cloud in a scene folder.
    pub const INSTANCE_CLOUD: &'static str = "labels.instances.annotated.v2.ply";

    /// The standard layout under `root` (annotations in `root/ReplicaSSG`).
    #[must_use]
    pub fn new(root: impl Into<PathBuf>) -> Self {
        let root = root.into();
        let annotations_dir = root.join(Self::ANNOTATIONS_DIR);
        Self {
            root,
            annotations_dir,
        }
    }

    /// A layout whose annotation files sit directly in `dir` (e.g. `replica_ssg/data`); scene
    /// and 2DSG paths are then resolved under `dir` too.
    #[must_use]
    pub fn annotations_only(dir: impl Into<PathBuf>) -> Self {
        let root = dir.into();
        Self {
            annotations_dir: root.clone(),
            root,
        }
    }

    /// The standard layout when `path/ReplicaSSG` exists or `path` holds no annotation file
    /// directly; otherwise (a folder holding `relationships.json`, `objects.json` or the
    /// mapping itself) [`Self::annotations_only`].
    #[must_use]
    pub fn detect(path: impl Into<PathBuf>) -> Self {
        let path = path.into();
        if path.join(Self::ANNOTATIONS_DIR).is_dir() {
            return Self::new(path);
        }
        let direct = [
            RelationshipsFile::FILE_NAME,
            ObjectsFile::FILE_NAME,
            ClassMapping::FILE_NAME,
        ]
        .iter()
        .any(|name| path.join(name).is_file());
        if direct {
            Self::annotations_only(path)
        } else {
            Self::new(path)
        }
    }

    /// The dataset root.
    #[must_use]
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// The folder holding the annotation files.
    #[must_use]
    pub fn annotations_dir(&self) -> &Path {
        &self.annotations_dir
    }

    /// `ReplicaSSG/objects.json`.
    #[must_use]
    pub fn objects_json(&self) -> PathBuf {
        self.annotations_dir.join(ObjectsFile::FILE_NAME)
    }

    /// `ReplicaSSG/relationships.json`.
    #[must_use]
    pub fn relationships_json(&self) -> PathBuf {
        self.annotations_dir.join(RelationshipsFile::FILE_NAME)
    }

    /// `ReplicaSSG/replica_to_visual_genome.json`.
    #[must_use]
    pub fn mapping_json(&self) -> PathBuf {
        self.annotations_dir.join(ClassMapping::FILE_NAME)
    }

    /// `ReplicaSSG/trajectories.json`.
    #[must_use]
    pub fn trajectories_json(&self) -> PathBuf {
        self.annotations_dir.join(Trajectories::FILE_NAME)
    }

    /// `ReplicaSSG/<split>_scans.txt`.
    #[must_use]
    pub fn split_file(&self, split: Split) -> PathBuf {
        self.annotations_dir.join(split.scans_file_name())
    }

    /// `data/`.
    #[must_use]
    pub fn data_dir(&self) -> PathBuf {
        self.root.join(Self::DATA_DIR)
    }

    /// `data/<scene>/`.
    #[must_use]
    pub fn scene_dir(&self, scene: &str) -> PathBuf {
        self.data_dir().join(scene)
    }

    /// `data/<scene>/mesh.ply`.
    #[must_use]
    pub fn mesh_ply(&self, scene: &str) -> PathBuf {
        self.scene_dir(scene).join("mesh.ply")
    }

    /// `data/<scene>/textures/`.
    #[must_use]
    pub fn textures_dir(&self, scene: &str) -> PathBuf {
        self.scene_dir(scene).join("textures")
    }

    /// `data/<scene>/habitat/`.
    #[must_use]
    pub fn habitat_dir(&self, scene: &str) -> PathBuf {
        self.scene_dir(scene).join("habitat")
    }

    /// `data/<scene>/habitat/mesh_semantic.ply`.
    #[must_use]
    pub fn mesh_semantic_ply(&self, scene: &str) -> PathBuf {
        self.habitat_dir(scene).join("mesh_semantic.ply")
    }

    /// `data/<scene>/habitat/sorted_faces.bin`.
    #[must_use]
    pub fn sorted_faces_bin(&self, scene: &str) -> PathBuf {
        self.habitat_dir(scene).join("sorted_faces.bin")
    }

    /// `data/<scene>/habitat/info_semantic.json`.
    #[must_use]
    pub fn info_semantic_json(&self, scene: &str) -> PathBuf {
        self.habitat_dir(scene).join(InfoSemantic::FILE_NAME)
    }

    /// `data/<scene>/labels.instances.annotated.v2.ply`.
    #[must_use]
    pub fn instance_cloud_ply(&self, scene: &str) -> PathBuf {
        self.scene_dir(scene).join(Self::INSTANCE_CLOUD)
    }

    /// `data/<scene>/trajectory_gt.txt` (TUM format).
    #[must_use]
    pub fn trajectory_gt_txt(&self, scene: &str) -> PathBuf {
        self.scene_dir(scene).join("trajectory_gt.txt")
    }

    /// `data/<scene>/association.txt` (ORB-SLAM3's input list, docs/slam.md section 2.1).
    #[must_use]
    pub fn association_txt(&self, scene: &str) -> PathBuf {
        self.scene_dir(scene)
            .join(crate::slam::Association::FILE_NAME)
    }

    /// `data/<scene>/orbslam3_settings.yaml` (ORB-SLAM3 camera settings, docs/slam.md section 2.3).
    #[must_use]
    pub fn orbslam_settings_yaml(&self, scene: &str) -> PathBuf {
        self.scene_dir(scene)
            .join(crate::slam::OrbSlamSettings::FILE_NAME)
    }

    /// `data/<scene>/slam_import.json` (what `slam import` did, docs/slam.md section 4).
    #[must_use]
    pub fn slam_import_json(&self, scene: &str) -> PathBuf {
        self.scene_dir(scene)
            .join(crate::slam::SlamImportRecord::FILE_NAME)
    }

    /// `data/<scene>/sequence/`.
    #[must_use]
    pub fn sequence_dir(&self, scene: &str) -> PathBuf {
        self.scene_dir(scene).join("sequence")
    }

    /// `data/<scene>/sequence/_info.txt`.
    #[must_use]
    pub fn info_txt(&self, scene: &str) -> PathBuf {
        self.sequence_dir(scene).join("_info.txt")
    }

    /// `data/<scene>/sequence/frame-%06d.<kind>`.
    #[must_use]
    pub fn frame_file(&self, scene: &str, frame: usize, kind: FrameFile) -> PathBuf {
        self.sequence_dir(scene).join(kind.file_name(frame))
    }

    /// `2DSG/`.
    #[must_use]
    pub fn two_d_sg_dir(&self) -> PathBuf {
        self.root.join(Self::TWO_D_SG_DIR)
    }

    /// `2DSG/{train,val,test}.json`.
    #[must_use]
    pub fn coco_json(&self, split: Split) -> PathBuf {
        self.two_d_sg_dir()
            .join(format!("{}.json", split.short_name()))
    }

    /// `2DSG/rel.json`.
    #[must_use]
    pub fn rel_json(&self) -> PathBuf {
        self.two_d_sg_dir().join("rel.json")
    }

    /// The scene folders under `data/` (symbolic links to folders included), sorted by name;
    /// empty when `data/` does not exist.
    ///
    /// # Errors
    /// [`SchemaError::Read`] when `data/` exists but cannot be listed.
    pub fn scenes_on_disk(&self) -> Result<Vec<String>> {
        let data = self.data_dir();
        if !data.is_dir() {
            return Ok(Vec::new());
        }
        let read_error = |source| SchemaError::Read {
            path: data.clone(),
            source,
        };
        let mut scenes = Vec::new();
        for entry in std::fs::read_dir(&data).map_err(read_error)? {
            let entry = entry.map_err(read_error)?;
            // `Path::is_dir` follows symbolic links: a scene linked into `data/` counts.
            if entry.path().is_dir()
                && let Some(name) = entry.file_name().to_str()
            {
                scenes.push(name.to_owned());
            }
        }
        scenes.sort();
        Ok(scenes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths() {
        let layout = DatasetLayout::new("/d");
        assert_eq!(
            layout.frame_file("room_0", 12, FrameFile::DepthPgm),
            Path::new("/d/data/room_0/sequence/frame-000012.depth.pgm")
        );
        assert_eq!(
            layout.split_file(Split::Validation),
            Path::new("/d/ReplicaSSG/validation_scans.txt")
        );
        assert_eq!(
            layout.coco_json(Split::Validation),
            Path::new("/d/2DSG/val.json")
        );
        assert_eq!(
            layout.info_semantic_json("a"),
            Path::new("/d/data/a/habitat/info_semantic.json")
        );
    }

    #[test]
    fn detect_annotations_only() {
        let dir = tempfile::tempdir().unwrap();
        assert_eq!(
            DatasetLayout::detect(dir.path()).annotations_dir(),
            dir.path().join("ReplicaSSG")
        );
        std::fs::write(dir.path().join("relationships.json"), "{}").unwrap();
        assert_eq!(
            DatasetLayout::detect(dir.path()).annotations_dir(),
            dir.path()
        );
        std::fs::create_dir(dir.path().join("ReplicaSSG")).unwrap();
        assert_eq!(
            DatasetLayout::detect(dir.path()).annotations_dir(),
            dir.path().join("ReplicaSSG")
        );
    }
}
