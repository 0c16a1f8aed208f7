//! Issue 9's examples through the command line: input that made a command allocate without
//! bound, accept non-finite numbers, or write files its own readers refuse. Each test failed (a
//! crash, an abort or a silent success) before the fix it names.

use workspace_tests::{
    edit_json, error_text, eval_test_split, exported_fixture, fixture_dataset,
    fross_test_split as fross, run_cli,
};

/// A copy of the fixture with its `2DSG/` exported; returns it and its root as an argument.
fn exported() -> (tempfile::TempDir, String) {
    exported_fixture().expect("fixture copy with 2DSG/")
}

/// A fixture copy with a fresh `synth_room/sequence/` and a two-keyframe
/// `ReplicaSSG/trajectories.json` for it (the fixture ships neither).
fn with_trajectory() -> (tempfile::TempDir, String, std::path::PathBuf) {
    let dataset = fixture_dataset().expect("fixture copy");
    let root = dataset.path().display().to_string();
    let sequence = dataset.path().join("data/synth_room/sequence");
    std::fs::remove_dir_all(&sequence).expect("fresh sequence");
    std::fs::write(
        dataset.path().join("ReplicaSSG/trajectories.json"),
        r#"{"synth_room": [{"translation": [0.0, 1.5, 0.0], "rotation": [1.0, 0.0, 0.0, 0.0]},
            {"translation": [1.0, 1.5, 0.5], "rotation": [0.9238795, 0.0, 0.3826834, 0.0]}]}"#,
    )
    .expect("trajectories");
    (dataset, root, sequence)
}

fn one_hot(n: usize, best: usize) -> Vec<f64> {
    let mut v = vec![0.0; n];
    v[best] = 1.0;
    v
}

#[test]
fn a_huge_predicted_box_is_clipped_to_the_image() {
    // Before: a box of 2e9 x 2e9 pixels sampled (2e9/2/50)^2 = 4e14 points (the kernel killed
    // the process at 23 GB). Now it is clipped to the 192 x 144 depth image.
    let (dataset, root) = exported();
    let line = |frame: u32, corners: [f64; 4]| {
        serde_json::json!({
            "scene": "synth_room",
            "frame": frame,
            "boxes": [{"box": corners, "scores": one_hot(150, 3)}],
            "relationships": [],
        })
        .to_string()
    };
    let path = dataset.path().join("predicted.jsonl");
    std::fs::write(
        &path,
        format!(
            "{}\n{}\n",
            line(0, [-1e9, -1e9, 1e9, 1e9]),
            line(1, [0.0, 0.0, 192.0, 144.0])
        ),
    )
    .expect("write");
    let out = dataset.path().join("out.json");
    fross(&root, &["--predictions", &path.display().to_string()], &out).expect("fross");
    let predictions = schema::predictions::Predictions::read(&out).expect("eval reads it");
    let room = predictions
        .scenes
        .iter()
        .find(|s| s.scene == "synth_room")
        .expect("scene");
    // The clipped box is the whole image: the same node as the whole-image box of frame 1,
    // with the sample points of a 192 x 144 box (central half 96 x 72, every 50th pixel: 2 x 2).
    assert!(!room.nodes.is_empty());
    for node in &room.nodes {
        assert!(node.points.len() <= 2 * 2 * 2, "{}", node.points.len());
    }
}

