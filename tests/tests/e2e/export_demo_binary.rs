//! The real `replica-ssg demo` binary on a very small setting: one line per stage, then the
//! evaluation table, and the files of every stage; the same for `--dataset-kind 3rscan`.

use std::process::Command;

#[test]
fn demo_binary_runs_the_whole_chain() {
    let temp = tempfile::tempdir().expect("temp dir");
    let out = temp.path().join("demo");
    let output = Command::new(crate::REPLICA_SSG)
        .args([
            "demo",
            "--width",
            "160",
            "--height",
            "90",
            "--fps",
            "2",
            "--seconds",
            "10",
        ])
        .arg("--out")
        .arg(&out)
        .output()
        .expect("run replica-ssg demo");
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let stages = [
        "synth",
        "render",
        "export-2dsg",
        "objects",
        "instance-cloud",
        "fross",
        "eval",
        "slam",
    ];
    for (index, stage) in stages.iter().enumerate() {
        let prefix = format!("[{}/{}] {stage} ", index + 1, stages.len());
        let line = stdout
            .lines()
            .find(|line| line.starts_with(&prefix))
            .unwrap_or_else(|| panic!("no line {prefix:?} in\n{stdout}"));
        assert!(line.ends_with(" s)"), "stage line without its time: {line}");
    }
    assert!(stdout.contains("Rel.    Obj.    Pred."), "{stdout}");
    assert!(stdout.contains("demo: "), "{stdout}");
    for path in [
        "data/demo_room/sequence/frame-000000.bb.txt",
        "2DSG/test.json",
        "2DSG/rel.json",
        "ReplicaSSG/objects.json",
        "data/demo_room/labels.instances.annotated.v2.ply",
        "fross_test.json",
    ] {
        assert!(out.join(path).is_file(), "{path} missing");
    }
}

#[test]
fn demo_binary_reports_a_bad_size() {
    let temp = tempfile::tempdir().expect("temp dir");
    let output = Command::new(crate::REPLICA_SSG)
        .args(["demo", "--width", "0", "--out"])
        .arg(temp.path().join("demo"))
        .output()
        .expect("run replica-ssg demo");
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("--width 0 --height 270: expected 1..=16384 pixels"),
        "{stderr}"
    );
    // The configuration is checked before any stage runs: nothing was written.
    assert!(!temp.path().join("demo").exists());
}

/// The numbers of a printed line `<what> recall A / B = ...`.
fn printed_recall(stdout: &str, what: &str) -> (usize, usize) {
    let line = stdout
        .lines()
        .find(|l| l.starts_with(&format!("{what} recall ")))
        .unwrap_or_else(|| panic!("no {what} recall line in\n{stdout}"));
    let numbers: Vec<usize> = line
        .split(['=', '/'])
        .take(2)
        .map(|part| {
            part.split_whitespace()
                .last()
                .and_then(|n| n.parse().ok())
                .unwrap_or_else(|| panic!("counts in {line:?}"))
        })
        .collect();
    (numbers[0], numbers[1])
}

fn read_json(path: &std::path::Path) -> serde_json::Value {
    workspace_tests::read_json(path).expect("a JSON file of the demo")
}

