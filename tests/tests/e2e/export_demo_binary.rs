//! The real `replica-ssg demo` binary on a very small setting: one line per stage, then the
//! evaluation table, and the files of every stage.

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
