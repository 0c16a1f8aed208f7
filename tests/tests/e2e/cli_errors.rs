//! Bad input through the command line: every error names the file and the place.

use std::path::Path;

use workspace_tests::{error_text, fixture_dataset, run_cli};

fn dataset_arg(root: &Path) -> String {
    root.display().to_string()
}

#[test]
fn export_2dsg_names_the_malformed_box_file_and_line() {
    let dataset = fixture_dataset().expect("fixture copy");
    let path = dataset
        .path()
        .join("data/synth_office/sequence/frame-000042.bb.txt");
    let mut text = std::fs::read_to_string(&path).expect("read");
    let line = text.lines().count() + 1;
    text.push_str("17 4 5 x 9\n");
    std::fs::write(&path, text).expect("write");
    let message = error_text(run_cli([
        "export-2dsg",
        "--dataset",
        &dataset_arg(dataset.path()),
    ]));
    assert!(message.contains("frame-000042.bb.txt"), "{message}");
    assert!(message.contains(&format!("line {line}")), "{message}");
    assert!(
        !dataset.path().join("2DSG").exists(),
        "nothing may be written when an input is malformed"
    );
}

#[test]
fn export_2dsg_names_an_inverted_box() {
    let dataset = fixture_dataset().expect("fixture copy");
    let path = dataset
        .path()
        .join("data/synth_room/sequence/frame-000000.bb.txt");
    std::fs::write(&path, "1 0 87 181 143\n9 56 77 50 138\n").expect("write");
    let message = error_text(run_cli([
        "export-2dsg",
        "--dataset",
        &dataset_arg(dataset.path()),
    ]));
    assert!(
        message.contains("frame-000000.bb.txt") && message.contains("line 2"),
        "{message}"
    );
}

#[test]
fn export_2dsg_names_the_broken_objects_json() {
    let dataset = fixture_dataset().expect("fixture copy");
    let path = dataset.path().join("ReplicaSSG/objects.json");
    std::fs::write(
        &path,
        r#"{"scans": [{"scan": "synth_room", "objects": [{"label": "chair", "id": 7}]}]}"#,
    )
    .expect("write");
    let message = error_text(run_cli([
        "export-2dsg",
        "--dataset",
        &dataset_arg(dataset.path()),
    ]));
    assert!(message.contains("objects.json"), "{message}");
    assert!(message.contains("$.scans[0].objects[0].id"), "{message}");
}

#[test]
fn export_2dsg_without_annotations_names_the_missing_file() {
    let temp = tempfile::tempdir().expect("temp dir");
    let message = error_text(run_cli([
        "export-2dsg",
        "--dataset",
        &dataset_arg(temp.path()),
    ]));
    assert!(
        message.contains("replica_to_visual_genome.json"),
        "{message}"
    );
}

#[test]
fn export_2dsg_rejects_a_non_numeric_minimum_area() {
    let dataset = fixture_dataset().expect("fixture copy");
    let message = error_text(run_cli([
        "export-2dsg",
        "--dataset",
        &dataset_arg(dataset.path()),
        "--min-box-area",
        "big",
    ]));
    assert!(message.contains("--min-box-area"), "{message}");
}

#[test]
fn objects_names_the_malformed_info_semantic() {
    let temp = tempfile::tempdir().expect("temp dir");
    let habitat = temp.path().join("data/room_x/habitat");
    std::fs::create_dir_all(&habitat).expect("mkdir");
    std::fs::write(
        habitat.join("info_semantic.json"),
        "{\"classes\": [],\n \"objects\": [], \"id_to_label\": [0, 1,]}",
    )
    .expect("write");
    let message = error_text(run_cli(["objects", "--dataset", &dataset_arg(temp.path())]));
    assert!(message.contains("info_semantic.json"), "{message}");
    assert!(message.contains("line 2"), "{message}");
}

#[test]
fn objects_of_an_unknown_scene_names_the_missing_file() {
    let temp = tempfile::tempdir().expect("temp dir");
    let message = error_text(run_cli([
        "objects",
        "--dataset",
        &dataset_arg(temp.path()),
        "--scene",
        "nowhere",
    ]));
    assert!(
        message.contains("nowhere") && message.contains("info_semantic.json"),
        "{message}"
    );
}

#[test]
fn instance_cloud_names_the_truncated_mesh() {
    let temp = tempfile::tempdir().expect("temp dir");
    let habitat = temp.path().join("data/room_x/habitat");
    std::fs::create_dir_all(&habitat).expect("mkdir");
    // A valid header announcing one vertex and one face, and only 10 bytes of data.
    let mut bytes = b"ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n\
property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n\
property ushort object_id\nend_header\n"
        .to_vec();
    bytes.extend_from_slice(&[0; 10]);
    std::fs::write(habitat.join("mesh_semantic.ply"), bytes).expect("write");
    let message = error_text(run_cli([
        "instance-cloud",
        "--dataset",
        &dataset_arg(temp.path()),
        "--scene",
        "room_x",
    ]));
    assert!(message.contains("mesh_semantic.ply"), "{message}");
    assert!(
        !temp
            .path()
            .join("data/room_x/labels.instances.annotated.v2.ply")
            .exists()
    );
}

#[test]
fn instance_cloud_requires_a_scene() {
    let message = error_text(run_cli(["instance-cloud", "--dataset", "out"]));
    assert!(message.contains("--scene"), "{message}");
}
