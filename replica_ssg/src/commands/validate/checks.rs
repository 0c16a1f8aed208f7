//! The checks of `replica-ssg validate`: a pure function over the loaded annotation files
//! ([`check_annotations`]) and the loader that turns unreadable files into findings
//! ([`load_annotations`]); [`validate`] does both and builds the report.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::{Path, PathBuf};

use schema::info_semantic::{InfoSemantic, SemanticObject};
use schema::mapping::{ClassLookup, ClassMapping, UNKNOWN_CLASS};
use schema::objects::{InstanceId, ObjectsFile, ScanObjects};
use schema::relationships::{Relationship, RelationshipsFile};
use schema::splits::{SceneList, Split};
use schema::trajectories::Trajectories;
use schema::{DatasetLayout, SchemaError};
use serde::Serialize;

/// How bad a finding is. Errors make `validate` exit with 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Severity {
    /// The dataset is wrong: a consumer would fail, or the published annotator would have
    /// refused the annotation.
    Error,
    /// Suspicious but usable: the published tools cope with it.
    Warning,
}

/// What a finding is about. Each kind has one severity ([`FindingKind::severity`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FindingKind {
    /// Error: `objects.json`, `relationships.json` or the mapping does not exist.
    MissingRequiredFile,
    /// Warning: `trajectories.json` or a split file does not exist (their checks are skipped).
    MissingOptionalFile,
    /// Error: a file exists but cannot be read or parsed.
    UnreadableFile,
    /// Error: a scene appears twice in `objects.json` or `relationships.json`.
    DuplicateScan,
    /// Error: two entries of a scene in `objects.json` have the same id.
    DuplicateObjectId,
    /// Warning: a scene's `objects.json` ids are not `0, 1, 2, ...` in order.
    ObjectIdsNotSequential,
    /// Error: a scene has relationships (or is in a split) but no `objects.json` entry.
    SceneWithoutObjects,
    /// Error: a scene in a split has no `relationships.json` entry.
    SceneWithoutRelationships,
    /// Warning: a scene in a split has no keyframes in `trajectories.json`.
    SceneWithoutTrajectory,
    /// Warning: a scene is listed in more than one split.
    SceneInSeveralSplits,
    /// Warning: an annotated scene is in no split.
    SceneNotInSplit,
    /// Error: a relationship id is not an object of its scene in `objects.json`.
    UnknownObjectId,
    /// Error: a relationship id is an object labelled `unknown` (an id without an object).
    ObjectWithoutClass,
    /// Error: a relationship id's Replica class maps to no Visual Genome class (missing from
    /// the mapping, mapped to `unknown`, or mapped to a name not in `VisualGenome_list`).
    UnmappedObjectClass,
    /// Error: a predicate name that is not in `VisualGenome_rel`.
    UnknownPredicate,
    /// Error: a predicate index that does not match its name in `VisualGenome_rel`.
    PredicateIndexMismatch,
    /// Error: the same `(subject, object, predicate)` appears more than once.
    DuplicateTriplet,
    /// Warning: a relationship of an object with itself.
    SelfRelationship,
    /// Warning: `near` without its swapped pair, or `above` without `(object, subject, under)`,
    /// which the published annotator always added.
    MissingInverse,
    /// Error: a relationship id that is not an object of the scene's `info_semantic.json`.
    IdNotInInfoSemantic,
    /// Error: `objects.json` disagrees with the scene's `info_semantic.json` (number of ids or a
    /// label).
    ObjectsDisagreeWithInfoSemantic,
    /// Warning: a Replica class used by objects (or `info_semantic.json`) is not a key of
    /// `Replica2VisualGenome`; its objects are left out of the 2D scene graphs.
    ReplicaClassNotInMapping,
    /// Error: `Replica2VisualGenome` maps a class to a name that is neither `unknown` nor in
    /// `VisualGenome_list`.
    MappingTargetNotVisualGenome,
    /// Warning: a trajectory with fewer than 2 keyframes (nothing to interpolate).
    ShortTrajectory,
    /// Warning: a keyframe rotation that is far from unit length (|q| off by more than 1e-3).
    NonUnitRotation,
}