#[test]
fn demo_binary_runs_the_3rscan_chain() {
    // 4 frames of the demo room (seed 0): the camera sees the door and the wall it is built in.
    let temp = tempfile::tempdir().expect("temp dir");
    let out = temp.path().join("demo3r");
    let output = Command::new(crate::REPLICA_SSG)
        .args(["demo", "--dataset-kind", "3rscan", "--rscan-frames", "4"])
        .arg("--out")
        .arg(&out)
        .output()
        .expect("run replica-ssg demo");
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    assert!(
        output.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let stages = [
        "synth",
        "render-3rscan",
        "labels",
        "export-2dsg",
        "fross",
        "eval",
    ];
    for (index, stage) in stages.iter().enumerate() {
        let prefix = format!("[{}/{}] {stage} done (", index + 1, stages.len());
        assert!(
            stdout
                .lines()
                .any(|l| l.starts_with(&prefix) && l.ends_with(" s)")),
            "no line {prefix:?} in\n{stdout}"
        );
    }
    assert!(stdout.contains("Rel.    Obj.    Pred."), "{stdout}");
    assert!(stdout.contains("frames 0..4 of 4: rendered 4"), "{stdout}");

    // The denominators, from the files: the scan's relationships20.json entries and its objects
    // whose 3DSSG label maps through 3DSSG2NYUv2 into ScanNet_list.
    let scan = replica_ssg::commands::rscan::demo::DEMO_SCAN;
    let mapping = read_json(&out.join("3DSSG_subset/3dssg_to_scannet.json"));
    let classes: Vec<&str> = mapping["ScanNet_list"]
        .as_array()
        .expect("ScanNet_list")
        .iter()
        .filter_map(serde_json::Value::as_str)
        .collect();
    let objects = read_json(&out.join("3DSSG/objects.json"));
    let scan_objects = objects["scans"]
        .as_array()
        .expect("scans")
        .iter()
        .find(|s| s["scan"] == scan)
        .expect("the demo scan");
    let evaluated = scan_objects["objects"]
        .as_array()
        .expect("objects")
        .iter()
        .filter(|o| {
            let label = o["label"].as_str().expect("label");
            mapping["3DSSG2NYUv2"][label]
                .as_str()
                .is_some_and(|c| classes.contains(&c))
        })
        .count();
    let relationships = read_json(&out.join("3DSSG_subset/relationships20.json"));
    let triplets = relationships["scans"][0]["relationships"]
        .as_array()
        .expect("relationships")
        .clone();
    let (rel_hits, rel_total) = printed_recall(&stdout, "relationship");
    let (obj_hits, obj_total) = printed_recall(&stdout, "object");
    let (pred_hits, pred_total) = printed_recall(&stdout, "predicate");
    assert_eq!(
        (rel_total, pred_total, obj_total),
        (triplets.len(), triplets.len(), evaluated)
    );
    assert!(rel_hits <= pred_hits && pred_hits <= pred_total && obj_hits <= obj_total);

    // The printed figures are those of `eval --json` on the demo's predictions, and the door's
    // "build in" its wall (the wall it touches, synth --format 3rscan) is recalled.
    let eval = Command::new(crate::REPLICA_SSG)
        .args([
            "eval",
            "--split",
            "test",
            "--label-categories",
            "scannet",
            "--json",
        ])
        .arg("--dataset")
        .arg(&out)
        .arg("--predictions")
        .arg(out.join("fross_test.json"))
        .output()
        .expect("run replica-ssg eval");
    assert!(eval.status.success());
    let report: serde_json::Value = serde_json::from_slice(&eval.stdout).expect("eval JSON");
    let recall = |key: &str| report[key].as_f64().expect("recall");
    assert_eq!(
        recall("relationship_recall_at_1"),
        rel_hits as f64 / rel_total as f64
    );
    assert_eq!(
        recall("object_recall_at_1"),
        obj_hits as f64 / obj_total as f64
    );
    let door = scan_objects["objects"]
        .as_array()
        .expect("objects")
        .iter()
        .find(|o| o["label"] == "door")
        .and_then(|o| o["id"].as_str()?.parse::<u64>().ok())
        .expect("a door");
    let wall = triplets
        .iter()
        .find(|t| t[0].as_u64() == Some(door) && t[3] == "build in")
        .and_then(|t| t[1].as_u64())
        .expect("the door is built in a wall");
    let hit = report["ranks"]["relationships"]
        .as_array()
        .expect("ranks")
        .iter()
        .find(|t| {
            t["subject_id"].as_u64() == Some(door)
                && t["object_id"].as_u64() == Some(wall)
                && t["predicate"] == "build in"
        })
        .expect("the door's triplet is evaluated");
    assert_eq!(hit["relationship_hit"], true, "{hit}");
    assert!(rel_hits >= 1, "{stdout}");
}

#[test]
fn demo_binary_refuses_zero_rscan_frames() {
    let temp = tempfile::tempdir().expect("temp dir");
    let output = Command::new(crate::REPLICA_SSG)
        .args([
            "demo",
            "--dataset-kind",
            "3rscan",
            "--rscan-frames",
            "0",
            "--out",
        ])
        .arg(temp.path().join("demo"))
        .output()
        .expect("run replica-ssg demo");
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("--rscan-frames"), "{stderr}");
    assert!(!temp.path().join("demo").exists());
}
