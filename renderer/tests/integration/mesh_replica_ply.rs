//! Replica PLY writer and reader: exact header text and byte sizes (docs/replica-format.md 2.2/2.3),
//! round trips through the quad reader and the triangle loaders.

use std::path::Path;

use renderer::mesh::{
    PlyOptions, ReplicaQuadMesh, load_mesh, load_ply, load_ply_with, load_replica_ply,
};

/// Two unit quads sharing an edge, in the z = 0 plane, ids 5 and 65535.
fn two_quads() -> ReplicaQuadMesh {
    ReplicaQuadMesh {
        positions: vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [2.0, 0.0, 0.0],
            [2.0, 1.0, 0.5],
        ],
        normals: vec![[0.0, 0.0, 1.0]; 6],
        colors: vec![
            [10, 20, 30],
            [40, 50, 60],
            [70, 80, 90],
            [100, 110, 120],
            [130, 140, 150],
            [160, 170, 255],
        ],
        quads: vec![[0, 1, 2, 3], [1, 4, 5, 2]],
        quad_object_ids: vec![5, 65535],
    }
}

// The header text of docs/replica-format.md 2.2 and 2.3, typed from the spec.
const MESH_HEADER: &str = "ply
format binary_little_endian 1.0
element vertex 6
property float x
property float y
property float z
property float nx
property float ny
property float nz
property uchar red
property uchar green
property uchar blue
element face 2
property list uchar int vertex_indices
end_header
";

const SEMANTIC_HEADER: &str = "ply
format binary_little_endian 1.0
element vertex 6
property float x
property float y
property float z
property float nx
property float ny
property float nz
property uchar red
property uchar green
property uchar blue
element face 2
property list uchar int vertex_indices
property ushort object_id
end_header
";

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).expect("read the written file")
}

#[test]
fn mesh_ply_has_spec_header_and_byte_size() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mesh.ply");
    two_quads().write_mesh_ply(&path).unwrap();
    let bytes = read(&path);
    assert!(bytes.starts_with(MESH_HEADER.as_bytes()));
    // 27 bytes per vertex, 17 per face.
    assert_eq!(bytes.len(), MESH_HEADER.len() + 6 * 27 + 2 * 17);
    let data = &bytes[MESH_HEADER.len()..];
    // Vertex 1: x = 1.0f32 = 0x3f800000 little endian, then y = z = 0, normal (0, 0, 1).
    assert_eq!(&data[27..31], &[0x00, 0x00, 0x80, 0x3f]);
    assert_eq!(&data[27 + 20..27 + 24], &[0x00, 0x00, 0x80, 0x3f]);
    assert_eq!(&data[27 + 24..27 + 27], &[40, 50, 60]);
    // Face 1: count 4, indices 1 4 5 2 as little-endian i32.
    let face1 = &data[6 * 27 + 17..6 * 27 + 34];
    assert_eq!(face1, &[4, 1, 0, 0, 0, 4, 0, 0, 0, 5, 0, 0, 0, 2, 0, 0, 0]);
}

#[test]
fn semantic_ply_has_spec_header_and_byte_size() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mesh_semantic.ply");
    two_quads().write_semantic_ply(&path).unwrap();
    let bytes = read(&path);
    assert!(bytes.starts_with(SEMANTIC_HEADER.as_bytes()));
    // 27 bytes per vertex, 19 per face.
    assert_eq!(bytes.len(), SEMANTIC_HEADER.len() + 6 * 27 + 2 * 19);
    let data = &bytes[SEMANTIC_HEADER.len()..];
    let face0 = &data[6 * 27..6 * 27 + 19];
    assert_eq!(
        face0,
        &[4, 0, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0, 5, 0]
    );
    let face1_id = &data[6 * 27 + 19 + 17..6 * 27 + 38];
    assert_eq!(face1_id, &[0xff, 0xff]);
    // No temporary file is left next to the output.
    let entries: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(entries.len(), 1);
}

#[test]
fn quad_round_trip_semantic_and_mesh() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = two_quads();
    let semantic = dir.path().join("mesh_semantic.ply");
    mesh.write_semantic_ply(&semantic).unwrap();
    assert_eq!(ReplicaQuadMesh::read_ply(&semantic).unwrap(), mesh);

    let plain = dir.path().join("mesh.ply");
    mesh.write_mesh_ply(&plain).unwrap();
    let back = ReplicaQuadMesh::read_ply(&plain).unwrap();
    assert_eq!(back.quad_object_ids, vec![0, 0]);
    assert_eq!(back.positions, mesh.positions);
    assert_eq!(back.quads, mesh.quads);
    assert_eq!(back.colors, mesh.colors);
}

