//! `export-2dsg` on the golden fixture dataset (byte-identical to the published `boxes2coco.py`
//! output), its options, its errors, and one run of the real `replica-ssg` binary.

use std::path::PathBuf;
use std::process::Command;

use replica_ssg::commands::export_2dsg::{Export2dsgOptions, export_2dsg};
use schema::splits::Split;

fn fixture_root() -> PathBuf {
    workspace_tests::fross_fixture()
}

/// Copies what export-2dsg reads (annotations, `_info.txt`, `bb.txt`) of the fixture dataset
/// into a fresh temporary dataset root.
fn copy_fixture_dataset() -> tempfile::TempDir {
    let source = fixture_root();
    let temp = tempfile::tempdir().expect("temp dir");
    let annotations = temp.path().join("ReplicaSSG");
    std::fs::create_dir_all(&annotations).expect("mkdir");
    for entry in std::fs::read_dir(source.join("ReplicaSSG")).expect("fixture annotations") {
        let entry = entry.expect("entry");
        std::fs::copy(entry.path(), annotations.join(entry.file_name())).expect("copy");
    }
    for scene in ["synth_room", "synth_office"] {
        let from = source.join("data").join(scene).join("sequence");
        let to = temp.path().join("data").join(scene).join("sequence");
        std::fs::create_dir_all(&to).expect("mkdir");
        for entry in std::fs::read_dir(&from).expect("fixture sequence") {
            let entry = entry.expect("entry");
            let name = entry.file_name();
            let name = name.to_str().expect("utf-8 name");
            if name == "_info.txt" || name.ends_with(".bb.txt") {
                std::fs::copy(entry.path(), to.join(name)).expect("copy");
            }
        }
    }
    temp
}

#[test]
fn fixture_export_is_byte_identical_to_published() {
    let dataset = copy_fixture_dataset();
    let summary = export_2dsg(dataset.path(), &Export2dsgOptions::default()).expect("export");
    for name in ["train.json", "val.json", "test.json", "rel.json"] {
        let ours = std::fs::read(dataset.path().join("2DSG").join(name)).expect("written");
        let published = std::fs::read(fixture_root().join("2DSG").join(name)).expect("fixture");
        assert!(
            ours == published,
            "2DSG/{name} differs from the published file"
        );
    }
    // The schema readers accept the files, and their writers give the same bytes back.
    let coco_path = dataset.path().join("2DSG/test.json");
    let coco = schema::coco::CocoFile::read(&coco_path).expect("schema reads test.json");
    assert!(coco.to_json_string().as_bytes() == std::fs::read(&coco_path).expect("read"));
    let rel_path = dataset.path().join("2DSG/rel.json");
    let rel = schema::coco::RelFile::read(&rel_path).expect("schema reads rel.json");
    assert!(rel.to_json_string().as_bytes() == std::fs::read(&rel_path).expect("read"));
    // Counts from tests/fixtures/README.md: 1346 boxes, 1639 per-image relationships; 2 x 80 frames.
    let test = summary.split(Split::Test);
    assert_eq!(test.images, 160);
    assert_eq!(test.annotations, 1346);
    assert_eq!(test.relationships, 1639);
    // Image ids follow sorted scene order, not the order of test_scans.txt.
    assert_eq!(test.scenes, ["synth_office", "synth_room"]);
    assert_eq!(summary.split(Split::Validation).images, 0);
    assert_eq!(summary.boxes_of_unlisted_ids, 0);
}

#[test]
fn min_box_area_drops_small_boxes_and_their_relationships() {
    let dataset = copy_fixture_dataset();
    // A huge minimum area drops every box, so no relationship can have both ends annotated.
    let options = Export2dsgOptions {
        min_box_area: 1.0e9,
    };
    let summary = export_2dsg(dataset.path(), &options).expect("export");
    let test = summary.split(Split::Test);
    assert_eq!(
        (test.images, test.annotations, test.relationships),
        (160, 0, 0)
    );
    let rel: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dataset.path().join("2DSG/rel.json")).expect("rel"))
            .expect("json");
    // Every image still has its (empty) entry.
    assert_eq!(rel["test"].as_object().expect("test map").len(), 160);
    assert_eq!(rel["test"]["159"], serde_json::json!([]));

    // Area 0 keeps the degenerate boxes the default drops: the fixture's boxes with w*h == 0
    // (counted by a python3 one-liner over the fixture's mapped bb.txt lines).
    let summary =
        export_2dsg(dataset.path(), &Export2dsgOptions { min_box_area: 0.0 }).expect("export");
    assert_eq!(
        summary.split(Split::Test).annotations,
        1346 + DEGENERATE_MAPPED_BOXES
    );
}

