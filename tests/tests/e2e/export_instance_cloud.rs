//! `instance-cloud`: the evaluation point cloud written from a semantic mesh, in the layout and
//! number format of the fixture's `labels.instances.annotated.v2.ply`.

use std::path::PathBuf;

use renderer::mesh::ReplicaQuadMesh;
use replica_ssg::commands::instance_cloud::{cloud_of_mesh, instance_color, write_instance_cloud};
use schema::instance_cloud::{InstanceCloud, InstancePoint};

fn fixture_cloud() -> PathBuf {
    workspace_tests::fross_fixture().join("data/synth_room/labels.instances.annotated.v2.ply")
}

/// Two quads: a unit square on z = 0 (id 5) and a quad with x = 0.1, 0.2, 0.3, 0.7 and
/// z = 1.1, 1.1, 1.3, 1.3 (id 300).
fn two_quad_mesh() -> ReplicaQuadMesh {
    let positions = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.1, 0.0, 1.1],
        [0.2, 0.0, 1.1],
        [0.3, 1.0, 1.3],
        [0.7, 1.0, 1.3],
    ];
    ReplicaQuadMesh {
        normals: vec![[0.0, 0.0, 1.0]; positions.len()],
        colors: vec![[200, 100, 50]; positions.len()],
        positions,
        quads: vec![[0, 1, 2, 3], [4, 5, 6, 7]],
        quad_object_ids: vec![5, 300],
    }
}

#[test]
fn cloud_of_a_semantic_mesh() {
    let temp = tempfile::tempdir().expect("temp dir");
    let habitat = temp.path().join("data/tiny/habitat");
    std::fs::create_dir_all(&habitat).expect("mkdir");
    two_quad_mesh()
        .write_semantic_ply(&habitat.join("mesh_semantic.ply"))
        .expect("mesh");
    let summary = write_instance_cloud(temp.path(), "tiny").expect("cloud");
    assert_eq!((summary.points, summary.instances), (2, 2));
    let text = std::fs::read_to_string(
        temp.path()
            .join("data/tiny/labels.instances.annotated.v2.ply"),
    )
    .expect("read");
    let (header, body) = text.split_once("end_header\n").expect("header");
    // The fixture's header, with our vertex count.
    let fixture = std::fs::read_to_string(fixture_cloud()).expect("fixture");
    let fixture_header = fixture
        .split_once("end_header\n")
        .expect("fixture header")
        .0;
    assert_eq!(
        header,
        fixture_header.replace("element vertex 16664", "element vertex 2")
    );
    let [r5, g5, b5] = instance_color(5);
    let [r300, g300, b300] = instance_color(300);
    // Centroids as the mean of the float32 corners, printed with '%.18g' of the float32 value
    // (python3: struct-rounded float32 sums / 4, '%.18g' % v): x = 0.324999988079071045,
    // z = 1.20000004768371582.
    let expected = format!(
        "0.5 0.5 0 {r5} {g5} {b5} 5\n0.324999988079071045 0.5 1.20000004768371582 {r300} {g300} {b300} 300\n"
    );
    assert_eq!(body, expected);
    // The schema reader reads it back, and the in-memory cloud is the same.
    let read = InstanceCloud::read(&summary.path).expect("read back");
    assert_eq!(read, cloud_of_mesh(&two_quad_mesh()));
}

#[test]
fn number_format_matches_the_fixture_cloud() {
    // Re-write the fixture's points (parsed as float32) and compare every x y z and objectId
    // token with the fixture's text: the float printing must be numpy's '%.18g'.
    let fixture = std::fs::read_to_string(fixture_cloud()).expect("fixture");
    let body = fixture.split_once("end_header\n").expect("header").1;
    let points: Vec<InstancePoint> = body
        .lines()
        .map(|line| {
            let fields: Vec<&str> = line.split(' ').collect();
            let coordinate = |i: usize| fields[i].parse::<f32>().expect("float");
            let object_id = fields[6].parse().expect("id");
            InstancePoint {
                position: glam::Vec3::new(coordinate(0), coordinate(1), coordinate(2)),
                color: instance_color(object_id),
                object_id,
            }
        })
        .collect();
    assert_eq!(points.len(), 16664);
    let temp = tempfile::tempdir().expect("temp dir");
    let path = temp.path().join("cloud.ply");
    InstanceCloud { points }.write(&path).expect("write");
    let ours = std::fs::read_to_string(&path).expect("read");
    let ours_body = ours.split_once("end_header\n").expect("header").1;
    for (index, (ours_line, fixture_line)) in ours_body.lines().zip(body.lines()).enumerate() {
        let ours_fields: Vec<&str> = ours_line.split(' ').collect();
        let fixture_fields: Vec<&str> = fixture_line.split(' ').collect();
        assert_eq!(ours_fields.len(), 7);
        for column in [0, 1, 2, 6] {
            assert_eq!(
                ours_fields[column], fixture_fields[column],
                "point {index} column {column}"
            );
        }
    }
    assert_eq!(ours_body.lines().count(), 16664);
}

#[test]
fn colours_are_deterministic_and_distinct() {
    assert_eq!(instance_color(7), instance_color(7));
    let colours: std::collections::HashSet<[u8; 3]> = (0..1000).map(instance_color).collect();
    assert!(
        colours.len() > 990,
        "{} distinct colours of 1000",
        colours.len()
    );
}

#[test]
fn missing_mesh_names_the_file() {
    let temp = tempfile::tempdir().expect("temp dir");
    let message = format!(
        "{:#}",
        write_instance_cloud(temp.path(), "nothing").expect_err("missing mesh")
    );
    assert!(message.contains("mesh_semantic.ply"), "{message}");
}