#[test]
fn triangle_loaders_split_quads_v0_v2_diagonal() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mesh_semantic.ply");
    two_quads().write_semantic_ply(&path).unwrap();
    for mesh in [
        load_replica_ply(&path).unwrap(),
        load_ply(&path).unwrap(),
        load_mesh(&path).unwrap(),
    ] {
        assert_eq!(mesh.num_source_faces, 2);
        assert_eq!(
            mesh.triangles,
            vec![[0, 1, 2], [0, 2, 3], [1, 4, 5], [1, 5, 2]]
        );
        assert_eq!(mesh.triangle_instance_ids, vec![5, 5, 65535, 65535]);
        assert_eq!(mesh.triangle_source_faces, vec![0, 0, 1, 1]);
        assert_eq!(mesh.colors[5], [160, 170, 255]);
        assert_eq!(mesh.positions[5].to_array(), [2.0, 1.0, 0.5]);
        // Quad 1 centroid: mean of (1,0,0), (2,0,0), (2,1,0.5), (1,1,0).
        let (centroids, ids) = mesh.source_face_centroids();
        assert_eq!(centroids[1].to_array(), [1.5, 0.5, 0.125]);
        assert_eq!(ids, vec![5, 65535]);
    }
    let centroids = ReplicaQuadMesh::read_ply(&path).unwrap().quad_centroids();
    assert_eq!(centroids[0].to_array(), [0.5, 0.5, 0.0]);
    assert_eq!(centroids[1].to_array(), [1.5, 0.5, 0.125]);
}

#[test]
fn writer_rejects_inconsistent_mesh() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mesh.ply");
    let mut mesh = two_quads();
    mesh.quads[1][2] = 6;
    let e = schema::error::display_chain(&mesh.write_mesh_ply(&path).unwrap_err());
    assert!(
        e.contains("quad 1 corner 2 refers to vertex 6, but there are only 6 vertices"),
        "{e}"
    );
    assert!(e.contains("mesh.ply"), "{e}");
    assert!(!path.exists());

    let mut mesh = two_quads();
    mesh.quad_object_ids.pop();
    let e = schema::error::display_chain(&mesh.write_semantic_ply(&path).unwrap_err());
    assert!(
        e.contains("quad_object_ids has 1 entries, expected 2 (one per quad)"),
        "{e}"
    );
}

/// A `n` x `n` grid of quads with varying heights, normals, colours and ids.
fn grid(n: u32) -> ReplicaQuadMesh {
    let mut mesh = ReplicaQuadMesh::default();
    for y in 0..=n {
        for x in 0..=n {
            let (fx, fy) = (x as f32 * 0.1, y as f32 * 0.1);
            mesh.positions.push([fx, fy, (fx * 3.0).sin() * 0.2]);
            mesh.normals.push([0.0, (fy).sin(), (fy).cos()]);
            mesh.colors
                .push([(x % 256) as u8, (y % 256) as u8, ((x * y) % 256) as u8]);
        }
    }
    for y in 0..n {
        for x in 0..n {
            let v = y * (n + 1) + x;
            mesh.quads.push([v, v + 1, v + n + 2, v + n + 1]);
            mesh.quad_object_ids.push(((x / 7 + y / 5) % 300) as u16);
        }
    }
    mesh
}

#[test]
fn fast_path_equals_ply_rs_bw_path() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mesh_semantic.ply");
    let mesh = grid(40);
    mesh.write_semantic_ply(&path).unwrap();
    let general = PlyOptions {
        fast_path: false,
        ..PlyOptions::REPLICA
    };
    let fast_quads = ReplicaQuadMesh::read_ply(&path).unwrap();
    assert_eq!(fast_quads, mesh);
    assert_eq!(
        ReplicaQuadMesh::read_ply_with(&path, general).unwrap(),
        fast_quads
    );
    let fast = load_replica_ply(&path).unwrap();
    assert_eq!(load_ply_with(&path, general).unwrap(), fast);
    assert_eq!(fast.num_triangles(), 2 * 40 * 40);
    assert_eq!(fast, mesh.into_cpu_mesh());
}

fn fixture(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/mesh")
        .join(name)
}

