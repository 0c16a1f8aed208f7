//! What `validate` reports: a finding's kind, its severity and where it was found.

use std::path::{Path, PathBuf};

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
    pub(super) fn new(kind: FindingKind, scene: Option<&str>, message: String) -> Self {
        Self {
            kind,
            severity: kind.severity(),
            scene: scene.map(str::to_owned),
            file: None,
            place: None,
            message,
        }
    }

    pub(super) fn at(mut self, file: &Path, place: Option<String>) -> Self {
        self.file = Some(file.to_path_buf());
        self.place = place;
        self
    }
}
