//! Bad input to `fross` and `eval` through the command line: every error names the file and,
//! where the file has lines, the line; nothing is written.

use std::path::Path;

use workspace_tests::{edit_json, error_text, eval_test_split, exported_fixture, fross_test_split};

/// A copy of the fixture with its `2DSG/` exported; returns it and its root as an argument.
fn exported() -> (tempfile::TempDir, String) {
    exported_fixture().expect("fixture copy with 2DSG/")
}

fn fross_gt(root: &str, out: &Path) -> String {
    error_text(fross_test_split(root, &["--gt-2dsg"], out))
}

/// The first image of the test split of `rel.json`.
fn first_test_image(rel: &serde_json::Value) -> String {
    rel["test"]
        .as_object()
        .and_then(|m| m.keys().next().cloned())
        .expect("an image of the test split")
}

#[test]
fn fross_names_a_missing_depth_file() {
    let (dataset, root) = exported();
    let depth = dataset
        .path()
        .join("data/synth_room/sequence/frame-000005.depth.pgm");
    std::fs::remove_file(&depth).expect("remove");
    let out = dataset.path().join("out.json");
    let message = fross_gt(&root, &out);
    assert!(message.contains("frame-000005.depth.pgm"), "{message}");
    assert!(!out.exists(), "nothing may be written");
}

#[test]
fn fross_names_a_depth_image_whose_size_disagrees_with_info_txt() {
    let (dataset, root) = exported();
    let depth = dataset
        .path()
        .join("data/synth_room/sequence/frame-000007.depth.pgm");
    // A valid 16-bit PGM of 2 x 1 pixels: not the sequence's depth size.
    let image = schema::sequence::DepthImage {
        width: 2,
        height: 1,
        depth_mm: vec![1000, 2000],
    };
    std::fs::write(&depth, image.to_pgm()).expect("write");
    let out = dataset.path().join("out.json");
    let message = fross_gt(&root, &out);
    assert!(message.contains("frame-000007.depth.pgm"), "{message}");
    assert!(message.contains("2 x 1 pixels"), "{message}");
    assert!(message.contains("_info.txt"), "{message}");
    assert!(!out.exists(), "nothing may be written");
}

#[test]
fn fross_names_the_line_of_a_malformed_rel_json() {
    let (dataset, root) = exported();
    let path = dataset.path().join("2DSG/rel.json");
    // A string where a predicate index belongs, in a file written one value per line.
    edit_json(&path, true, |value| {
        let image = first_test_image(value);
        value["test"][&image][0][2] = serde_json::json!("on");
    })
    .expect("rel.json");
    let out = dataset.path().join("out.json");
    let message = fross_gt(&root, &out);
    assert!(message.contains("rel.json"), "{message}");
    assert!(message.contains("line "), "{message}");
    assert!(!out.exists(), "nothing may be written");
}

#[test]
fn fross_names_rel_json_for_a_predicate_outside_the_mapping() {
    let (dataset, root) = exported();
    let path = dataset.path().join("2DSG/rel.json");
    // ReplicaSSG has 50 predicates (indices 0 to 49).
    edit_json(&path, false, |value| {
        let image = first_test_image(value);
        value["test"][&image][0][2] = serde_json::json!(50);
    })
    .expect("rel.json");
    let out = dataset.path().join("out.json");
    let message = fross_gt(&root, &out);
    assert!(message.contains("rel.json"), "{message}");
    assert!(message.contains("below 50"), "{message}");
    assert!(!out.exists(), "nothing may be written");
}

#[test]
fn fross_names_the_wrong_line_of_a_predictions_file() {
    let (dataset, root) = exported();
    let scores = |n: usize, best: usize| {
        let mut v = vec![0.0; n];
        v[best] = 1.0;
        v
    };
    let good = |frame: u32| {
        serde_json::json!({
            "scene": "synth_room",
            "frame": frame,
            "boxes": [{"box": [10.0, 20.0, 110.0, 120.0], "scores": scores(150, 3)}],
            "relationships": [],
        })
        .to_string()
    };
    // Line 3 has a box with three corners; line 5 (after an empty line) a relationship to a box
    // that does not exist; the third file gives frame 1 twice.
    let cases = [
        (
            format!(
                "{}\n{}\n{{\"scene\": \"synth_room\", \"frame\": 2, \"boxes\": [{{\"box\": [1, 2, 3], \"scores\": []}}]}}\n",
                good(0),
                good(1)
            ),
            "line 3",
        ),
        (
            format!(
                "{}\n{}\n{}\n\n{}\n",
                good(0),
                good(1),
                good(2),
                serde_json::json!({
                    "scene": "synth_room",
                    "frame": 4,
                    "boxes": [{"box": [10.0, 20.0, 110.0, 120.0], "scores": scores(150, 3)}],
                    "relationships": [{"subject": 0, "object": 1, "scores": scores(50, 0)}],
                })
            ),
            "line 5: relationships[0].object",
        ),
        // Frame 1 twice.
        (
            format!("{}\n{}\n{}\n", good(0), good(1), good(1)),
            "line 3: frame: expected one line per frame",
        ),
    ];
    for (text, place) in cases {
        let path = dataset.path().join("predicted.jsonl");
        std::fs::write(&path, text).expect("write");
        let out = dataset.path().join("out.json");
        let message = error_text(fross_test_split(
            &root,
            &["--predictions", &path.display().to_string()],
            &out,
        ));
        assert!(message.contains("predicted.jsonl"), "{message}");
        assert!(message.contains(place), "{place}: {message}");
        assert!(!out.exists(), "nothing may be written");
    }
}

#[test]
fn eval_names_a_missing_instance_cloud() {
    let (dataset, root) = exported();
    let out = dataset.path().join("out.json");
    fross_test_split(&root, &["--gt-2dsg"], &out).expect("fross");
    std::fs::remove_file(
        dataset
            .path()
            .join("data/synth_office/labels.instances.annotated.v2.ply"),
    )
    .expect("remove");
    let message = error_text(eval_test_split(&root, &out, &[]));
    assert!(
        message.contains("synth_office/labels.instances.annotated.v2.ply"),
        "{message}"
    );
}
