//! `replica-ssg validate` end to end: the binary on the vendored annotations.

use std::path::PathBuf;
use std::process::Command;

fn data_dir() -> PathBuf {
    workspace_tests::published_data()
}

#[test]
fn validate_published_annotations_json() {
    let output = Command::new(crate::REPLICA_SSG)
        .args(["validate", "--json", "--dataset"])
        .arg(data_dir())
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    // Independent python3 check of the published files: 9 missing `near` inverses and 5 Replica
    // classes missing from the mapping; no errors.
    assert_eq!(report["num_errors"], 0);
    assert_eq!(report["num_warnings"], 14);
    assert_eq!(report["counts"]["missing_inverse"], 9);
    assert_eq!(report["counts"]["replica_class_not_in_mapping"], 5);
    assert_eq!(report["num_relationships"], 581);
    assert_eq!(report["scenes"].as_array().unwrap().len(), 18);
    let first = &report["findings"][0];
    assert_eq!(first["severity"], "warning");
    assert!(
        first["file"]
            .as_str()
            .unwrap()
            .ends_with("replica_to_visual_genome.json")
    );
}

#[test]
fn validate_text_report_and_error_exit() {
    let output = Command::new(crate::REPLICA_SSG)
        .args(["validate", "--dataset"])
        .arg(data_dir())
        .output()
        .unwrap();
    assert!(output.status.success());
    let text = String::from_utf8(output.stdout).unwrap();
    assert!(
        text.contains("apartment_1: test; objects 134, relationships 47, keyframes 23"),
        "{text}"
    );
    assert!(text.contains("errors 0, warnings 14"), "{text}");

    // A dataset with an unknown predicate: exit code 1.
    let dir = tempfile::tempdir().unwrap();
    for name in ["objects.json", "replica_to_visual_genome.json"] {
        std::fs::copy(data_dir().join(name), dir.path().join(name)).unwrap();
    }
    std::fs::write(
        dir.path().join("relationships.json"),
        r#"{"scans": [{"scan": "room_0", "relationships": [[1, 2, 5, "beside"]]}]}"#,
    )
    .unwrap();
    let output = Command::new(crate::REPLICA_SSG)
        .args(["validate", "--dataset"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1));
    let text = String::from_utf8(output.stdout).unwrap();
    assert!(text.contains("unknown_predicate"), "{text}");
}

/// A reader that goes away (`replica-ssg validate --json ... | true`) ends the command like a
/// Unix tool killed by SIGPIPE: status 141 and nothing on stderr.
#[cfg(unix)]
#[test]
fn closed_stdout_exits_quietly_with_141() {
    use std::os::unix::process::ExitStatusExt as _;
    let mut child = Command::new(crate::REPLICA_SSG)
        .args(["validate", "--json", "--dataset"])
        .arg(data_dir())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Close the read end before the command writes its report.
    drop(child.stdout.take());
    let output = child.wait_with_output().unwrap();
    assert_eq!(
        output.status.code(),
        Some(141),
        "{:?}",
        output.status.signal()
    );
    assert!(
        output.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}