#[test]
fn reads_files_written_by_python_plyfile() {
    // See tests/fixtures/mesh/README.md for the generating script and the values.
    let binary = fixture("plyfile_mixed_binary.ply");
    let ascii = fixture("plyfile_mixed_ascii.ply");
    let big_endian = fixture("plyfile_mixed_big_endian.ply");
    let meshes = [
        load_ply(&binary).unwrap(),
        load_replica_ply(&binary).unwrap(),
        load_ply(&ascii).unwrap(),
        load_ply(&big_endian).unwrap(),
    ];
    for mesh in &meshes {
        assert_eq!(
            mesh.triangles,
            vec![[0, 1, 2], [0, 2, 3], [1, 4, 5], [1, 5, 2], [4, 5, 1]]
        );
        assert_eq!(mesh.triangle_instance_ids, vec![11, 11, 70000, 70000, 0]);
        assert_eq!(mesh.triangle_source_faces, vec![0, 0, 1, 1, 2]);
        assert_eq!(mesh.num_source_faces, 3);
        assert_eq!(mesh.positions[4].to_array(), [2.0, 0.0, 1.0]);
        assert_eq!(mesh.colors[2], [0, 0, 255]);
        assert_eq!(mesh.colors[5], [4, 5, 6]);
        // No normals in the file: computed. Vertex 0 lies only on quad 0 (plane z = 0): +Z.
        // Vertex 4 lies on triangles (1,4,5) and (4,5,1), both with cross product (-1, 0, 1)
        // (worked by hand), so its normal is (-1, 0, 1) / sqrt(2).
        assert_eq!(mesh.normals[0].to_array(), [0.0, 0.0, 1.0]);
        let n4 = mesh.normals[4];
        let expected = glam::Vec3::new(-1.0, 0.0, 1.0) / 2.0_f32.sqrt();
        assert!((n4 - expected).length() < 1e-6, "{n4}");
    }
    assert_eq!(meshes[0], meshes[2]);
    assert_eq!(meshes[0], meshes[3]);
    let e = load_replica_ply(&big_endian).unwrap_err().to_string();
    assert!(e.contains("PLY format is binary_big_endian"), "{e}");
    let e = ReplicaQuadMesh::read_ply(&binary).unwrap_err().to_string();
    assert!(
        e.contains("face 2 has 3 vertices, expected 4 (a quad)"),
        "{e}"
    );
    let e = load_replica_ply(&ascii).unwrap_err().to_string();
    assert!(e.contains("PLY format is ascii"), "{e}");
}

/// A Replica-layout file with optional alpha, written by hand: one quad, normals given per vertex.
fn hand_written_quad(alpha: bool, normal_of_vertex_2: [f32; 3]) -> Vec<u8> {
    let alpha_line = if alpha { "property uchar alpha\n" } else { "" };
    let mut bytes = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\n\
         property float y\nproperty float z\nproperty float nx\nproperty float ny\n\
         property float nz\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n\
         {alpha_line}element face 1\nproperty list uchar int vertex_indices\nend_header\n"
    )
    .into_bytes();
    let corners = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ];
    for (i, p) in corners.into_iter().enumerate() {
        let n = if i == 2 {
            normal_of_vertex_2
        } else {
            [0.0, 0.0, 1.0]
        };
        for c in p.into_iter().chain(n) {
            bytes.extend_from_slice(&f32::to_le_bytes(c));
        }
        bytes.extend_from_slice(&[10 * i as u8, 1, 2]);
        if alpha {
            bytes.push(77);
        }
    }
    bytes.push(4);
    for i in [0_i32, 1, 2, 3] {
        bytes.extend_from_slice(&i.to_le_bytes());
    }
    bytes
}

#[test]
fn alpha_channel_and_plain_mesh_ids() {
    let dir = tempfile::tempdir().unwrap();
    for alpha in [false, true] {
        let path = dir.path().join(format!("mesh_{alpha}.ply"));
        std::fs::write(&path, hand_written_quad(alpha, [0.0, 0.0, 1.0])).unwrap();
        let fast = load_replica_ply(&path).unwrap();
        let general = load_ply_with(
            &path,
            PlyOptions {
                fast_path: false,
                ..PlyOptions::REPLICA
            },
        )
        .unwrap();
        assert_eq!(fast, general);
        assert_eq!(
            fast.colors,
            vec![[0, 1, 2], [10, 1, 2], [20, 1, 2], [30, 1, 2]]
        );
        // mesh.ply has no object_id: instance 0 everywhere.
        assert_eq!(fast.triangle_instance_ids, vec![0, 0]);
        let quads = ReplicaQuadMesh::read_ply(&path).unwrap();
        assert_eq!(quads.quad_object_ids, vec![0]);
    }
}

#[test]
fn non_finite_file_normals_are_recomputed() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mesh.ply");
    std::fs::write(&path, hand_written_quad(false, [f32::NAN, 0.0, 1.0])).unwrap();
    // The quad lies in z = 0 and winds counter-clockwise seen from +Z: computed normal +Z.
    let mesh = load_replica_ply(&path).unwrap();
    assert_eq!(mesh.normals[2].to_array(), [0.0, 0.0, 1.0]);
    let quads = ReplicaQuadMesh::read_ply(&path).unwrap();
    assert_eq!(quads.normals[2], [0.0, 0.0, 1.0]);
}
