//! "A kill at any moment loses nothing shown as saved": the annotator binary adds relationships
//! one saved edit at a time and is killed (SIGKILL) at different moments; the file on disk must
//! always parse, hold at least what was reported saved, and with the journal replayed hold
//! every edit with its inverse.

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly")]

use std::io::{BufRead as _, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};

use schema::RelationshipsFile;

fn dataset() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let mapping = annotator::model::testing::published_mapping_json().unwrap();
    annotator::model::testing::write_tiny_dataset(dir.path(), &mapping).unwrap();
    // 40 chairs: 780 possible pairs.
    let objects: Vec<String> = (0..40)
        .map(|i| {
            format!(
                "{{\"label\": \"{}\", \"id\": \"{i}\"}}",
                if i == 0 { "unknown" } else { "chair" }
            )
        })
        .collect();
    let text = format!(
        "{{\"scans\": [{{\"scan\": \"tiny\", \"objects\": [{}]}}]}}",
        objects.join(", ")
    );
    std::fs::write(dir.path().join("ReplicaSSG/objects.json"), text).unwrap();
    dir
}

fn scene_triplets(root: &Path) -> Vec<(u32, u32, String)> {
    let doc = RelationshipsFile::read(&root.join("ReplicaSSG/relationships.json")).unwrap();
    doc.relationships_of("tiny")
        .iter()
        .map(|t| (t.subject.0, t.object.0, t.predicate.clone()))
        .collect()
}

fn assert_symmetric(t: &[(u32, u32, String)]) {
    for (s, o, p) in t {
        assert!(
            t.contains(&(*o, *s, p.clone())),
            "{s} {p} {o} without its inverse"
        );
    }
}

#[test]
fn killed_at_any_moment_loses_nothing_reported_saved() {
    for kill_after in [1_usize, 7, 23, 60] {
        let dir = dataset();
        let mut child = Command::new(env!("CARGO_BIN_EXE_annotator"))
            .args([
                "--dataset",
                dir.path().to_str().unwrap(),
                "--scene",
                "tiny",
                "--selftest-edits",
                "100000",
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let stdout = child.stdout.take().unwrap();
        let mut lines = BufReader::new(stdout).lines();
        let mut reported = 0;
        for _ in 0..kill_after {
            let line = lines.next().unwrap().unwrap();
            reported = line
                .strip_prefix("saved ")
                .unwrap()
                .parse::<usize>()
                .unwrap();
        }
        child.kill().unwrap();
        child.wait().unwrap();
        let on_disk = scene_triplets(dir.path());
        assert!(
            on_disk.len() >= reported,
            "kill after {kill_after}: {} on disk < {reported} reported",
            on_disk.len()
        );
        assert_symmetric(&on_disk);
        // Opening again replays the journal (edits journaled but not yet saved, if any).
        let state = annotator::AnnotatorState::open(dir.path()).unwrap();
        assert!(state.all_saved());
        let recovered = scene_triplets(dir.path());
        assert!(recovered.len() >= on_disk.len());
        assert_symmetric(&recovered);
        // The killed instance's journal is recovered and removed; ours is empty.
        let journals: Vec<String> = std::fs::read_dir(dir.path().join("annotator"))
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .filter(|n| n.starts_with("journal"))
            .collect();
        assert!(
            journals.is_empty(),
            "journal emptied once saved: {journals:?}"
        );
        drop(state);
    }
}