#[test]
fn a_nan_in_a_pose_is_an_error_naming_the_file_and_line() {
    // Before: `nan` parsed as a number, the graph grew from 69 to 1,777 nodes and the
    // predictions file held `null`s that `eval` refused.
    let (dataset, root) = exported();
    let pose = dataset
        .path()
        .join("data/synth_room/sequence/frame-000007.pose.txt");
    let text = std::fs::read_to_string(&pose).expect("pose");
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    let mut words: Vec<&str> = lines[1].split(' ').collect();
    words[3] = "nan";
    lines[1] = words.join(" ");
    std::fs::write(&pose, lines.join("\n") + "\n").expect("write");
    let out = dataset.path().join("out.json");
    let message = error_text(fross(&root, &["--gt-2dsg"], &out));
    assert!(message.contains("frame-000007.pose.txt"), "{message}");
    assert!(message.contains("line 2"), "{message}");
    assert!(message.contains("finite number"), "{message}");
    assert!(!out.exists(), "nothing may be written");

    for word in ["inf", "-infinity", "NaN"] {
        let mut words: Vec<&str> = text.lines().next().expect("row").split(' ').collect();
        words[0] = word;
        let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
        lines[0] = words.join(" ");
        std::fs::write(&pose, lines.join("\n") + "\n").expect("write");
        let message = error_text(fross(&root, &["--gt-2dsg"], &out));
        assert!(message.contains("line 1"), "{word}: {message}");
    }
}

#[test]
fn a_category_id_above_the_class_count_is_an_error() {
    // Before: category_id 99999 became a node of class 99998, which `eval` refused.
    let (dataset, root) = exported();
    let path = dataset.path().join("2DSG/test.json");
    edit_json(&path, false, |value| {
        value["annotations"][0]["category_id"] = serde_json::json!(99999);
    })
    .expect("test.json");
    let out = dataset.path().join("out.json");
    let message = error_text(fross(&root, &["--gt-2dsg"], &out));
    assert!(message.contains("test.json"), "{message}");
    assert!(message.contains("1..=150"), "{message}");
    assert!(message.contains("99999"), "{message}");
    assert!(!out.exists(), "nothing may be written");
}

#[test]
fn eval_refuses_predictions_of_another_split() {
    let (dataset, root) = exported();
    let out = dataset.path().join("out.json");
    fross(&root, &["--gt-2dsg"], &out).expect("fross");
    edit_json(&out, false, |value| {
        value["split"] = serde_json::json!("val")
    })
    .expect("edit");
    let message = error_text(eval_test_split(&root, &out, &[]));
    assert!(message.contains("split"), "{message}");
    assert!(message.contains("\"test\""), "{message}");
    // And a version this toolkit does not read.
    edit_json(&out, false, |value| {
        value["split"] = serde_json::json!("test");
        value["version"] = serde_json::json!(2);
    })
    .expect("edit");
    let message = error_text(eval_test_split(&root, &out, &[]));
    assert!(message.contains("version"), "{message}");
}

#[test]
fn a_slice_of_a_huge_sequence_computes_only_its_frames() {
    // Before: `--fps 1000000 --seconds 100000` (10^11 frames, within the 10^12 cap) built every
    // pose first and aborted on a multi-terabyte allocation, even for three frames.
    let (_dataset, root, sequence) = with_trajectory();
    let args = |frames: Option<&str>| {
        let mut a = vec![
            "render",
            "--dataset",
            &root,
            "--scene",
            "synth_room",
            "--fps",
            "1000000",
            "--seconds",
            "100000",
            "--poses-only",
        ];
        if let Some(f) = frames {
            a.extend_from_slice(&["--frames", f]);
        }
        a.into_iter().map(str::to_owned).collect::<Vec<_>>()
    };
    run_cli(args(Some("0..3"))).expect("three frames");
    let info = schema::sequence::SequenceInfo::read(&sequence.join("_info.txt")).expect("info");
    assert_eq!(info.num_frames, 100_000_000_000);
    assert!(sequence.join("frame-000002.pose.txt").is_file());
    assert!(!sequence.join("frame-000003.pose.txt").exists());
    // The whole sequence in one run is an error naming the limit, not an abort.
    let message = error_text(run_cli(args(None)));
    assert!(message.contains("at most 10000000 frames"), "{message}");
}

#[test]
fn synth_refuses_a_scene_name_its_readers_would_refuse() {
    // Before: `synth --scene "a b"` succeeded, then every reader refused its split file.
    let dir = tempfile::tempdir().expect("temp dir");
    let root = dir.path().display().to_string();
    for name in ["a b", "", "../x", ".hidden", "tab\tname", "é"] {
        let message = error_text(run_cli([
            "synth", "--out", &root, "--scene", name, "--seed", "1",
        ]));
        assert!(message.contains("scene name"), "{name:?}: {message}");
    }
    assert!(
        !dir.path().join("ReplicaSSG").exists(),
        "nothing may be written"
    );
}

