//! `validate` on a small dataset with every kind of finding planted, and on the published files.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use schema::DatasetLayout;

use super::checks::{FindingKind, ValidationReport, validate};
use super::{ValidateArgs, ValidateConfig, format_report, run};

fn write(root: &Path, relative: &str, text: &str) {
    let path = root.join(relative);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}

fn info_object(id: u32, class_id: i32, name: &str) -> String {
    format!(
        r#"{{"id": {id}, "class_id": {class_id}, "class_name": "{name}", "oriented_bbox": {{
            "abb": {{"center": [0, 0, 0], "sizes": [1, 1, 1]}},
            "orientation": {{"rotation": [0, 0, 0, 1], "translation": [0, 0, 0]}}}}}}"#
    )
}

/// A dataset root in which every kind of finding is planted (see the comments).
fn planted_dataset() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    // "lamp" maps to a name that is not a Visual Genome class; "bin" maps to unknown; "sofa"
    // (used below) is missing.
    write(
        root,
        "ReplicaSSG/replica_to_visual_genome.json",
        r#"{"Replica2VisualGenome": {"chair": "chair", "table": "table", "cup": "cup",
            "bin": "unknown", "lamp": "lampshade"},
            "VisualGenome_list": ["chair", "table", "cup"],
            "VisualGenome_rel": ["above", "near", "on", "under"]}"#,
    );
    // scene_b: ids not sequential (objects[1] has id 2) and id 2 twice.
    write(
        root,
        "ReplicaSSG/objects.json",
        r#"{"scans": [
            {"scan": "scene_a", "objects": [{"label": "unknown", "id": "0"},
                {"label": "chair", "id": "1"}, {"label": "table", "id": "2"},
                {"label": "cup", "id": "3"}, {"label": "bin", "id": "4"},
                {"label": "sofa", "id": "5"}, {"label": "lamp", "id": "6"}]},
            {"scan": "scene_b", "objects": [{"label": "unknown", "id": "0"},
                {"label": "chair", "id": "2"}, {"label": "table", "id": "2"}]}]}"#,
    );
    write(
        root,
        "ReplicaSSG/relationships.json",
        r#"{"scans": [
            {"scan": "scene_a", "relationships": [
                [1, 2, 2, "on"],
                [3, 2, 2, "on"],
                [1, 3, 1, "near"],
                [3, 2, 0, "above"],
                [1, 2, 2, "on"],
                [1, 9, 2, "on"],
                [0, 2, 2, "on"],
                [4, 2, 2, "on"],
                [5, 2, 2, "on"],
                [2, 2, 2, "on"],
                [1, 2, 5, "beside"],
                [2, 1, 1, "on"],
                [6, 1, 2, "on"]]},
            {"scan": "scene_b", "relationships": []},
            {"scan": "scene_c", "relationships": [[1, 2, 2, "on"]]},
            {"scan": "scene_c", "relationships": []}]}"#,
    );
    // One keyframe, rotation of length 2.
    write(
        root,
        "ReplicaSSG/trajectories.json",
        r#"{"scene_a": [{"translation": [0, 0, 0], "rotation": [2, 0, 0, 0]}]}"#,
    );
    // scene_d has nothing; scene_a is in two splits; no train_scans.txt.
    write(
        root,
        "ReplicaSSG/validation_scans.txt",
        "scene_a\nscene_d\n",
    );
    write(root, "ReplicaSSG/test_scans.txt", "scene_a");
    // info_semantic.json of scene_a: id 3 is a "mug" there; id 9 does not exist.
    let objects: Vec<String> = [
        (1, 1, "chair"),
        (2, 2, "table"),
        (3, 3, "mug"),
        (4, 4, "bin"),
        (5, 5, "sofa"),
        (6, 6, "lamp"),
    ]
    .iter()
    .map(|&(id, class_id, name)| info_object(id, class_id, name))
    .collect();
    write(
        root,
        "data/scene_a/habitat/info_semantic.json",
        &format!(
            r#"{{"classes": [{{"id": 1, "name": "chair"}}], "objects": [{}],
                "id_to_label": [0, 1, 2, 3, 4, 5, 6]}}"#,
            objects.join(", ")
        ),
    );
    // scene_b's info_semantic.json is truncated.
    write(
        root,
        "data/scene_b/habitat/info_semantic.json",
        r#"{"classes": ["#,
    );
    dir
}

