//! Malformed inputs: every error names the file, the place and what was expected.

use std::path::{Path, PathBuf};

use schema::coco::RelFile;
use schema::instance_cloud::InstanceCloud;
use schema::sequence::{self, DepthImage, SequenceInfo};
use schema::{ClassMapping, ObjectsFile, RelationshipsFile, SceneList, Trajectories};

fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../replica_ssg/data")
}

/// Writes `bytes` as `name` in a fresh temp dir and returns the dir guard and the path.
fn file(name: &str, bytes: &[u8]) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join(name);
    std::fs::write(&path, bytes).expect("write test input");
    (dir, path)
}

/// Asserts that `message` names `path` and contains every one of `parts`.
fn assert_names(message: &str, path: &Path, parts: &[&str]) {
    let shown = format!("{path:?}");
    assert!(
        message.contains(&shown),
        "{message:?} does not name {shown}"
    );
    for part in parts {
        assert!(message.contains(part), "{message:?} lacks {part:?}");
    }
}

const INFO: &str = "m_colorWidth = 960\nm_colorHeight = 540\nm_depthWidth = 960\n\
    m_depthHeight = 540\nm_depthShift = 1000\n\
    m_calibrationColorIntrinsic = 480.0 0 480.0 0 0 480.0 270.0 0 0 0 1 0 0 0 0 1\n\
    m_calibrationColorExtrinsic = 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n\
    m_calibrationDepthIntrinsic = 480.0 0 480.0 0 0 480.0 270.0 0 0 0 1 0 0 0 0 1\n\
    m_calibrationDepthExtrinsic = 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\nm_frames.size = 3599\n";

#[test]
fn truncated_json() {
    let published = std::fs::read(data_dir().join("relationships.json")).unwrap();
    // Cut after the first 9 lines: `{`, `"scans": [`, `{`, scan, `"relationships": [`, `[`,
    // `5,`, `33,`, `21,` -> the parser hits the end of the file on line 9.
    let cut: usize = published
        .split(|&b| b == b'\n')
        .take(9)
        .map(|line| line.len() + 1)
        .sum();
    let (_dir, path) = file("relationships.json", &published[..cut - 1]);
    let message = RelationshipsFile::read(&path).unwrap_err().to_string();
    assert_names(&message, &path, &["invalid JSON", "line 9 column", "EOF"]);
}

#[test]
fn wrong_type_at_json_path() {
    let text = r#"{"scans": [{"scan": "room_0", "objects": [{"label": "unknown", "id": "0"},
        {"label": "chair", "id": 1}]}]}"#;
    let (_dir, path) = file("objects.json", text.as_bytes());
    let message = ObjectsFile::read(&path).unwrap_err().to_string();
    assert_names(
        &message,
        &path,
        &[
            "$.scans[0].objects[1].id (line 2 column 34)",
            "expected a decimal instance id string",
            "found number 1",
        ],
    );
}

#[test]
fn short_rotation_in_trajectories() {
    let text = r#"{"room_0": [{"translation": [0, 0, 0], "rotation": [1, 0, 0, 0]},
        {"translation": [0, 0, 0], "rotation": [1, 0, 0]}]}"#;
    let (_dir, path) = file("trajectories.json", text.as_bytes());
    let message = Trajectories::read(&path).unwrap_err().to_string();
    assert_names(
        &message,
        &path,
        &[
            r#"$["room_0"][1].rotation (line 2 column 48)"#,
            "an array of 4 elements",
            "found an array of 3",
        ],
    );
}

#[test]
fn missing_member_in_mapping() {
    let text = r#"{"Replica2VisualGenome": {"chair": "chair"}, "VisualGenome_list": ["chair"]}"#;
    let (_dir, path) = file("replica_to_visual_genome.json", text.as_bytes());
    let message = ClassMapping::read(&path).unwrap_err().to_string();
    assert_names(
        &message,
        &path,
        &["$.VisualGenome_rel", "a member \"VisualGenome_rel\""],
    );
}

#[test]
fn unknown_predicate_in_relationships() {
    let mapping = ClassMapping::read(&data_dir().join("replica_to_visual_genome.json")).unwrap();
    let text = r#"{"scans": [{"scan": "room_0", "relationships": [[1, 2, 28, "near"],
        [2, 3, 28, "beside"]]}]}"#;
    let (_dir, path) = file("relationships.json", text.as_bytes());
    let message = RelationshipsFile::read_checked(&path, &mapping)
        .unwrap_err()
        .to_string();
    assert_names(
        &message,
        &path,
        &[
            "$.scans[0].relationships[1] (line 2 column 9)",
            "unknown predicate \"beside\"",
            "VisualGenome_rel",
        ],
    );
}