impl FindingKind {
    /// Every kind, in the order of the declaration (and of the reports).
    pub const ALL: [Self; 25] = [
        Self::MissingRequiredFile,
        Self::MissingOptionalFile,
        Self::UnreadableFile,
        Self::DuplicateScan,
        Self::DuplicateObjectId,
        Self::ObjectIdsNotSequential,
        Self::SceneWithoutObjects,
        Self::SceneWithoutRelationships,
        Self::SceneWithoutTrajectory,
        Self::SceneInSeveralSplits,
        Self::SceneNotInSplit,
        Self::UnknownObjectId,
        Self::ObjectWithoutClass,
        Self::UnmappedObjectClass,
        Self::UnknownPredicate,
        Self::PredicateIndexMismatch,
        Self::DuplicateTriplet,
        Self::SelfRelationship,
        Self::MissingInverse,
        Self::IdNotInInfoSemantic,
        Self::ObjectsDisagreeWithInfoSemantic,
        Self::ReplicaClassNotInMapping,
        Self::MappingTargetNotVisualGenome,
        Self::ShortTrajectory,
        Self::NonUnitRotation,
    ];

    /// The severity of this kind.
    #[must_use]
    pub fn severity(self) -> Severity {
        match self {
            Self::MissingOptionalFile
            | Self::ObjectIdsNotSequential
            | Self::SceneWithoutTrajectory
            | Self::SceneInSeveralSplits
            | Self::SceneNotInSplit
            | Self::SelfRelationship
            | Self::MissingInverse
            | Self::ReplicaClassNotInMapping
            | Self::ShortTrajectory
            | Self::NonUnitRotation => Severity::Warning,
            Self::MissingRequiredFile
            | Self::UnreadableFile
            | Self::DuplicateScan
            | Self::DuplicateObjectId
            | Self::SceneWithoutObjects
            | Self::SceneWithoutRelationships
            | Self::UnknownObjectId
            | Self::ObjectWithoutClass
            | Self::UnmappedObjectClass
            | Self::UnknownPredicate
            | Self::PredicateIndexMismatch
            | Self::DuplicateTriplet
            | Self::IdNotInInfoSemantic
            | Self::ObjectsDisagreeWithInfoSemantic
            | Self::MappingTargetNotVisualGenome => Severity::Error,
        }
    }

    /// What a finding of this kind means, in a few words (for `validate --help`).
    #[must_use]
    pub fn description(self) -> &'static str {
        match self {
            Self::MissingRequiredFile => {
                "objects.json, relationships.json or the mapping does not exist"
            }
            Self::MissingOptionalFile => "trajectories.json or a split file does not exist",
            Self::UnreadableFile => "a file exists but cannot be read or parsed",
            Self::DuplicateScan => "a scene appears twice in objects.json or relationships.json",
            Self::DuplicateObjectId => "two objects of a scene have the same id",
            Self::ObjectIdsNotSequential => "a scene's object ids are not 0, 1, 2, ... in order",
            Self::SceneWithoutObjects => {
                "a scene has relationships (or is in a split) but no objects"
            }
            Self::SceneWithoutRelationships => "a scene in a split has no relationships",
            Self::SceneWithoutTrajectory => "a scene in a split has no keyframes",
            Self::SceneInSeveralSplits => "a scene is listed in more than one split",
            Self::SceneNotInSplit => "an annotated scene is in no split",
            Self::UnknownObjectId => "a relationship id is not an object of its scene",
            Self::ObjectWithoutClass => "a relationship id is an object labelled unknown",
            Self::UnmappedObjectClass => {
                "a relationship object's class maps to no Visual Genome class"
            }
            Self::UnknownPredicate => "a predicate name is not in VisualGenome_rel",
            Self::PredicateIndexMismatch => "a predicate index disagrees with its name",
            Self::DuplicateTriplet => "the same (subject, object, predicate) appears twice",
            Self::SelfRelationship => "a relationship of an object with itself",
            Self::MissingInverse => "near without its swapped pair, or above without under",
            Self::IdNotInInfoSemantic => "a relationship id is not in info_semantic.json",
            Self::ObjectsDisagreeWithInfoSemantic => {
                "objects.json disagrees with info_semantic.json"
            }
            Self::ReplicaClassNotInMapping => {
                "a Replica class of the objects is not in Replica2VisualGenome"
            }
            Self::MappingTargetNotVisualGenome => {
                "the mapping maps a class to a name not in VisualGenome_list"
            }
            Self::ShortTrajectory => "a trajectory has fewer than 2 keyframes",
            Self::NonUnitRotation => "a keyframe rotation is not of unit length",
        }
    }

    /// The snake_case name used in the reports.
    #[must_use]
    pub fn name(self) -> String {
        serde_json::to_value(self)
            .ok()
            .and_then(|value| value.as_str().map(str::to_owned))
            .unwrap_or_default()
    }
}

