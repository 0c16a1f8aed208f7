//! Checks of one annotation file on its own: the mapping, a scene's object ids, the
//! trajectories, and the split files against the other files.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::Path;

use schema::mapping::{ClassLookup, ClassMapping, UNKNOWN_CLASS};
use schema::objects::{InstanceId, ScanObjects};
use schema::splits::Split;
use schema::trajectories::Trajectories;

use super::findings::{Finding, FindingKind};
use super::load::DatasetAnnotations;

pub(super) fn check_mapping(mapping: &ClassMapping, path: &Path, findings: &mut Vec<Finding>) {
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

pub(super) fn check_object_ids(
    scan: &ScanObjects,
    path: &Path,
    place: &str,
    findings: &mut Vec<Finding>,
) {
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

pub(super) fn check_trajectories(
    trajectories: &Trajectories,
    path: &Path,
    findings: &mut Vec<Finding>,
) {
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

pub(super) fn check_splits(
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