#[test]
fn predicate_index_disagreeing_with_name() {
    let mapping = ClassMapping::read(&data_dir().join("replica_to_visual_genome.json")).unwrap();
    // "on" is VisualGenome_rel[30], not 28.
    let text = r#"{"scans": [{"scan": "room_0", "relationships": [[1, 2, 28, "on"]]}]}"#;
    let (_dir, path) = file("relationships.json", text.as_bytes());
    let message = RelationshipsFile::read_checked(&path, &mapping)
        .unwrap_err()
        .to_string();
    assert_names(
        &message,
        &path,
        &["$.scans[0].relationships[0]", "index 28", "expected 30"],
    );
}

#[test]
fn negative_instance_id_in_relationships() {
    let text = r#"{"scans": [{"scan": "room_0", "relationships": [[-1, 2, 28, "near"]]}]}"#;
    let (_dir, path) = file("relationships.json", text.as_bytes());
    let message = RelationshipsFile::read(&path).unwrap_err().to_string();
    assert_names(
        &message,
        &path,
        &["$.scans[0].relationships[0][0]", "non-negative", "-1"],
    );
}

#[test]
fn pose_with_three_numbers_on_a_line() {
    let text = "1 0 0 0\n0 1 0\n0 0 1 0\n0 0 0 1\n";
    let (_dir, path) = file("frame-000000.pose.txt", text.as_bytes());
    let message = sequence::read_pose_txt(&path).unwrap_err().to_string();
    assert_names(
        &message,
        &path,
        &["line 2", "expected 4 numbers", "\"0 1 0\""],
    );
}

#[test]
fn pose_with_a_bad_last_row_or_too_few_lines() {
    let (_dir, path) = file(
        "frame-000001.pose.txt",
        b"1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 1 1\n",
    );
    let message = sequence::read_pose_txt(&path).unwrap_err().to_string();
    assert_names(&message, &path, &["line 4", "0 0 0 1"]);
    let (_dir, path) = file("frame-000002.pose.txt", b"1 0 0 0\n0 1 0 0\n");
    let message = sequence::read_pose_txt(&path).unwrap_err().to_string();
    assert_names(
        &message,
        &path,
        &["line 3", "4 lines of 4 numbers", "end of file"],
    );
}

#[test]
fn bad_info_txt_lines() {
    let no_equals = INFO.replace("m_depthWidth = 960", "m_depthWidth 960");
    let (_dir, path) = file("_info.txt", no_equals.as_bytes());
    let message = SequenceInfo::read(&path).unwrap_err().to_string();
    assert_names(
        &message,
        &path,
        &["line 3", "`key = value`", "m_depthWidth 960"],
    );

    let bad_number = INFO.replace(
        "480.0 0 480.0 0 0 480.0 270.0 0 0 0 1 0 0 0 0 1\nm_calibrationColorExtrinsic",
        "480.0 0 480,0 0 0 480.0 270.0 0 0 0 1 0 0 0 0 1\nm_calibrationColorExtrinsic",
    );
    let (_dir, path) = file("_info.txt", bad_number.as_bytes());
    let message = SequenceInfo::read(&path).unwrap_err().to_string();
    assert_names(
        &message,
        &path,
        &[
            "line 6",
            "a finite number in m_calibrationColorIntrinsic",
            "480,0",
        ],
    );

    let missing = INFO.replace("m_frames.size = 3599\n", "");
    let (_dir, path) = file("_info.txt", missing.as_bytes());
    let message = SequenceInfo::read(&path).unwrap_err().to_string();
    assert_names(&message, &path, &["missing key m_frames.size"]);

    let frames = INFO.replace("= 3599", "= many");
    let (_dir, path) = file("_info.txt", frames.as_bytes());
    let message = SequenceInfo::read(&path).unwrap_err().to_string();
    assert_names(&message, &path, &["line 10", "m_frames.size", "many"]);
}

#[test]
fn bb_txt_with_a_non_number() {
    let (_dir, path) = file("frame-000000.bb.txt", b"0 0 0 959 539\n7 10 2O 30 40\n");
    let message = sequence::read_boxes(&path).unwrap_err().to_string();
    assert_names(
        &message,
        &path,
        &["line 2", "non-negative integer", "\"2O\""],
    );
    let (_dir, path) = file("frame-000001.bb.txt", b"7 10 20 30\n");
    let message = sequence::read_boxes(&path).unwrap_err().to_string();
    assert_names(&message, &path, &["line 1", "5 integers"]);
    let (_dir, path) = file("frame-000002.bb.txt", b"7 30 20 10 40\n");
    let message = sequence::read_boxes(&path).unwrap_err().to_string();
    assert_names(&message, &path, &["line 1", "x1 <= x2"]);
}