/// One finding.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Finding {
    /// What it is about.
    pub kind: FindingKind,
    /// Its severity (that of `kind`).
    pub severity: Severity,
    /// The scene, when it concerns one.
    pub scene: Option<String>,
    /// The file it was found in.
    pub file: Option<PathBuf>,
    /// Where in the file (a JSON path such as `$.scans[3].relationships[7]`, or a line).
    pub place: Option<String>,
    /// What is wrong, with the values involved.
    pub message: String,
}

impl Finding {
    fn new(kind: FindingKind, scene: Option<&str>, message: String) -> Self {
        Self {
            kind,
            severity: kind.severity(),
            scene: scene.map(str::to_owned),
            file: None,
            place: None,
            message,
        }
    }

    fn at(mut self, file: &Path, place: Option<String>) -> Self {
        self.file = Some(file.to_path_buf());
        self.place = place;
        self
    }
}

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
    fn path(&self, make: impl Fn(&DatasetLayout) -> PathBuf, fallback: &str) -> PathBuf {
        self.layout
            .as_ref()
            .map_or_else(|| PathBuf::from(fallback), make)
    }
}

/// Per-scene numbers of the report.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct SceneSummary {
    /// Scene name.
    pub scene: String,
    /// The splits listing it.
    pub splits: Vec<String>,
    /// Entries in `objects.json`.
    pub num_objects: Option<usize>,
    /// Relationships in `relationships.json`.
    pub num_relationships: Option<usize>,
    /// Keyframes in `trajectories.json`.
    pub num_keyframes: Option<usize>,
    /// Whether ids were also checked against `info_semantic.json`.
    pub info_semantic_checked: bool,
    /// Errors about this scene.
    pub num_errors: usize,
    /// Warnings about this scene.
    pub num_warnings: usize,
}

/// The result of `validate`.
#[derive(Clone, Debug, Serialize)]
pub struct ValidationReport {
    /// The dataset root.
    pub dataset: PathBuf,
    /// The folder the annotation files were read from.
    pub annotations_dir: PathBuf,
    /// Every scene named anywhere, sorted.
    pub scenes: Vec<SceneSummary>,
    /// Number of relationships over all scenes.
    pub num_relationships: usize,
    /// Every finding: dataset-wide ones first, then by scene, then by kind.
    pub findings: Vec<Finding>,
    /// Number of error findings.
    pub num_errors: usize,
    /// Number of warning findings.
    pub num_warnings: usize,
    /// Number of findings per kind.
    pub counts: BTreeMap<FindingKind, usize>,
}