/// Boxes of mapped objects with `(x2 - x1) * (y2 - y1) == 0` in the fixture's bb.txt files.
const DEGENERATE_MAPPED_BOXES: usize = 1;

#[test]
fn malformed_box_line_names_file_and_line() {
    let dataset = copy_fixture_dataset();
    let path = dataset
        .path()
        .join("data/synth_room/sequence/frame-000003.bb.txt");
    let mut text = std::fs::read_to_string(&path).expect("read");
    text.push_str("12 3 4 five 6\n");
    let line = text.lines().count();
    std::fs::write(&path, text).expect("write");
    let error =
        export_2dsg(dataset.path(), &Export2dsgOptions::default()).expect_err("malformed line");
    let message = error.to_string();
    assert!(message.contains("frame-000003.bb.txt"), "{message}");
    assert!(message.contains(&format!("line {line}")), "{message}");
    assert!(
        !dataset.path().join("2DSG/test.json").exists(),
        "nothing written on error"
    );
}

#[test]
fn scene_of_a_split_without_objects_is_an_error() {
    let dataset = copy_fixture_dataset();
    let objects = dataset.path().join("ReplicaSSG/objects.json");
    let mut value: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&objects).expect("read")).expect("json");
    value["scans"]
        .as_array_mut()
        .expect("scans")
        .retain(|scan| scan["scan"] != "synth_office");
    std::fs::write(&objects, serde_json::to_vec(&value).expect("json")).expect("write");
    let message = export_2dsg(dataset.path(), &Export2dsgOptions::default())
        .expect_err("no objects")
        .to_string();
    assert!(
        message.contains("objects.json") && message.contains("synth_office"),
        "{message}"
    );
}

#[test]
fn binary_reports_malformed_box_file_and_exits_nonzero() {
    let dataset = copy_fixture_dataset();
    let path = dataset
        .path()
        .join("data/synth_office/sequence/frame-000010.bb.txt");
    std::fs::write(&path, "1 0 0 10 10\n2 0 0 10\n").expect("write");
    let output = Command::new(crate::REPLICA_SSG)
        .arg("export-2dsg")
        .arg("--dataset")
        .arg(dataset.path())
        .output()
        .expect("run replica-ssg");
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("frame-000010.bb.txt") && stderr.contains("line 2"),
        "{stderr}"
    );
}

#[test]
fn binary_exports_fixture() {
    let dataset = copy_fixture_dataset();
    let output = Command::new(crate::REPLICA_SSG)
        .args(["export-2dsg", "--min-box-area", "1", "--dataset"])
        .arg(dataset.path())
        .output()
        .expect("run replica-ssg");
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        stdout.contains("160 images, 1346 boxes, 1639 relationships"),
        "{stdout}"
    );
    let ours = std::fs::read(dataset.path().join("2DSG/rel.json")).expect("written");
    assert!(ours == std::fs::read(fixture_root().join("2DSG/rel.json")).expect("fixture"));
}

/// Writes a small hand-made dataset (the fixture's mapping and `_info.txt`) and returns its root.
fn hand_made_dataset() -> tempfile::TempDir {
    let temp = tempfile::tempdir().expect("temp dir");
    let root = temp.path();
    let annotations = root.join("ReplicaSSG");
    std::fs::create_dir_all(&annotations).expect("mkdir");
    std::fs::copy(
        fixture_root().join("ReplicaSSG/replica_to_visual_genome.json"),
        annotations.join("replica_to_visual_genome.json"),
    )
    .expect("mapping");
    std::fs::write(
        annotations.join("objects.json"),
        r#"{"scans": [
            {"scan": "a_scene", "objects": [{"label": "unknown", "id": "0"},
                {"label": "chair", "id": "1"}, {"label": "cup", "id": "2"},
                {"label": "wall", "id": "3"}, {"label": "table", "id": "4"}]},
            {"scan": "b_scene", "objects": [{"label": "unknown", "id": "0"},
                {"label": "book", "id": "1"}]},
            {"scan": "c_scene", "objects": [{"label": "book", "id": "1"}]}]}"#,
    )
    .expect("objects");
    std::fs::write(
        annotations.join("relationships.json"),
        r#"{"scans": [{"scan": "a_scene", "relationships": [
            [2, 4, 30, "on"], [1, 4, 28, "near"], [2, 1, 0, "bogus"], [3, 4, 30, "on"]]}]}"#,
    )
    .expect("relationships");
    std::fs::write(annotations.join("validation_scans.txt"), "b_scene").expect("split");
    std::fs::write(
        annotations.join("test_scans.txt"),
        "a_scene\nmissing_scene\n",
    )
    .expect("split");
    let info = fixture_root().join("data/synth_room/sequence/_info.txt");
    let frames: [(&str, &str, &str); 5] = [
        // id 0 is void, id 2 has w = 0 (area 0), ids 1 and 4 have area 16.
        (
            "a_scene",
            "000000",
            "0 0 0 9 9\n1 1 1 5 5\n2 2 2 2 8\n4 3 3 7 7\n",
        ),
        // Frames in frame order, not necessarily contiguous: cup (area 9) and table.
        ("a_scene", "000002", "2 1 1 4 4\n4 0 0 9 9\n"),
        // Id 7 is not in objects.json: left out and counted.
        ("a_scene", "000010", "7 0 0 3 3\n"),
        ("b_scene", "000000", "1 0 0 2 3\n"),
        ("c_scene", "000000", "1 0 0 5 5\n"),
    ];
    for (scene, frame, text) in frames {
        let sequence = root.join("data").join(scene).join("sequence");
        std::fs::create_dir_all(&sequence).expect("mkdir");
        std::fs::copy(&info, sequence.join("_info.txt")).expect("info");
        std::fs::write(sequence.join(format!("frame-{frame}.bb.txt")), text).expect("bb");
    }
    temp
}

