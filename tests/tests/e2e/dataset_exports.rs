//! `objects` and `instance-cloud` through the command line on a generated scene.

use workspace_tests::{read_json, run_cli};

/// The `element <name> <count>` of a PLY header.
fn element_count(header: &[u8], name: &str) -> usize {
    let text = String::from_utf8_lossy(header);
    let prefix = format!("element {name} ");
    text.lines()
        .find_map(|line| line.strip_prefix(&prefix))
        .expect("element line")
        .trim()
        .parse()
        .expect("count")
}

#[test]
fn objects_and_instance_cloud_of_a_generated_scene() {
    let temp = tempfile::tempdir().expect("temp dir");
    let root = temp.path().display().to_string();
    run_cli([
        "synth", "--out", &root, "--scene", "gen_room", "--seed", "5",
    ])
    .expect("synth");
    let objects_path = temp.path().join("ReplicaSSG/objects.json");
    let written_by_synth = std::fs::read(&objects_path).expect("synth's objects.json");

    // Regenerating from info_semantic.json gives synth's file back, byte for byte.
    std::fs::remove_file(&objects_path).expect("remove");
    run_cli(["objects", "--dataset", &root]).expect("objects");
    assert!(std::fs::read(&objects_path).expect("objects.json") == written_by_synth);

    // One point per face of the semantic mesh; the ids are those of the mesh's objects.
    run_cli(["instance-cloud", "--dataset", &root, "--scene", "gen_room"]).expect("cloud");
    let mesh =
        std::fs::read(temp.path().join("data/gen_room/habitat/mesh_semantic.ply")).expect("mesh");
    let header_end = mesh
        .windows(11)
        .position(|window| window == b"end_header\n")
        .expect("mesh header");
    let faces = element_count(&mesh[..header_end], "face");
    let cloud = std::fs::read_to_string(
        temp.path()
            .join("data/gen_room/labels.instances.annotated.v2.ply"),
    )
    .expect("cloud");
    let (header, body) = cloud.split_once("end_header\n").expect("cloud header");
    assert_eq!(element_count(header.as_bytes(), "vertex"), faces);
    assert_eq!(body.lines().count(), faces);
    let cloud_ids: std::collections::BTreeSet<u64> = body
        .lines()
        .map(|line| line.rsplit(' ').next().expect("id").parse().expect("u16"))
        .collect();
    let info = read_json(&temp.path().join("data/gen_room/habitat/info_semantic.json"))
        .expect("info_semantic");
    let object_ids: std::collections::BTreeSet<u64> = info["objects"]
        .as_array()
        .expect("objects")
        .iter()
        .map(|object| object["id"].as_u64().expect("id"))
        .collect();
    assert!(
        object_ids.is_subset(&cloud_ids),
        "every object has faces: {object_ids:?} vs {cloud_ids:?}"
    );
    assert!(
        cloud_ids
            .iter()
            .all(|id| *id == 0 || object_ids.contains(id))
    );
}
