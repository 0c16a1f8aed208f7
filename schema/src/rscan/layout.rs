//! Where the files of a 3RScan + 3DSSG root live (docs/3rscan.md section 1), as FROSS's
//! `prepare_datasets.sh` arranges them:
//!
//! ```text
//! ROOT/data/<scan>/mesh.refined.v2.obj (+ .mtl, texture), labels.instances.annotated.v2.ply,
//!                  semseg.v2.json, sequence/ (_info.txt, frame-XXXXXX.*)
//! ROOT/3DSSG/objects.json             (rio_renderer reads it as ROOT/data/objects.json)
//! ROOT/3DSSG_subset/relationships.json, classes.txt, relationships.txt, 3dssg_to_scannet.json,
//!                   train_scans.txt, validation_scans.txt, test_scans.txt, relationships20.json
//! ROOT/2DSG20/{train,val,test}.json, rel.json
//! ```

use std::path::{Path, PathBuf};

use crate::splits::Split;

/// The paths of a 3RScan root.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RscanLayout {
    /// The root.
    pub root: PathBuf,
}

impl RscanLayout {
    /// The layout of `root`.
    #[must_use]
    pub fn new(root: impl Into<PathBuf>) -> Self {
        Self { root: root.into() }
    }

    /// `ROOT/data`.
    #[must_use]
    pub fn data_dir(&self) -> PathBuf {
        self.root.join("data")
    }

    /// `ROOT/data/<scan>`.
    #[must_use]
    pub fn scan_dir(&self, scan: &str) -> PathBuf {
        self.data_dir().join(scan)
    }

    /// `ROOT/data/<scan>/sequence`.
    #[must_use]
    pub fn sequence_dir(&self, scan: &str) -> PathBuf {
        self.scan_dir(scan).join("sequence")
    }

    /// `ROOT/data/<scan>/mesh.refined.v2.obj`.
    #[must_use]
    pub fn mesh_obj(&self, scan: &str) -> PathBuf {
        self.scan_dir(scan).join("mesh.refined.v2.obj")
    }

    /// `ROOT/data/<scan>/labels.instances.annotated.v2.ply`.
    #[must_use]
    pub fn label_ply(&self, scan: &str) -> PathBuf {
        self.scan_dir(scan).join(super::LabelMesh::FILE_NAME)
    }

    /// `ROOT/data/<scan>/semseg.v2.json`.
    #[must_use]
    pub fn semseg_json(&self, scan: &str) -> PathBuf {
        self.scan_dir(scan).join(super::SemsegFile::FILE_NAME)
    }

    /// `ROOT/3DSSG/objects.json`, where FROSS's scripts read it.
    #[must_use]
    pub fn objects_json(&self) -> PathBuf {
        self.root
            .join("3DSSG")
            .join(super::SsgObjectsFile::FILE_NAME)
    }

    /// `ROOT/data/objects.json`, where the 3RScan download puts it and rio_renderer reads it.
    #[must_use]
    pub fn objects_json_in_data(&self) -> PathBuf {
        self.data_dir().join(super::SsgObjectsFile::FILE_NAME)
    }

    /// The `objects.json` to read: `3DSSG/objects.json` when it exists, else
    /// `data/objects.json` (before `prepare_datasets.sh` moved it).
    #[must_use]
    pub fn existing_objects_json(&self) -> PathBuf {
        let moved = self.objects_json();
        if moved.is_file() {
            moved
        } else {
            let original = self.objects_json_in_data();
            if original.is_file() { original } else { moved }
        }
    }

    /// `ROOT/3DSSG_subset`.
    #[must_use]
    pub fn subset_dir(&self) -> PathBuf {
        self.root.join("3DSSG_subset")
    }

    /// `ROOT/3DSSG_subset/relationships.json`.
    #[must_use]
    pub fn relationships_json(&self) -> PathBuf {
        self.subset_dir().join("relationships.json")
    }

    /// `ROOT/3DSSG_subset/relationships20.json`.
    #[must_use]
    pub fn relationships20_json(&self) -> PathBuf {
        self.subset_dir().join("relationships20.json")
    }

    /// `ROOT/3DSSG_subset/classes.txt`.
    #[must_use]
    pub fn classes_txt(&self) -> PathBuf {
        self.subset_dir().join("classes.txt")
    }

    /// `ROOT/3DSSG_subset/relationships.txt`.
    #[must_use]
    pub fn relationships_txt(&self) -> PathBuf {
        self.subset_dir().join("relationships.txt")
    }

    /// `ROOT/3DSSG_subset/3dssg_to_scannet.json`.
    #[must_use]
    pub fn scannet_mapping(&self) -> PathBuf {
        self.subset_dir().join(super::ScanNetMapping::FILE_NAME)
    }

    /// `ROOT/3DSSG_subset/<split>_scans.txt`.
    #[must_use]
    pub fn split_file(&self, split: Split) -> PathBuf {
        self.subset_dir().join(split.scans_file_name())
    }

    /// `ROOT/2DSG20`.
    #[must_use]
    pub fn sg2d20_dir(&self) -> PathBuf {
        self.root.join("2DSG20")
    }

    /// Whether `root` looks like a 3RScan root: it has `3DSSG_subset/`, `3DSSG/objects.json` or
    /// `data/objects.json`.
    #[must_use]
    pub fn looks_like(root: &Path) -> bool {
        let layout = Self::new(root);
        layout.subset_dir().is_dir()
            || layout.objects_json().is_file()
            || layout.objects_json_in_data().is_file()
    }
}