#[test]
fn hand_made_dataset_follows_the_published_rules() {
    let dataset = hand_made_dataset();
    let summary = export_2dsg(dataset.path(), &Export2dsgOptions::default()).expect("export");
    assert_eq!(summary.missing_scenes, ["missing_scene"]);
    assert_eq!(summary.unlisted_folders, ["c_scene"]);
    assert_eq!(summary.boxes_of_unlisted_ids, 1);
    assert_eq!(summary.relationships_of_unknown_predicates, 1, "\"bogus\"");
    let read = |name: &str| -> serde_json::Value {
        serde_json::from_slice(
            &std::fs::read(dataset.path().join("2DSG").join(name)).expect("read"),
        )
        .expect("json")
    };
    // Category ids: 1 + the position in the fixture mapping's VisualGenome_list of chair (28),
    // cup (34), table (126), book (15); predicate indices: near 28, on 30 (python3 list.index).
    let test = read("test.json");
    assert_eq!(
        test["images"],
        serde_json::json!([
            {"id": 0, "file_name": "a_scene-000000.jpg", "width": 192, "height": 144},
            {"id": 1, "file_name": "a_scene-000002.jpg", "width": 192, "height": 144},
            {"id": 2, "file_name": "a_scene-000010.jpg", "width": 192, "height": 144}
        ])
    );
    assert_eq!(
        test["annotations"],
        serde_json::json!([
            {"id": 0, "category_id": 28, "iscrowd": 0, "image_id": 0, "area": 16, "bbox": [1, 1, 4, 4]},
            {"id": 1, "category_id": 126, "iscrowd": 0, "image_id": 0, "area": 16, "bbox": [3, 3, 4, 4]},
            {"id": 2, "category_id": 34, "iscrowd": 0, "image_id": 1, "area": 9, "bbox": [1, 1, 3, 3]},
            {"id": 3, "category_id": 126, "iscrowd": 0, "image_id": 1, "area": 81, "bbox": [0, 0, 9, 9]}
        ])
    );
    // b_scene sorts after a_scene: its image and annotation ids continue the numbering.
    let val = read("val.json");
    assert_eq!(
        val["images"],
        serde_json::json!([{"id": 3, "file_name": "b_scene-000000.jpg", "width": 192, "height": 144}])
    );
    assert_eq!(
        val["annotations"],
        serde_json::json!([
            {"id": 4, "category_id": 15, "iscrowd": 0, "image_id": 3, "area": 6, "bbox": [0, 0, 2, 3]}
        ])
    );
    let rel = read("rel.json");
    assert_eq!(rel["train"], serde_json::json!({}));
    assert_eq!(rel["val"], serde_json::json!({"3": []}));
    // Frame 0: near(chair, table) only (the cup's box is dropped); frame 2: on(cup, table);
    // "bogus" is no Visual Genome predicate and the wall (3) is never annotated.
    assert_eq!(
        rel["test"],
        serde_json::json!({"0": [[0, 1, 28]], "1": [[0, 1, 30]], "2": []})
    );
    assert_eq!(
        rel["rel_categories"].as_array().expect("predicates").len(),
        50
    );
}
