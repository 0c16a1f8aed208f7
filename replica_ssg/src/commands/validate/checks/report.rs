//! The report of `validate`: per-scene numbers and every finding.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::Serialize;

use super::findings::{Finding, FindingKind};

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