fn counts(report: &ValidationReport) -> BTreeMap<FindingKind, usize> {
    report.counts.clone()
}

fn find<'a>(
    report: &'a ValidationReport,
    kind: FindingKind,
    scene: Option<&str>,
) -> Vec<&'a super::checks::Finding> {
    report
        .findings
        .iter()
        .filter(|finding| finding.kind == kind && finding.scene.as_deref() == scene)
        .collect()
}

#[test]
fn every_planted_finding_is_found() {
    let dir = planted_dataset();
    let report = validate(&DatasetLayout::detect(dir.path()));
    let text = format_report(&report, 0);
    let counts = counts(&report);
    use FindingKind as K;
    // Expected counts, from the planted data above.
    let expected = [
        (K::MissingOptionalFile, 1),             // train_scans.txt
        (K::UnreadableFile, 1),                  // scene_b info_semantic.json
        (K::DuplicateScan, 1),                   // scene_c in relationships.json
        (K::DuplicateObjectId, 1),               // scene_b id 2
        (K::ObjectIdsNotSequential, 1),          // scene_b
        (K::SceneWithoutObjects, 2),             // scene_c relationships, scene_d split
        (K::SceneWithoutRelationships, 1),       // scene_d
        (K::SceneWithoutTrajectory, 1),          // scene_d
        (K::SceneInSeveralSplits, 1),            // scene_a
        (K::SceneNotInSplit, 2),                 // scene_b, scene_c
        (K::UnknownObjectId, 1),                 // id 9
        (K::ObjectWithoutClass, 1),              // id 0
        (K::UnmappedObjectClass, 3),             // bin (unknown), sofa (missing), lamp
        (K::UnknownPredicate, 1),                // beside
        (K::PredicateIndexMismatch, 1),          // [2, 1, 1, "on"]
        (K::DuplicateTriplet, 1),                // (1, 2, on)
        (K::SelfRelationship, 1),                // (2, 2)
        (K::MissingInverse, 2),                  // (1, 3, near), (3, 2, above)
        (K::IdNotInInfoSemantic, 2),             // ids 9 and 0 (void)
        (K::ObjectsDisagreeWithInfoSemantic, 1), // id 3 cup vs mug
        (K::ReplicaClassNotInMapping, 1),        // sofa
        (K::MappingTargetNotVisualGenome, 1),    // lamp -> lampshade
        (K::ShortTrajectory, 1),                 // scene_a
        (K::NonUnitRotation, 1),                 // scene_a keyframe 0
    ];
    let expected = BTreeMap::from(expected);
    assert_eq!(counts, expected, "{text}");
    assert!(report.has_errors());

    // Places and messages.
    let duplicate = &find(&report, K::DuplicateTriplet, Some("scene_a"))[0];
    assert_eq!(
        duplicate.place.as_deref(),
        Some("$.scans[0].relationships[4]")
    );
    assert!(
        duplicate
            .message
            .contains("appears 2 times: relationships[0], [4]")
    );
    let inverses = find(&report, K::MissingInverse, Some("scene_a"));
    assert!(
        inverses[0].message.contains("no inverse (3, 1, \"near\")"),
        "{text}"
    );
    assert!(
        inverses[1].message.contains("no inverse (2, 3, \"under\")"),
        "{text}"
    );
    let unmapped: Vec<&str> = find(&report, K::UnmappedObjectClass, Some("scene_a"))
        .iter()
        .map(|finding| finding.place.as_deref().unwrap())
        .collect();
    assert_eq!(
        unmapped,
        [
            "$.scans[0].relationships[7]",
            "$.scans[0].relationships[8]",
            "$.scans[0].relationships[12]"
        ]
    );
    let mismatch = &find(&report, K::PredicateIndexMismatch, Some("scene_a"))[0];
    assert!(
        mismatch.message.contains("index 1 is \"near\""),
        "{}",
        mismatch.message
    );
    let unreadable = &find(&report, K::UnreadableFile, Some("scene_b"))[0];
    assert!(
        unreadable.message.contains("invalid JSON at line 1"),
        "{}",
        unreadable.message
    );
    let several = &find(&report, K::SceneInSeveralSplits, Some("scene_a"))[0];
    assert!(several.message.contains("val, test"), "{}", several.message);
    assert!(
        text.contains("scene_a: val+test; objects 7, relationships 13, keyframes 1"),
        "{text}"
    );
}

