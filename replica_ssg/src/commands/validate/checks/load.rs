//! Reading a dataset's annotation files for the checks: missing and unreadable files become
//! findings, the rest [`DatasetAnnotations`].

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use schema::info_semantic::InfoSemantic;
use schema::mapping::ClassMapping;
use schema::objects::ObjectsFile;
use schema::relationships::RelationshipsFile;
use schema::splits::{SceneList, Split};
use schema::trajectories::Trajectories;
use schema::{DatasetLayout, SchemaError};

use super::findings::{Finding, FindingKind};

/// The annotation files of a dataset, as far as they could be read.
#[derive(Clone, Debug, Default)]
pub struct DatasetAnnotations {
    /// Where the files were read from (paths in findings).
    pub layout: Option<DatasetLayout>,
    /// `replica_to_visual_genome.json`.
    pub mapping: Option<ClassMapping>,
    /// `objects.json`.
    pub objects: Option<ObjectsFile>,
    /// `relationships.json`.
    pub relationships: Option<RelationshipsFile>,
    /// `trajectories.json`.
    pub trajectories: Option<Trajectories>,
    /// The split files that exist and parse.
    pub splits: Vec<(Split, SceneList)>,
    /// `data/<scene>/habitat/info_semantic.json` of the scenes that have one.
    pub info_semantic: BTreeMap<String, InfoSemantic>,
}

impl DatasetAnnotations {
    pub(super) fn path(&self, make: impl Fn(&DatasetLayout) -> PathBuf, fallback: &str) -> PathBuf {
        self.layout
            .as_ref()
            .map_or_else(|| PathBuf::from(fallback), make)
    }
}

/// Reads the annotation files of `layout`; missing and unreadable files become findings.
#[must_use]
pub fn load_annotations(layout: &DatasetLayout) -> (DatasetAnnotations, Vec<Finding>) {
    let mut findings = Vec::new();
    let mut annotations = DatasetAnnotations {
        layout: Some(layout.clone()),
        ..DatasetAnnotations::default()
    };
    annotations.mapping = load(
        &layout.mapping_json(),
        true,
        &mut findings,
        ClassMapping::read,
    );
    annotations.objects = load(
        &layout.objects_json(),
        true,
        &mut findings,
        ObjectsFile::read,
    );
    annotations.relationships = load(
        &layout.relationships_json(),
        true,
        &mut findings,
        RelationshipsFile::read,
    );
    annotations.trajectories = load(
        &layout.trajectories_json(),
        false,
        &mut findings,
        Trajectories::read,
    );
    for split in Split::ALL {
        if let Some(list) = load(
            &layout.split_file(split),
            false,
            &mut findings,
            SceneList::read,
        ) {
            annotations.splits.push((split, list));
        }
    }
    let mut scenes: BTreeSet<String> = BTreeSet::new();
    match layout.scenes_on_disk() {
        Ok(on_disk) => scenes.extend(on_disk),
        Err(error) => findings.push(unreadable(&layout.data_dir(), &error)),
    }
    scenes.extend(scene_names(&annotations));
    for scene in scenes {
        let path = layout.info_semantic_json(&scene);
        if !path.is_file() {
            continue;
        }
        let first_new = findings.len();
        if let Some(info) = load(&path, false, &mut findings, InfoSemantic::read) {
            annotations.info_semantic.insert(scene, info);
        } else {
            for finding in &mut findings[first_new..] {
                finding.scene = Some(scene.clone());
            }
        }
    }
    (annotations, findings)
}

pub(super) fn unreadable(path: &Path, error: &SchemaError) -> Finding {
    Finding::new(FindingKind::UnreadableFile, None, error.to_string()).at(path, None)
}

pub(super) fn load<T>(
    path: &Path,
    required: bool,
    findings: &mut Vec<Finding>,
    read: impl Fn(&Path) -> schema::Result<T>,
) -> Option<T> {
    if !path.exists() {
        let kind = if required {
            FindingKind::MissingRequiredFile
        } else {
            FindingKind::MissingOptionalFile
        };
        findings.push(
            Finding::new(kind, None, format!("{} does not exist", path.display())).at(path, None),
        );
        return None;
    }
    match read(path) {
        Ok(value) => Some(value),
        Err(error) => {
            findings.push(unreadable(path, &error));
            None
        }
    }
}

/// Every scene named by the annotation files.
pub(super) fn scene_names(annotations: &DatasetAnnotations) -> BTreeSet<String> {
    let mut scenes = BTreeSet::new();
    if let Some(objects) = &annotations.objects {
        scenes.extend(objects.scans.iter().map(|scan| scan.scan.clone()));
    }
    if let Some(relationships) = &annotations.relationships {
        scenes.extend(relationships.scans.iter().map(|scan| scan.scan.clone()));
    }
    if let Some(trajectories) = &annotations.trajectories {
        scenes.extend(trajectories.scenes.iter().map(|scene| scene.scene.clone()));
    }
    for (_, list) in &annotations.splits {
        scenes.extend(list.scenes.iter().cloned());
    }
    scenes.extend(annotations.info_semantic.keys().cloned());
    scenes
}
