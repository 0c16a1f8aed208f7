//! `objects`: `ReplicaSSG/objects.json` from `info_semantic.json` files, in the published order
//! and layout, merged into an existing file.

use std::path::{Path, PathBuf};

use replica_ssg::commands::objects::write_objects;
use serde_json::{Value, json};

fn published_objects() -> PathBuf {
    workspace_tests::published_data().join("objects.json")
}

/// An `info_semantic.json` with `id_to_label` of `len` entries and one object per `(id, name)`.
fn info_semantic(len: usize, objects_in: &[(u32, &str)]) -> Value {
    let objects: Vec<Value> = objects_in
        .iter()
        .map(|(id, name)| {
            json!({
                "id": id, "class_id": 13, "class_name": name,
                "oriented_bbox": {
                    "abb": {"center": [0.0, 0.0, 0.0], "sizes": [1.0, 1.0, 1.0]},
                    "orientation": {"rotation": [0.0, 0.0, 0.0, 1.0], "translation": [0.0, 0.0, 0.0]}
                }
            })
        })
        .collect();
    // Class 13 for the labelled ids, -1 ("no class") elsewhere, 0 for the void id 0.
    let mut id_to_label = vec![-1_i32; len];
    for (id, _) in objects_in {
        id_to_label[*id as usize] = 13;
    }
    if let Some(first) = id_to_label.first_mut() {
        *first = 0;
    }
    json!({"classes": [{"id": 13, "name": "book"}], "objects": objects, "id_to_label": id_to_label})
}

fn write_info(root: &Path, scene: &str, value: &Value) {
    let dir = root.join("data").join(scene).join("habitat");
    std::fs::create_dir_all(&dir).expect("mkdir");
    std::fs::write(
        dir.join("info_semantic.json"),
        serde_json::to_vec(value).expect("json"),
    )
    .expect("write");
}

#[test]
fn regenerates_the_published_objects_json_byte_for_byte() {
    // Build, for every published scan, an info_semantic.json holding exactly its labelled ids
    // (ids labelled "unknown" get no object), in reverse scene order so that the sort matters.
    let published = std::fs::read_to_string(published_objects()).expect("published objects.json");
    let value: Value = serde_json::from_str(&published).expect("json");
    let temp = tempfile::tempdir().expect("temp dir");
    let scans = value["scans"].as_array().expect("scans");
    for scan in scans.iter().rev() {
        let objects = scan["objects"].as_array().expect("objects");
        let labelled: Vec<(u32, &str)> = objects
            .iter()
            .filter(|object| object["label"] != "unknown")
            .map(|object| {
                let id = object["id"]
                    .as_str()
                    .expect("id")
                    .parse()
                    .expect("integer id");
                (id, object["label"].as_str().expect("label"))
            })
            .collect();
        write_info(
            temp.path(),
            scan["scan"].as_str().expect("scan"),
            &info_semantic(objects.len(), &labelled),
        );
    }
    let summary = write_objects(temp.path(), &[]).expect("objects");
    assert_eq!(summary.generated.len(), 18);
    // 3065 ids over the 18 scenes (counted with python3 over replica_ssg/data/objects.json).
    assert_eq!(
        summary.generated.iter().map(|(_, ids)| ids).sum::<usize>(),
        3065
    );
    let ours =
        std::fs::read_to_string(temp.path().join("ReplicaSSG/objects.json")).expect("written");
    assert!(
        ours == published,
        "objects.json differs from the published file"
    );
}

#[test]
fn ids_without_object_are_unknown_and_existing_scenes_are_kept() {
    let temp = tempfile::tempdir().expect("temp dir");
    write_info(
        temp.path(),
        "b_scene",
        &info_semantic(4, &[(1, "chair"), (3, "book")]),
    );
    let annotations = temp.path().join("ReplicaSSG");
    std::fs::create_dir_all(&annotations).expect("mkdir");
    // An existing file with a scene that is not regenerated and a stale entry for b_scene.
    std::fs::write(
        annotations.join("objects.json"),
        r#"{"scans": [{"scan": "c_scene", "objects": [{"label": "sofa", "id": "0"}]},
                      {"scan": "b_scene", "objects": [{"label": "stale", "id": "0"}]}]}"#,
    )
    .expect("write");
    let summary = write_objects(temp.path(), &[]).expect("objects");
    assert_eq!(summary.kept, ["c_scene"]);
    let text = std::fs::read_to_string(annotations.join("objects.json")).expect("written");
    // Expected text: python3 json.dumps(..., indent=4) of the structure below.
    let expected = "{\n    \"scans\": [\n        {\n            \"scan\": \"b_scene\",\n            \"objects\": [\n                {\n                    \"label\": \"unknown\",\n                    \"id\": \"0\"\n                },\n                {\n                    \"label\": \"chair\",\n                    \"id\": \"1\"\n                },\n                {\n                    \"label\": \"unknown\",\n                    \"id\": \"2\"\n                },\n                {\n                    \"label\": \"book\",\n                    \"id\": \"3\"\n                }\n            ]\n        },\n        {\n            \"scan\": \"c_scene\",\n            \"objects\": [\n                {\n                    \"label\": \"sofa\",\n                    \"id\": \"0\"\n                }\n            ]\n        }\n    ]\n}";
    assert_eq!(text, expected);
}

#[test]
fn malformed_info_semantic_names_the_file() {
    let temp = tempfile::tempdir().expect("temp dir");
    let dir = temp.path().join("data/broken/habitat");
    std::fs::create_dir_all(&dir).expect("mkdir");
    std::fs::write(
        dir.join("info_semantic.json"),
        r#"{"classes": [], "objects": [], "id_to_label": "x"}"#,
    )
    .expect("write");
    let message = format!(
        "{:#}",
        write_objects(temp.path(), &[]).expect_err("malformed")
    );
    assert!(
        message.contains("info_semantic.json") && message.contains("id_to_label"),
        "{message}"
    );
    assert!(!temp.path().join("ReplicaSSG/objects.json").exists());
}

#[test]
fn no_scene_is_an_error() {
    let temp = tempfile::tempdir().expect("temp dir");
    std::fs::create_dir_all(temp.path().join("data")).expect("mkdir");
    assert!(write_objects(temp.path(), &[]).is_err());
}