#[test]
fn missing_required_files_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "relationships.json", r#"{"scans": []}"#);
    let layout = DatasetLayout::detect(dir.path());
    assert_eq!(layout.annotations_dir(), dir.path());
    let report = validate(&layout);
    assert_eq!(
        report.counts.get(&FindingKind::MissingRequiredFile),
        Some(&2)
    );
    // trajectories.json and the three split files.
    assert_eq!(
        report.counts.get(&FindingKind::MissingOptionalFile),
        Some(&4)
    );
    assert!(report.has_errors());
}

fn published_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data")
}

#[test]
fn published_annotations() {
    let report = validate(&DatasetLayout::detect(published_dir()));
    // Found independently with a python3 script over the published JSON: 9 `near` without the
    // swapped pair (apartment_1 6, office_0 2, office_3 1) and 5 Replica classes used by
    // objects.json but absent from the mapping (anonymize_picture, anonymize_text, non-plane,
    // other-leaf, undefined); nothing else.
    let expected = BTreeMap::from([
        (FindingKind::MissingInverse, 9),
        (FindingKind::ReplicaClassNotInMapping, 5),
    ]);
    assert_eq!(report.counts, expected, "{}", format_report(&report, 0));
    assert_eq!(report.scenes.len(), 18);
    assert_eq!(report.num_relationships, 581);
    assert!(!report.has_errors());
    let per_scene: BTreeMap<&str, usize> = report
        .scenes
        .iter()
        .filter(|scene| scene.num_warnings > 0)
        .map(|scene| (scene.scene.as_str(), scene.num_warnings))
        .collect();
    assert_eq!(
        per_scene,
        BTreeMap::from([("apartment_1", 6), ("office_0", 2), ("office_3", 1)])
    );
}

#[test]
fn exit_codes() {
    let args = |dataset: PathBuf, deny_warnings: bool| ValidateConfig {
        json: true,
        deny_warnings,
        ..ValidateConfig::new(dataset)
    };
    let ok = std::process::ExitCode::SUCCESS;
    let failure = std::process::ExitCode::FAILURE;
    assert_eq!(run(&args(published_dir(), false)).unwrap(), ok);
    assert_eq!(run(&args(published_dir(), true)).unwrap(), failure);
    let dir = planted_dataset();
    assert_eq!(
        run(&args(dir.path().to_path_buf(), false)).unwrap(),
        failure
    );
    assert!(run(&args(dir.path().join("nope"), false)).is_err());
}

#[test]
fn help_lists_every_finding_kind_with_its_severity() {
    use clap::Args as _;
    // Every kind once in `ALL`: 15 errors and 10 warnings (the variants of `FindingKind`).
    let kinds: std::collections::BTreeSet<FindingKind> = FindingKind::ALL.into_iter().collect();
    assert_eq!(kinds.len(), 25);
    let errors = FindingKind::ALL
        .iter()
        .filter(|kind| kind.severity() == super::Severity::Error)
        .count();
    assert_eq!(errors, 15);
    let mut command = ValidateArgs::augment_args(clap::Command::new("validate"));
    let help = command.render_long_help().to_string();
    for kind in FindingKind::ALL {
        let severity = match kind.severity() {
            super::Severity::Error => "error",
            super::Severity::Warning => "warning",
        };
        let line = format!("{severity:<7} {}: {}", kind.name(), kind.description());
        assert!(help.contains(&line), "{line:?} missing from\n{help}");
    }
    assert!(help.contains("missing_inverse: near without its swapped pair"));
}
