//! Round trips of every published ReplicaSSG annotation file in `replica_ssg/data/`.

use std::collections::BTreeMap;
use std::path::PathBuf;

use schema::mapping::ClassLookup;
use schema::{ClassMapping, ObjectsFile, RelationshipsFile, SceneList, Trajectories};

fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../replica_ssg/data")
}

fn published(name: &str) -> (PathBuf, String) {
    let path = data_dir().join(name);
    let text = std::fs::read_to_string(&path).expect("published file is readable");
    (path, text)
}

#[test]
fn objects_json_round_trips_byte_identical() {
    let (path, text) = published("objects.json");
    let objects = ObjectsFile::read(&path).unwrap();
    assert_eq!(objects.scans.len(), 18);
    assert_eq!(objects.to_json_string(), text);
    // Written through the atomic writer too.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("objects.json");
    objects.write(&out).unwrap();
    assert_eq!(std::fs::read_to_string(&out).unwrap(), text);
}

#[test]
fn relationships_json_round_trips_byte_identical() {
    let (path, text) = published("relationships.json");
    let (mapping_path, _) = published("replica_to_visual_genome.json");
    let mapping = ClassMapping::read(&mapping_path).unwrap();
    let relationships = RelationshipsFile::read_checked(&path, &mapping).unwrap();
    assert_eq!(relationships.to_json_string(), text);
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("relationships.json");
    relationships.write(&out).unwrap();
    assert_eq!(std::fs::read_to_string(&out).unwrap(), text);

    // Counts published in docs/replicassg-formats.md.
    assert_eq!(relationships.scans.len(), 18);
    assert_eq!(relationships.num_relationships(), 581);
    let mut counts = BTreeMap::new();
    for scan in &relationships.scans {
        for relationship in &scan.relationships {
            *counts.entry(relationship.predicate.as_str()).or_insert(0) += 1;
        }
    }
    let expected = BTreeMap::from([
        ("near", 309),
        ("on", 156),
        ("with", 54),
        ("under", 25),
        ("above", 24),
        ("in", 8),
        ("attached to", 3),
        ("against", 1),
        ("has", 1),
    ]);
    assert_eq!(counts, expected);
}

#[test]
fn mapping_round_trips_byte_identical() {
    let (path, text) = published("replica_to_visual_genome.json");
    let mapping = ClassMapping::read(&path).unwrap();
    assert_eq!(mapping.to_json_string(), text);
    assert_eq!(mapping.replica_to_vg().len(), 101);
    assert_eq!(mapping.vg_classes().len(), 150);
    assert_eq!(mapping.vg_predicates().len(), 50);
    // First entries of the file, in file order.
    assert_eq!(
        mapping.replica_to_vg()[0],
        ("backpack".into(), "bag".into())
    );
    assert_eq!(mapping.replica_to_vg()[15].0, "bowl");
    assert!(matches!(mapping.lookup("bathtub"), ClassLookup::Unknown));
    assert_eq!(
        mapping.vg_class_of("beam").map(|(_, name)| name),
        Some("pole")
    );
    // "near" is VisualGenome_rel[28] and "on" [30]: positions in the published list.
    assert_eq!(mapping.predicate_index("near").map(|i| i.0), Some(28));
    assert_eq!(mapping.predicate_index("on").map(|i| i.0), Some(30));
}

#[test]
fn trajectories_round_trip_byte_identical() {
    let (path, text) = published("trajectories.json");
    let trajectories = Trajectories::read(&path).unwrap();
    assert_eq!(trajectories.to_json_string(), text);
    let counts: BTreeMap<&str, usize> = trajectories
        .scenes
        .iter()
        .map(|scene| (scene.scene.as_str(), scene.keyframes.len()))
        .collect();
    // Keyframe counts from docs/replica-format.md section 6.1.
    let expected = BTreeMap::from([
        ("apartment_0", 99),
        ("apartment_1", 23),
        ("apartment_2", 33),
        ("frl_apartment_0", 43),
        ("frl_apartment_1", 44),
        ("frl_apartment_2", 51),
        ("frl_apartment_3", 44),
        ("frl_apartment_4", 47),
        ("frl_apartment_5", 43),
        ("hotel_0", 38),
        ("office_0", 11),
        ("office_1", 13),
        ("office_2", 18),
        ("office_3", 19),
        ("office_4", 17),
        ("room_0", 20),
        ("room_1", 17),
        ("room_2", 16),
    ]);
    assert_eq!(counts, expected);
    // File order is kept: the published file starts with apartment_1.
    assert_eq!(trajectories.scenes[0].scene, "apartment_1");
    let first = trajectories.scenes[0].keyframes[0];
    assert_eq!(first.translation.x, 0.917985737323761);
    assert_eq!(first.rotation.w, 0.8064311146736145);
    assert_eq!(first.rotation.x, -0.0352095402777195);
}

#[test]
fn split_files_round_trip_byte_identical() {
    let mut total = 0;
    for (name, count) in [
        ("train_scans.txt", 0),
        ("validation_scans.txt", 7),
        ("test_scans.txt", 11),
    ] {
        let (path, text) = published(name);
        let list = SceneList::read(&path).unwrap();
        assert_eq!(list.scenes.len(), count, "{name}");
        assert_eq!(list.to_text(), text, "{name}");
        total += count;
    }
    assert_eq!(total, 18);
    let (path, _) = published("validation_scans.txt");
    let validation = SceneList::read(&path).unwrap();
    for scene in [
        "apartment_0",
        "office_0",
        "office_2",
        "room_0",
        "frl_apartment_0",
        "frl_apartment_1",
        "frl_apartment_2",
    ] {
        assert!(validation.contains(scene), "{scene}");
    }
    assert!(!validation.trailing_newline);
}
