//! Issue 9, item 3: input that the commands used to drop without a word. Each is now a
//! warning with a count (in the command's summary and through `tracing::warn!`) or, where data
//! would be lost, an error naming the files. Each test failed before its fix (the export and
//! the run succeeded with the data silently left out).

use replica_ssg::commands::export_2dsg::{
    Export2dsgOptions, FramesWithoutBoxes, export_2dsg, write_summary,
};
use replica_ssg::commands::fross::{FrossConfig, FrossInput, compute};
use workspace_tests::{error_text, fixture_dataset, run_cli};

/// The error chain of an export that must fail.
fn export_error(root: &std::path::Path) -> String {
    error_text(
        export_2dsg(root, &Export2dsgOptions::default())
            .map(|_| std::process::ExitCode::SUCCESS)
            .map_err(anyhow::Error::from),
    )
}

#[test]
fn a_scene_in_two_split_lists_is_an_error() {
    // Before: the export put synth_room into the first list naming it (validation here), and
    // its test frames were gone.
    let dataset = fixture_dataset().expect("fixture copy");
    let list = dataset.path().join("ReplicaSSG/validation_scans.txt");
    let text = std::fs::read_to_string(&list).expect("list");
    std::fs::write(&list, format!("{text}synth_room\n")).expect("write");
    let root = dataset.path().display().to_string();
    let message = error_text(run_cli(["export-2dsg", "--dataset", &root]));
    assert!(message.contains("\"synth_room\""), "{message}");
    assert!(message.contains("validation_scans.txt"), "{message}");
    assert!(message.contains("test_scans.txt"), "{message}");
    assert!(
        !dataset.path().join("2DSG").exists(),
        "nothing may be written"
    );
}

#[test]
fn a_relationship_to_an_unknown_id_is_an_error() {
    // Before: `[12, 999, 30, "on"]` matched no box and vanished from `rel.json`.
    let dataset = fixture_dataset().expect("fixture copy");
    let path = dataset.path().join("ReplicaSSG/relationships.json");
    let mut value: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).expect("read")).expect("json");
    value["scans"][0]["relationships"][1] = serde_json::json!([12, 999, 30, "on"]);
    std::fs::write(&path, serde_json::to_string(&value).expect("json")).expect("write");
    let message = export_error(dataset.path());
    assert!(message.contains("relationships.json"), "{message}");
    assert!(message.contains("$.scans[0].relationships[1]"), "{message}");
    assert!(message.contains("instance id 999"), "{message}");
    assert!(message.contains("objects.json"), "{message}");
}

#[test]
fn relationships_with_an_unknown_predicate_are_counted() {
    // Before: the export's `filter_map` dropped them without a word. They are still left out
    // (the published export's rule), now counted and warned about.
    let dataset = fixture_dataset().expect("fixture copy");
    let path = dataset.path().join("ReplicaSSG/relationships.json");
    let mut value: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).expect("read")).expect("json");
    value["scans"][0]["relationships"][0] = serde_json::json!([12, 8, 30, "levitating over"]);
    std::fs::write(&path, serde_json::to_string(&value).expect("json")).expect("write");
    let summary = export_2dsg(dataset.path(), &Export2dsgOptions::default()).expect("export");
    assert_eq!(summary.relationships_of_unknown_predicates, 1);
    let mut out = Vec::new();
    write_summary(&mut out, &summary).expect("summary");
    let text = String::from_utf8(out).expect("utf-8");
    assert!(
        text.contains("1 relationships with a predicate outside"),
        "{text}"
    );
}

#[test]
fn frames_without_bb_txt_are_counted() {
    // Before: frames 3 and 5 of synth_room (80 in `_info.txt`) were left out without a word.
    let dataset = fixture_dataset().expect("fixture copy");
    let sequence = dataset.path().join("data/synth_room/sequence");
    for frame in [3, 5] {
        std::fs::remove_file(sequence.join(format!("frame-{frame:06}.bb.txt"))).expect("remove");
    }
    let summary = export_2dsg(dataset.path(), &Export2dsgOptions::default()).expect("export");
    assert_eq!(
        summary.frames_without_boxes,
        vec![FramesWithoutBoxes {
            scene: "synth_room".into(),
            count: 2,
            first: 3,
        }]
    );
    // The whole fixture has every bb.txt.
    let dataset = fixture_dataset().expect("fixture copy");
    let summary = export_2dsg(dataset.path(), &Export2dsgOptions::default()).expect("export");
    assert!(summary.frames_without_boxes.is_empty());
}

#[test]
fn predicted_lines_of_scenes_outside_the_split_are_counted() {
    // Before: the run left the two lines of `other_room` (in no split) out without a word.
    let dataset = fixture_dataset().expect("fixture copy");
    let line = |scene: &str, frame: u32| {
        let mut scores = vec![0.0; 150];
        scores[3] = 1.0;
        serde_json::json!({
            "scene": scene,
            "frame": frame,
            "boxes": [{"box": [10.0, 10.0, 100.0, 100.0], "scores": scores}],
            "relationships": [],
        })
        .to_string()
    };
    let path = dataset.path().join("predicted.jsonl");
    let lines = [
        line("synth_room", 0),
        line("other_room", 0),
        line("other_room", 1),
    ];
    std::fs::write(&path, lines.join("\n") + "\n").expect("write");
    let mut config = FrossConfig::new(dataset.path(), dataset.path().join("out.json"));
    config.input = FrossInput::Predictions(path);
    config.no_progress = true;
    let (_, summary) = compute(&config).expect("fross");
    assert_eq!(summary.outside_split, 2);
    assert_eq!(summary.frames, 1);
}