impl ValidationReport {
    /// Whether any finding is an error.
    #[must_use]
    pub fn has_errors(&self) -> bool {
        self.num_errors > 0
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

fn unreadable(path: &Path, error: &SchemaError) -> Finding {
    Finding::new(FindingKind::UnreadableFile, None, error.to_string()).at(path, None)
}

fn load<T>(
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
fn scene_names(annotations: &DatasetAnnotations) -> BTreeSet<String> {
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

/// Runs every check on loaded annotations. Pure: no IO.
#[must_use]
pub fn check_annotations(annotations: &DatasetAnnotations) -> Vec<Finding> {
    let mut findings = Vec::new();
    let mapping_path = annotations.path(DatasetLayout::mapping_json, ClassMapping::FILE_NAME);
    let objects_path = annotations.path(DatasetLayout::objects_json, ObjectsFile::FILE_NAME);
    let relationships_path = annotations.path(
        DatasetLayout::relationships_json,
        RelationshipsFile::FILE_NAME,
    );
    let trajectories_path =
        annotations.path(DatasetLayout::trajectories_json, Trajectories::FILE_NAME);

    if let Some(mapping) = &annotations.mapping {
        check_mapping(mapping, &mapping_path, &mut findings);
    }

    // objects.json: one entry per scene, ids unique and sequential.
    let mut objects_by_scene: HashMap<&str, &ScanObjects> = HashMap::new();
    if let Some(objects) = &annotations.objects {
        for (index, scan) in objects.scans.iter().enumerate() {
            let place = format!("$.scans[{index}]");
            if objects_by_scene.insert(scan.scan.as_str(), scan).is_some() {
                findings.push(
                    Finding::new(
                        FindingKind::DuplicateScan,
                        Some(&scan.scan),
                        format!(
                            "scene {:?} appears more than once in objects.json",
                            scan.scan
                        ),
                    )
                    .at(&objects_path, Some(place.clone())),
                );
            }
            check_object_ids(scan, &objects_path, &place, &mut findings);
        }
    }

    if let Some(relationships) = &annotations.relationships {
        let mut seen = BTreeSet::new();
        for (scan_index, scan) in relationships.scans.iter().enumerate() {
            let place = format!("$.scans[{scan_index}]");
            if !seen.insert(scan.scan.as_str()) {
                findings.push(
                    Finding::new(
                        FindingKind::DuplicateScan,
                        Some(&scan.scan),
                        format!(
                            "scene {:?} appears more than once in relationships.json",
                            scan.scan
                        ),
                    )
                    .at(&relationships_path, Some(place.clone())),
                );
            }
            let context = SceneContext {
                scene: &scan.scan,
                objects: objects_by_scene.get(scan.scan.as_str()).copied(),
                objects_loaded: annotations.objects.is_some(),
                mapping: annotations.mapping.as_ref(),
                info: annotations
                    .info_semantic
                    .get(&scan.scan)
                    .map(InfoIndex::new),
                path: &relationships_path,
            };
            check_scene_relationships(&context, &scan.relationships, &place, &mut findings);
        }
    }

    for (scene, info) in &annotations.info_semantic {
        if let Some(scan) = objects_by_scene.get(scene.as_str()) {
            check_objects_against_info(scene, scan, info, &objects_path, &mut findings);
        }
    }

    if let Some(mapping) = &annotations.mapping {
        check_classes_in_mapping(annotations, mapping, &mapping_path, &mut findings);
    }
    if let Some(trajectories) = &annotations.trajectories {
        check_trajectories(trajectories, &trajectories_path, &mut findings);
    }
    check_splits(annotations, &objects_by_scene, &mut findings);
    findings
}

fn check_mapping(mapping: &ClassMapping, path: &Path, findings: &mut Vec<Finding>) {
    for (replica, _) in mapping.replica_to_vg() {
        if let ClassLookup::NotInVisualGenome(name) = mapping.lookup(replica) {
            findings.push(
                Finding::new(
                    FindingKind::MappingTargetNotVisualGenome,
                    None,
                    format!(
                        "Replica class {replica:?} maps to {name:?}, which is neither \
                         {UNKNOWN_CLASS:?} nor in VisualGenome_list"
                    ),
                )
                .at(path, Some(format!("$.Replica2VisualGenome[{replica:?}]"))),
            );
        }
    }
}

fn check_object_ids(scan: &ScanObjects, path: &Path, place: &str, findings: &mut Vec<Finding>) {
    let mut seen: HashMap<InstanceId, usize> = HashMap::with_capacity(scan.objects.len());
    let mut first_out_of_sequence = None;
    for (index, object) in scan.objects.iter().enumerate() {
        if let Some(first) = seen.insert(object.id, index) {
            findings.push(
                Finding::new(
                    FindingKind::DuplicateObjectId,
                    Some(&scan.scan),
                    format!(
                        "id {} appears at objects[{first}] and objects[{index}]",
                        object.id
                    ),
                )
                .at(path, Some(format!("{place}.objects[{index}]"))),
            );
        }
        if first_out_of_sequence.is_none() && usize::try_from(object.id.0).ok() != Some(index) {
            first_out_of_sequence = Some((index, object.id));
        }
    }
    if let Some((index, id)) = first_out_of_sequence {
        findings.push(
            Finding::new(
                FindingKind::ObjectIdsNotSequential,
                Some(&scan.scan),
                format!("ids are not 0, 1, 2, ... in order: objects[{index}] has id {id}"),
            )
            .at(path, Some(format!("{place}.objects[{index}]"))),
        );
    }
}

/// `info_semantic.json` objects by id.
struct InfoIndex<'a> {
    objects: HashMap<u32, &'a SemanticObject>,
}

impl<'a> InfoIndex<'a> {
    fn new(info: &'a InfoSemantic) -> Self {
        Self {
            objects: info
                .objects
                .iter()
                .map(|object| (object.id, object))
                .collect(),
        }
    }
}

struct SceneContext<'a> {
    scene: &'a str,
    objects: Option<&'a ScanObjects>,
    objects_loaded: bool,
    mapping: Option<&'a ClassMapping>,
    info: Option<InfoIndex<'a>>,
    path: &'a Path,
}

impl SceneContext<'_> {
    fn finding(&self, kind: FindingKind, place: String, message: String) -> Finding {
        Finding::new(kind, Some(self.scene), message).at(self.path, Some(place))
    }
}

fn triplet_text(relationship: &Relationship) -> String {
    format!(
        "[{}, {}, {}, {:?}]",
        relationship.subject,
        relationship.object,
        relationship.predicate_index.0,
        relationship.predicate
    )
}

fn check_scene_relationships(
    context: &SceneContext<'_>,
    relationships: &[Relationship],
    scan_place: &str,
    findings: &mut Vec<Finding>,
) {
    let place = |index: usize| format!("{scan_place}.relationships[{index}]");
    if context.objects.is_none() && context.objects_loaded && !relationships.is_empty() {
        findings.push(
            Finding::new(
                FindingKind::SceneWithoutObjects,
                Some(context.scene),
                format!(
                    "{} relationships but no objects.json entry: their ids cannot be checked",
                    relationships.len()
                ),
            )
            .at(context.path, Some(scan_place.to_owned())),
        );
    }
    // Triplets by (subject, object, predicate name) with their positions.
    let mut positions: BTreeMap<(InstanceId, InstanceId, &str), Vec<usize>> = BTreeMap::new();
    for (index, relationship) in relationships.iter().enumerate() {
        positions
            .entry((
                relationship.subject,
                relationship.object,
                relationship.predicate.as_str(),
            ))
            .or_default()
            .push(index);
        let text = triplet_text(relationship);
        if let Some(mapping) = context.mapping {
            match mapping.predicate_index(&relationship.predicate) {
                None => findings.push(context.finding(
                    FindingKind::UnknownPredicate,
                    place(index),
                    format!(
                        "{text}: predicate {:?} is not in VisualGenome_rel",
                        relationship.predicate
                    ),
                )),
                Some(expected) if expected != relationship.predicate_index => {
                    let at_index = mapping
                        .predicate_name(relationship.predicate_index)
                        .map_or_else(|| "out of range".to_owned(), |name| format!("{name:?}"));
                    findings.push(context.finding(
                        FindingKind::PredicateIndexMismatch,
                        place(index),
                        format!(
                            "{text}: index {} is {at_index} in VisualGenome_rel; {:?} is {}",
                            relationship.predicate_index.0, relationship.predicate, expected.0
                        ),
                    ));
                }
                Some(_) => {}
            }
        }
        if relationship.subject == relationship.object {
            findings.push(context.finding(
                FindingKind::SelfRelationship,
                place(index),
                format!("{text}: subject and object are the same instance"),
            ));
        }
        let ends: &[(&str, InstanceId)] = if relationship.subject == relationship.object {
            &[("subject", relationship.subject)]
        } else {
            &[
                ("subject", relationship.subject),
                ("object", relationship.object),
            ]
        };
        for &(role, id) in ends {
            check_end(context, role, id, &text, &place(index), findings);
        }
    }
    for ((subject, object, predicate), at) in &positions {
        if at.len() > 1 {
            let listed: Vec<String> = at.iter().map(|i| format!("[{i}]")).collect();
            findings.push(context.finding(
                FindingKind::DuplicateTriplet,
                place(at[1]),
                format!(
                    "({subject}, {object}, {predicate:?}) appears {} times: relationships{}",
                    at.len(),
                    listed.join(", ")
                ),
            ));
        }
    }
    // The published annotator's inverses (schema::relationships::INVERSE_RULES).
    for (index, relationship) in relationships.iter().enumerate() {
        let Some(inverse) = schema::relationships::inverse_of(&relationship.predicate) else {
            continue;
        };
        if relationship.subject == relationship.object {
            continue;
        }
        let key = (relationship.object, relationship.subject, inverse);
        if !positions.contains_key(&key) {
            findings.push(context.finding(
                FindingKind::MissingInverse,
                place(index),
                format!(
                    "{} has no inverse ({}, {}, {inverse:?})",
                    triplet_text(relationship),
                    relationship.object,
                    relationship.subject
                ),
            ));
        }
    }
}

fn check_end(
    context: &SceneContext<'_>,
    role: &str,
    id: InstanceId,
    text: &str,
    place: &str,
    findings: &mut Vec<Finding>,
) {
    if let Some(info) = &context.info
        && !info.objects.contains_key(&id.0)
    {
        findings.push(context.finding(
            FindingKind::IdNotInInfoSemantic,
            place.to_owned(),
            format!("{text}: {role} id {id} is not an object of info_semantic.json"),
        ));
    }
    let Some(objects) = context.objects else {
        return;
    };
    let Some(label) = objects.label_of(id) else {
        findings.push(context.finding(
            FindingKind::UnknownObjectId,
            place.to_owned(),
            format!(
                "{text}: {role} id {id} is not an object of the scene (objects.json lists {} ids)",
                objects.objects.len()
            ),
        ));
        return;
    };
    if label == UNKNOWN_CLASS {
        findings.push(context.finding(
            FindingKind::ObjectWithoutClass,
            place.to_owned(),
            format!("{text}: {role} id {id} is labelled {UNKNOWN_CLASS:?} in objects.json"),
        ));
        return;
    }
    let Some(mapping) = context.mapping else {
        return;
    };
    let why = match mapping.lookup(label) {
        ClassLookup::Class(..) => return,
        ClassLookup::Missing => "is not in Replica2VisualGenome".to_owned(),
        ClassLookup::Unknown => format!("maps to {UNKNOWN_CLASS:?}"),
        ClassLookup::NotInVisualGenome(name) => {
            format!("maps to {name:?}, which is not in VisualGenome_list")
        }
    };
    findings.push(context.finding(
        FindingKind::UnmappedObjectClass,
        place.to_owned(),
        format!("{text}: {role} id {id} has class {label:?}, which {why}"),
    ));
}

fn check_objects_against_info(
    scene: &str,
    scan: &ScanObjects,
    info: &InfoSemantic,
    path: &Path,
    findings: &mut Vec<Finding>,
) {
    let expected = ScanObjects::from_info_semantic(scene, info);
    if expected.objects.len() != scan.objects.len() {
        findings.push(
            Finding::new(
                FindingKind::ObjectsDisagreeWithInfoSemantic,
                Some(scene),
                format!(
                    "objects.json lists {} ids, info_semantic.json has {} (len of id_to_label)",
                    scan.objects.len(),
                    expected.objects.len()
                ),
            )
            .at(path, None),
        );
    }
    for object in &scan.objects {
        let Some(expected_label) = expected.label_of(object.id) else {
            continue;
        };
        if expected_label != object.label {
            findings.push(
                Finding::new(
                    FindingKind::ObjectsDisagreeWithInfoSemantic,
                    Some(scene),
                    format!(
                        "id {} is labelled {:?} in objects.json but {expected_label:?} by \
                         info_semantic.json",
                        object.id, object.label
                    ),
                )
                .at(path, None),
            );
        }
    }
}

fn check_classes_in_mapping(
    annotations: &DatasetAnnotations,
    mapping: &ClassMapping,
    mapping_path: &Path,
    findings: &mut Vec<Finding>,
) {
    // Class -> scene -> number of instances.
    let mut missing: BTreeMap<&str, BTreeMap<&str, usize>> = BTreeMap::new();
    if let Some(objects) = &annotations.objects {
        for scan in &objects.scans {
            for object in &scan.objects {
                if object.label != UNKNOWN_CLASS && !mapping.contains_replica_class(&object.label) {
                    *missing
                        .entry(object.label.as_str())
                        .or_default()
                        .entry(scan.scan.as_str())
                        .or_default() += 1;
                }
            }
        }
    }
    for (scene, info) in &annotations.info_semantic {
        for class in &info.classes {
            if class.name != UNKNOWN_CLASS && !mapping.contains_replica_class(&class.name) {
                missing
                    .entry(class.name.as_str())
                    .or_default()
                    .entry(scene.as_str())
                    .or_default();
            }
        }
    }
    for (class, scenes) in missing {
        let total: usize = scenes.values().sum();
        let listed: Vec<String> = scenes
            .iter()
            .map(|(scene, count)| format!("{scene} ({count})"))
            .collect();
        findings.push(
            Finding::new(
                FindingKind::ReplicaClassNotInMapping,
                None,
                format!(
                    "Replica class {class:?} is not in Replica2VisualGenome (objects: {total}; \
                     per scene: {})",
                    listed.join(", ")
                ),
            )
            .at(mapping_path, Some("$.Replica2VisualGenome".to_owned())),
        );
    }
}

fn check_trajectories(trajectories: &Trajectories, path: &Path, findings: &mut Vec<Finding>) {
    for scene in &trajectories.scenes {
        let place = format!("$[{:?}]", scene.scene);
        if scene.keyframes.len() < 2 {
            findings.push(
                Finding::new(
                    FindingKind::ShortTrajectory,
                    Some(&scene.scene),
                    format!(
                        "keyframes: {}; at least 2 are needed to interpolate a camera path",
                        scene.keyframes.len()
                    ),
                )
                .at(path, Some(place.clone())),
            );
        }
        for (index, keyframe) in scene.keyframes.iter().enumerate() {
            let length = keyframe.rotation.length();
            let off_unit = (length - 1.0).abs();
            if off_unit.is_nan() || off_unit > 1e-3 {
                findings.push(
                    Finding::new(
                        FindingKind::NonUnitRotation,
                        Some(&scene.scene),
                        format!("keyframe {index}: rotation has length {length}"),
                    )
                    .at(path, Some(format!("{place}[{index}].rotation"))),
                );
            }
        }
    }
}

fn check_splits(
    annotations: &DatasetAnnotations,
    objects_by_scene: &HashMap<&str, &ScanObjects>,
    findings: &mut Vec<Finding>,
) {
    let mut splits_of: BTreeMap<&str, Vec<Split>> = BTreeMap::new();
    for (split, list) in &annotations.splits {
        for scene in &list.scenes {
            splits_of.entry(scene.as_str()).or_default().push(*split);
        }
    }
    for (split, list) in &annotations.splits {
        let path = annotations.path(|layout| layout.split_file(*split), split.scans_file_name());
        for (index, scene) in list.scenes.iter().enumerate() {
            let place = Some(format!("line {}", index + 1));
            let finding = |kind, message: String| {
                Finding::new(kind, Some(scene), message).at(&path, place.clone())
            };
            if annotations.objects.is_some() && !objects_by_scene.contains_key(scene.as_str()) {
                findings.push(finding(
                    FindingKind::SceneWithoutObjects,
                    format!("{split} scene {scene:?} has no objects.json entry"),
                ));
            }
            if let Some(relationships) = &annotations.relationships
                && relationships.scan(scene).is_none()
            {
                findings.push(finding(
                    FindingKind::SceneWithoutRelationships,
                    format!("{split} scene {scene:?} has no relationships.json entry"),
                ));
            }
            if let Some(trajectories) = &annotations.trajectories
                && trajectories.scene(scene).is_none()
            {
                findings.push(finding(
                    FindingKind::SceneWithoutTrajectory,
                    format!("{split} scene {scene:?} has no keyframes in trajectories.json"),
                ));
            }
        }
    }
    for (scene, splits) in &splits_of {
        if splits.len() > 1 {
            let names: Vec<String> = splits.iter().map(ToString::to_string).collect();
            findings.push(Finding::new(
                FindingKind::SceneInSeveralSplits,
                Some(scene),
                format!("listed {} times: {}", splits.len(), names.join(", ")),
            ));
        }
    }
    if annotations.splits.is_empty() {
        return;
    }
    let mut annotated: BTreeSet<&str> = objects_by_scene.keys().copied().collect();
    if let Some(relationships) = &annotations.relationships {
        annotated.extend(relationships.scans.iter().map(|scan| scan.scan.as_str()));
    }
    for scene in annotated {
        if !splits_of.contains_key(scene) {
            findings.push(Finding::new(
                FindingKind::SceneNotInSplit,
                Some(scene),
                "annotated but listed in no split file".to_owned(),
            ));
        }
    }
}

/// Builds the report from loaded annotations and the findings of loading them.
#[must_use]
pub fn build_report(
    annotations: &DatasetAnnotations,
    mut findings: Vec<Finding>,
) -> ValidationReport {
    findings.extend(check_annotations(annotations));
    // Dataset-wide findings first, then by scene and kind; discovery order within.
    findings.sort_by(|a, b| (&a.scene, a.kind).cmp(&(&b.scene, b.kind)));
    let mut counts = BTreeMap::new();
    for finding in &findings {
        *counts.entry(finding.kind).or_insert(0) += 1;
    }
    let scenes = scene_names(annotations)
        .into_iter()
        .map(|scene| {
            let mine = findings
                .iter()
                .filter(|finding| finding.scene.as_deref() == Some(scene.as_str()));
            let (mut num_errors, mut num_warnings) = (0, 0);
            for finding in mine {
                match finding.severity {
                    Severity::Error => num_errors += 1,
                    Severity::Warning => num_warnings += 1,
                }
            }
            SceneSummary {
                splits: annotations
                    .splits
                    .iter()
                    .filter(|(_, list)| list.contains(&scene))
                    .map(|(split, _)| split.to_string())
                    .collect(),
                num_objects: annotations
                    .objects
                    .as_ref()
                    .and_then(|objects| objects.scan(&scene))
                    .map(|scan| scan.objects.len()),
                num_relationships: annotations
                    .relationships
                    .as_ref()
                    .and_then(|relationships| relationships.scan(&scene))
                    .map(|scan| scan.relationships.len()),
                num_keyframes: annotations
                    .trajectories
                    .as_ref()
                    .and_then(|trajectories| trajectories.scene(&scene))
                    .map(|trajectory| trajectory.keyframes.len()),
                info_semantic_checked: annotations.info_semantic.contains_key(&scene),
                num_errors,
                num_warnings,
                scene,
            }
        })
        .collect();
    let num_errors = findings
        .iter()
        .filter(|finding| finding.severity == Severity::Error)
        .count();
    let (dataset, annotations_dir) = annotations.layout.as_ref().map_or_else(
        || (PathBuf::new(), PathBuf::new()),
        |layout| {
            (
                layout.root().to_path_buf(),
                layout.annotations_dir().to_path_buf(),
            )
        },
    );
    ValidationReport {
        dataset,
        annotations_dir,
        scenes,
        num_relationships: annotations
            .relationships
            .as_ref()
            .map_or(0, RelationshipsFile::num_relationships),
        num_warnings: findings.len() - num_errors,
        num_errors,
        counts,
        findings,
    }
}

/// Loads and checks the dataset at `layout`.
#[must_use]
pub fn validate(layout: &DatasetLayout) -> ValidationReport {
    let (annotations, findings) = load_annotations(layout);
    build_report(&annotations, findings)
}
