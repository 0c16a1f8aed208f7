//! Checks of one scene across files: its relationships against its objects, the mapping and
//! its `info_semantic.json`, and its objects' classes.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use schema::info_semantic::{InfoSemantic, SemanticObject};
use schema::mapping::{ClassLookup, ClassMapping, UNKNOWN_CLASS};
use schema::objects::{InstanceId, ScanObjects};
use schema::relationships::Relationship;

use super::findings::{Finding, FindingKind};
use super::load::DatasetAnnotations;

/// `info_semantic.json` objects by id.
pub(super) struct InfoIndex<'a> {
    pub(super) objects: HashMap<u32, &'a SemanticObject>,
}

impl<'a> InfoIndex<'a> {
    pub(super) fn new(info: &'a InfoSemantic) -> Self {
        Self {
            objects: info
                .objects
                .iter()
                .map(|object| (object.id, object))
                .collect(),
        }
    }
}

pub(super) struct SceneContext<'a> {
    pub(super) scene: &'a str,
    pub(super) objects: Option<&'a ScanObjects>,
    pub(super) objects_loaded: bool,
    pub(super) mapping: Option<&'a ClassMapping>,
    pub(super) info: Option<InfoIndex<'a>>,
    pub(super) path: &'a Path,
}

impl SceneContext<'_> {
    pub(super) fn finding(&self, kind: FindingKind, place: String, message: String) -> Finding {
        Finding::new(kind, Some(self.scene), message).at(self.path, Some(place))
    }
}

pub(super) fn triplet_text(relationship: &Relationship) -> String {
    format!(
        "[{}, {}, {}, {:?}]",
        relationship.subject,
        relationship.object,
        relationship.predicate_index.0,
        relationship.predicate
    )
}

pub(super) fn check_scene_relationships(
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

pub(super) fn check_end(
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

pub(super) fn check_objects_against_info(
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

pub(super) fn check_classes_in_mapping(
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
