//! The checks of `replica-ssg validate`: a pure function over the loaded annotation files
//! ([`check_annotations`]) and the loader that turns unreadable files into findings
//! ([`load_annotations`]); [`validate`] does both and builds the report.

mod files;
mod findings;
mod load;
mod report;
mod scene;

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::PathBuf;

use schema::DatasetLayout;
use schema::mapping::ClassMapping;
use schema::objects::{ObjectsFile, ScanObjects};
use schema::relationships::RelationshipsFile;
use schema::trajectories::Trajectories;

use files::{check_mapping, check_object_ids, check_splits, check_trajectories};
pub use findings::{Finding, FindingKind, Severity};
use load::scene_names;
pub use load::{DatasetAnnotations, load_annotations};
pub use report::{SceneSummary, ValidationReport};
use scene::{
    InfoIndex, SceneContext, check_classes_in_mapping, check_objects_against_info,
    check_scene_relationships,
};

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
