//! `replica-ssg synth`: the same seed gives the same bytes; another seed another room.

use crate::synth_common;

use std::collections::BTreeMap;
use std::path::Path;

fn all_files(root: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut files = BTreeMap::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).expect("list the output folder") {
            let path = entry.expect("read a folder entry").path();
            if path.is_dir() {
                stack.push(path);
            } else {
                let name = path
                    .strip_prefix(root)
                    .expect("a path under the root")
                    .to_string_lossy()
                    .into_owned();
                files.insert(name, std::fs::read(&path).expect("read an output file"));
            }
        }
    }
    files
}

#[test]
fn same_seed_same_bytes_other_seed_other_room() {
    let first = tempfile::tempdir().unwrap();
    let second = tempfile::tempdir().unwrap();
    let third = tempfile::tempdir().unwrap();
    synth_common::synth(first.path(), "det", 42);
    synth_common::synth(second.path(), "det", 42);
    synth_common::synth(third.path(), "det", 43);
    let a = all_files(first.path());
    let b = all_files(second.path());
    let c = all_files(third.path());
    let names: Vec<&String> = a.keys().collect();
    for expected in [
        "data/det/mesh.ply",
        "data/det/habitat/mesh_semantic.ply",
        "data/det/habitat/info_semantic.json",
        "data/det/habitat/sorted_faces.bin",
        "data/det/textures/parameters.json",
        "data/det/textures/0-color-ptex.hdr",
        "data/det/textures/1-color-ptex.hdr",
        "ReplicaSSG/objects.json",
        "ReplicaSSG/relationships.json",
        "ReplicaSSG/trajectories.json",
        "ReplicaSSG/replica_to_visual_genome.json",
        "ReplicaSSG/test_scans.txt",
        "ReplicaSSG/validation_scans.txt",
        "ReplicaSSG/train_scans.txt",
    ] {
        assert!(
            a.contains_key(expected),
            "{expected} missing from {names:?}"
        );
    }
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    for (name, bytes) in &a {
        assert!(
            bytes == &b[name],
            "{name} differs between two runs with the same seed"
        );
    }
    // Another seed: another room (different geometry, boxes and path).
    for name in [
        "data/det/mesh.ply",
        "data/det/habitat/info_semantic.json",
        "ReplicaSSG/trajectories.json",
    ] {
        assert!(a[name] != c[name], "{name} is the same for seeds 42 and 43");
    }
}