fn poses_only(root: &str, extra: &[&str]) -> anyhow::Result<std::process::ExitCode> {
    let mut args = vec![
        "render",
        "--dataset",
        root,
        "--scene",
        "synth_room",
        "--fps",
        "2",
        "--seconds",
        "3",
        "--poses-only",
    ];
    args.extend_from_slice(extra);
    run_cli(args)
}

#[test]
fn a_resume_with_other_settings_is_refused_unless_overwrite() {
    // Before: `_info.txt` recorded neither the jitter nor the colour source, so a resume with
    // `--no-jitter` mixed two camera paths in one sequence without a word.
    let (_dataset, root, sequence) = with_trajectory();
    poses_only(&root, &[]).expect("first run");
    let manifest = std::fs::read_to_string(sequence.join("_render.json")).expect("manifest");
    assert!(manifest.contains("\"jitter\":true"), "{manifest}");
    poses_only(&root, &[]).expect("a resume with the same settings");
    let message = error_text(poses_only(&root, &["--no-jitter"]));
    assert!(message.contains("_render.json"), "{message}");
    assert!(message.contains("jitter"), "{message}");
    assert!(message.contains("--overwrite"), "{message}");
    poses_only(&root, &["--no-jitter", "--overwrite"]).expect("overwrite");
    let manifest = std::fs::read_to_string(sequence.join("_render.json")).expect("manifest");
    assert!(manifest.contains("\"jitter\":false"), "{manifest}");
}

#[test]
fn a_second_render_of_a_locked_sequence_fails_at_once() {
    // Before: two renders of one sequence (say with different --width) both exited 0.
    let (_dataset, root, sequence) = with_trajectory();
    poses_only(&root, &[]).expect("first run");
    // Another run holding the lock exclusively (as one with --overwrite does).
    let lock = std::fs::File::open(sequence.join(".render.lock")).expect("lock file");
    lock.lock().expect("lock");
    let started = std::time::Instant::now();
    let message = error_text(poses_only(&root, &[]));
    assert!(message.contains("another render is writing"), "{message}");
    assert!(started.elapsed() < std::time::Duration::from_secs(30));
    let message = error_text(poses_only(&root, &["--overwrite"]));
    assert!(message.contains("another render is writing"), "{message}");
    // A shard with the same settings runs beside another shard holding the lock shared.
    lock.unlock().expect("unlock");
    lock.lock_shared().expect("shared");
    poses_only(&root, &["--frames", "0..2"]).expect("a shard beside a shard");
    let message = error_text(poses_only(&root, &["--width", "480"]));
    assert!(message.contains("width"), "{message}");
}

#[test]
fn synth_removes_the_orphans_of_an_interrupted_run() {
    let dir = tempfile::tempdir().expect("temp dir");
    let root = dir.path().display().to_string();
    run_cli(["synth", "--out", &root, "--scene", "s0", "--seed", "1"]).expect("synth");
    // What a kill during a write leaves: a temporary file beside the target.
    let orphan = dir.path().join("ReplicaSSG/.objects.json.x1y2z3.partial");
    let fresh = dir
        .path()
        .join("ReplicaSSG/.relationships.json.a1b2c3.partial");
    for path in [&orphan, &fresh] {
        std::fs::write(path, b"{\"half").expect("write");
    }
    let old = std::time::SystemTime::now() - std::time::Duration::from_hours(1);
    std::fs::File::options()
        .write(true)
        .open(&orphan)
        .expect("open")
        .set_modified(old)
        .expect("mtime");
    run_cli(["synth", "--out", &root, "--scene", "s0", "--seed", "1"]).expect("synth again");
    assert!(!orphan.exists(), "the orphan is removed");
    assert!(
        fresh.exists(),
        "a file another writer may be writing now is kept"
    );
}