#[test]
fn pgm_with_wrong_maxval_or_short_data() {
    let mut eight_bit = b"P5\n2 2\n255\n".to_vec();
    eight_bit.extend_from_slice(&[0, 1, 2, 3]);
    let (_dir, path) = file("frame-000000.depth.pgm", &eight_bit);
    let message = DepthImage::read_pgm(&path).unwrap_err().to_string();
    // "255" starts at byte 7 (after "P5\n2 2\n").
    assert_names(&message, &path, &["at byte 7", "maxval 65535", "found 255"]);

    let mut short = b"P5\n2 2\n65535\n".to_vec();
    short.extend_from_slice(&[0, 1, 2, 3, 4, 5, 6]);
    let (_dir, path) = file("frame-000001.depth.pgm", &short);
    let message = DepthImage::read_pgm(&path).unwrap_err().to_string();
    // 13 header bytes + 7 sample bytes: the file ends at byte 20.
    assert_names(
        &message,
        &path,
        &["at byte 20", "8 bytes of samples", "found 7 bytes"],
    );

    let (_dir, path) = file("frame-000002.depth.pgm", b"P2\n2 2\n65535\n0 0 0 0\n");
    let message = DepthImage::read_pgm(&path).unwrap_err().to_string();
    assert_names(&message, &path, &["at byte 0", "P5", "\"P2\""]);
}

#[test]
fn split_file_with_a_blank_line() {
    let (_dir, path) = file("test_scans.txt", b"room_0\n\nroom_1");
    let message = SceneList::read(&path).unwrap_err().to_string();
    assert_names(&message, &path, &["line 2", "a scene name"]);
}

#[test]
fn instance_cloud_with_a_bad_value() {
    let text = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n\
                property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n\
                property ushort objectId\nend_header\n0 0 0 1 2 3 4\n0 0 0 1 2 300 4\n";
    let (_dir, path) = file("labels.instances.annotated.v2.ply", text.as_bytes());
    let message = InstanceCloud::read(&path).unwrap_err().to_string();
    assert_names(&message, &path, &["line 13", "0..255 for blue", "\"300\""]);
    let binary = text.replace("format ascii 1.0", "format binary_little_endian 1.0");
    let (_dir, path) = file("labels.instances.annotated.v2.ply", binary.as_bytes());
    let message = InstanceCloud::read(&path).unwrap_err().to_string();
    assert_names(&message, &path, &["line 2", "format ascii 1.0"]);
}

#[test]
fn rel_json_with_a_bad_image_key() {
    let text =
        r#"{"train": {}, "val": {}, "test": {"0": [[0, 1, 28]], "x": []}, "rel_categories": []}"#;
    let (_dir, path) = file("rel.json", text.as_bytes());
    let message = RelFile::read(&path).unwrap_err().to_string();
    assert_names(&message, &path, &[r#"$.test["x"]"#, "a decimal image id"]);
}

#[test]
fn missing_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("objects.json");
    let message = ObjectsFile::read(&path).unwrap_err().to_string();
    assert_names(&message, &path, &["cannot read"]);
}

#[test]
fn info_semantic_with_a_string_id_or_cut_short() {
    use schema::info_semantic::InfoSemantic;
    let text = r#"{"classes": [{"id": 13, "name": "book"}],
        "objects": [{"id": "2", "class_id": 13, "class_name": "book", "oriented_bbox": {
            "abb": {"center": [0, 0, 0], "sizes": [1, 1, 1]},
            "orientation": {"rotation": [0, 0, 0, 1], "translation": [0, 0, 0]}}}],
        "id_to_label": [0, -1, 13]}"#;
    let (_dir, path) = file("info_semantic.json", text.as_bytes());
    let message = InfoSemantic::read(&path).unwrap_err().to_string();
    assert_names(
        &message,
        &path,
        &["$.objects[0].id (line 2 column", "found string \"2\""],
    );
    // Cut inside id_to_label: the parser reaches the end of the text on line 5.
    let cut = &text[..text.len() - 6];
    let (_dir, path) = file("info_semantic.json", cut.as_bytes());
    let message = InfoSemantic::read(&path).unwrap_err().to_string();
    assert_names(&message, &path, &["invalid JSON", "line 5 column", "EOF"]);
}

#[test]
fn coco_annotation_without_bbox() {
    use schema::coco::CocoFile;
    let text = r#"{"images": [{"file_name": "room_0/frame-000000.color.jpg", "height": 540,
        "width": 960, "id": 0}], "annotations": [{"area": 4, "iscrowd": 0, "image_id": 0,
        "category_id": 1, "id": 0, "ignore": 0, "segmentation": []}],
        "categories": [{"supercategory": "chair", "id": 1, "name": "chair"}]}"#;
    let (_dir, path) = file("test.json", text.as_bytes());
    let message = CocoFile::read(&path).unwrap_err().to_string();
    assert_names(
        &message,
        &path,
        &[
            "$.annotations[0].bbox (line 2 column",
            "expected a member \"bbox\"",
        ],
    );
}
