//! Malformed mesh files give clear errors (naming the file and what is wrong), never panics.
//! Every file is generated in a temporary directory by the test.

use std::path::{Path, PathBuf};

use renderer::mesh::{MeshError, ReplicaQuadMesh, load_mesh, load_obj, load_ply, load_replica_ply};

const VERTEX_PROPS: &str = "property float x\nproperty float y\nproperty float z\n\
property float nx\nproperty float ny\nproperty float nz\n\
property uchar red\nproperty uchar green\nproperty uchar blue\n";

/// A Replica-layout header with `num_vertices` vertices and `num_faces` faces.
fn replica_header(num_vertices: usize, num_faces: usize, object_id: Option<&str>) -> String {
    let id = object_id.map_or(String::new(), |t| format!("property {t} object_id\n"));
    format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {num_vertices}\n{VERTEX_PROPS}\
         element face {num_faces}\nproperty list uchar int vertex_indices\n{id}end_header\n"
    )
}

/// A 27-byte Replica vertex record.
fn vertex(p: [f32; 3]) -> Vec<u8> {
    let mut v = Vec::new();
    for c in p.into_iter().chain([0.0, 0.0, 1.0]) {
        v.extend_from_slice(&c.to_le_bytes());
    }
    v.extend_from_slice(&[200, 100, 50]);
    v
}

/// A face record: count byte, `int` indices, optional ushort id.
fn face(indices: &[i32], ushort_id: Option<u16>) -> Vec<u8> {
    let mut f = vec![u8::try_from(indices.len()).expect("short face")];
    for i in indices {
        f.extend_from_slice(&i.to_le_bytes());
    }
    if let Some(id) = ushort_id {
        f.extend_from_slice(&id.to_le_bytes());
    }
    f
}

fn unit_square_vertices() -> Vec<u8> {
    [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ]
    .into_iter()
    .flat_map(vertex)
    .collect()
}

struct Fixture {
    dir: tempfile::TempDir,
}

impl Fixture {
    fn new() -> Self {
        Self {
            dir: tempfile::tempdir().expect("temp dir"),
        }
    }

    fn write(&self, name: &str, bytes: &[u8]) -> PathBuf {
        let path = self.dir.path().join(name);
        std::fs::write(&path, bytes).expect("write fixture");
        path
    }
}

/// The error with its causes, as the command line prints it.
fn message(result: Result<impl std::fmt::Debug, MeshError>) -> String {
    schema::error::display_chain(&result.expect_err("the file is malformed"))
}

/// Asserts that the message contains `expected` and names the file.
fn assert_error(message: &str, expected: &str, path: &Path) {
    assert!(message.contains(expected), "{message:?} lacks {expected:?}");
    let name = path.file_name().expect("file name").to_string_lossy();
    assert!(message.contains(&*name), "{message:?} does not name {name}");
}

#[test]
fn empty_file() {
    let f = Fixture::new();
    let path = f.write("mesh_semantic.ply", b"");
    assert_error(
        &message(load_replica_ply(&path)),
        "file is empty (0 bytes)",
        &path,
    );
    assert_error(
        &message(ReplicaQuadMesh::read_ply(&path)),
        "file is empty",
        &path,
    );
}

#[test]
fn not_a_ply_file() {
    let f = Fixture::new();
    let path = f.write("mesh.ply", b"solid cube\nfacet normal 0 0 1\n");
    assert_error(&message(load_ply(&path)), "invalid PLY header", &path);
}

#[test]
fn bad_header_line_is_named_on_one_line() {
    let f = Fixture::new();
    // The Replica header has 16 lines; the last one is misspelled.
    let header = replica_header(4, 1, Some("ushort")).replace("end_header", "end_headr");
    assert_eq!(header.lines().count(), 16);
    let mut bytes = header.into_bytes();
    bytes.extend(unit_square_vertices());
    bytes.extend(face(&[0, 1, 2, 3], Some(1)));
    let path = f.write("mesh_semantic.ply", &bytes);
    let m = message(load_replica_ply(&path));
    assert_error(&m, "invalid PLY header: Line 16", &path);
    assert_error(&m, "(the line reads \"end_headr\")", &path);
    // Without the parser's internal state, on one line.
    assert!(!m.contains("ParseError") && !m.contains('\n'), "{m:?}");

    let path = f.write("mesh.ply", b"plx\nformat ascii 1.0\n");
    let m = message(load_ply(&path));
    assert_error(&m, "Line 1: Expected magic number 'ply'.", &path);
    assert_error(&m, "(the line reads \"plx\")", &path);
    assert!(!m.contains("ParseError") && !m.contains('\n'), "{m:?}");
}

#[test]
fn missing_file() {
    let path = Path::new("/nonexistent/dir/mesh.ply");
    let m = message(load_ply(path));
    assert_error(&m, "I/O error (open)", path);
}

#[test]
fn ascii_where_binary_little_endian_required() {
    let f = Fixture::new();
    let text = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
                property float z\nelement face 1\nproperty list uchar int vertex_indices\n\
                end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    let path = f.write("mesh.ply", text.as_bytes());
    assert_error(
        &message(load_replica_ply(&path)),
        "PLY format is ascii, but Replica meshes must be binary_little_endian",
        &path,
    );
    assert_error(
        &message(ReplicaQuadMesh::read_ply(&path)),
        "must be binary_little_endian",
        &path,
    );
    // The generic loader accepts it: one triangle, computed normal +Z, white.
    let mesh = load_ply(&path).unwrap();
    assert_eq!(mesh.triangles, vec![[0, 1, 2]]);
    assert_eq!(mesh.normals[0].to_array(), [0.0, 0.0, 1.0]);
    assert_eq!(mesh.colors[0], [255, 255, 255]);
}

#[test]
fn face_element_before_vertex() {
    let f = Fixture::new();
    let header = format!(
        "ply\nformat binary_little_endian 1.0\nelement face 1\n\
         property list uchar int vertex_indices\nelement vertex 4\n{VERTEX_PROPS}end_header\n"
    );
    let mut bytes = header.into_bytes();
    bytes.extend(face(&[0, 1, 2, 3], None));
    bytes.extend(unit_square_vertices());
    let path = f.write("mesh.ply", &bytes);
    assert_error(
        &message(load_replica_ply(&path)),
        "PLY element 'face' is declared before element 'vertex'",
        &path,
    );
}

#[test]
fn missing_face_element() {
    let f = Fixture::new();
    let header = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex 4\n{VERTEX_PROPS}end_header\n"
    );
    let mut bytes = header.into_bytes();
    bytes.extend(unit_square_vertices());
    let path = f.write("points.ply", &bytes);
    assert_error(
        &message(load_ply(&path)),
        "PLY header has no element 'face'",
        &path,
    );
}

#[test]
fn missing_position_property() {
    let f = Fixture::new();
    let text = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
                element face 1\nproperty list uchar int vertex_indices\nend_header\n\
                0 0\n1 0\n0 1\n3 0 1 2\n";
    let path = f.write("flat.ply", text.as_bytes());
    assert_error(
        &message(load_ply(&path)),
        "PLY element 'vertex' has no property 'z'",
        &path,
    );
}

#[test]
fn wrong_position_type() {
    let f = Fixture::new();
    let text = "ply\nformat ascii 1.0\nelement vertex 3\nproperty int x\nproperty float y\n\
                property float z\nelement face 1\nproperty list uchar int vertex_indices\n\
                end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    let path = f.write("int_x.ply", text.as_bytes());
    assert_error(
        &message(load_ply(&path)),
        "PLY property 'x' of element 'vertex' has type int, expected float or double",
        &path,
    );
}

#[test]
fn wrong_object_id_type() {
    let f = Fixture::new();
    let mut bytes = replica_header(4, 1, Some("float")).into_bytes();
    bytes.extend(unit_square_vertices());
    bytes.extend(face(&[0, 1, 2, 3], None));
    bytes.extend(1.0_f32.to_le_bytes());
    let path = f.write("mesh_semantic.ply", &bytes);
    assert_error(
        &message(load_replica_ply(&path)),
        "PLY property 'object_id' of element 'face' has type float, expected an integer scalar",
        &path,
    );
}

#[test]
fn wrong_index_list_type() {
    let f = Fixture::new();
    let header = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex 4\n{VERTEX_PROPS}\
         element face 1\nproperty list uchar float vertex_indices\nend_header\n"
    );
    let mut bytes = header.into_bytes();
    bytes.extend(unit_square_vertices());
    bytes.push(4);
    for i in 0..4_u8 {
        bytes.extend(f32::from(i).to_le_bytes());
    }
    let path = f.write("mesh.ply", &bytes);
    assert_error(
        &message(load_replica_ply(&path)),
        "PLY property 'vertex_indices' of element 'face' has type list uchar float, expected a list of integers",
        &path,
    );
}

#[test]
fn truncated_vertex_data() {
    let f = Fixture::new();
    let mut bytes = replica_header(4, 1, Some("ushort")).into_bytes();
    let vertices = unit_square_vertices();
    // Three full vertices and half of the fourth.
    bytes.extend(&vertices[..3 * 27 + 13]);
    let path = f.write("mesh_semantic.ply", &bytes);
    // 4 * 27 + 19 = 127 bytes needed; 3 * 27 + 13 = 94 present.
    let expected = "file is truncated: it ends inside vertex 3 of 4 (94 bytes of data after the \
                    header, 127 needed)";
    assert_error(&message(load_replica_ply(&path)), expected, &path);
    assert_error(&message(ReplicaQuadMesh::read_ply(&path)), expected, &path);
}

#[test]
fn truncated_face_data() {
    let f = Fixture::new();
    let mut bytes = replica_header(4, 2, Some("ushort")).into_bytes();
    bytes.extend(unit_square_vertices());
    bytes.extend(face(&[0, 1, 2, 3], Some(1)));
    bytes.extend(&face(&[0, 1, 2, 3], Some(2))[..10]);
    let path = f.write("mesh_semantic.ply", &bytes);
    assert_error(
        &message(load_replica_ply(&path)),
        "it ends inside face 1 of 2",
        &path,
    );
}

#[test]
fn truncated_ascii_data_general_path() {
    let f = Fixture::new();
    let text = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
                property float z\nelement face 1\nproperty list uchar int vertex_indices\n\
                end_header\n0 0 0\n1 0 0\n";
    let path = f.write("short.ply", text.as_bytes());
    assert_error(
        &message(load_ply(&path)),
        "invalid PLY data in element 'vertex'",
        &path,
    );
}

#[test]
fn index_out_of_range() {
    let f = Fixture::new();
    let mut bytes = replica_header(4, 2, Some("ushort")).into_bytes();
    bytes.extend(unit_square_vertices());
    bytes.extend(face(&[0, 1, 2, 3], Some(1)));
    bytes.extend(face(&[0, 1, 4, 3], Some(1)));
    let path = f.write("mesh_semantic.ply", &bytes);
    let expected = "face 1 corner 2 refers to vertex 4, but there are only 4 vertices";
    assert_error(&message(load_replica_ply(&path)), expected, &path);
    assert_error(&message(ReplicaQuadMesh::read_ply(&path)), expected, &path);
}

#[test]
fn negative_index() {
    let f = Fixture::new();
    let mut bytes = replica_header(4, 1, None).into_bytes();
    bytes.extend(unit_square_vertices());
    bytes.extend(face(&[0, -1, 2, 3], None));
    let path = f.write("mesh.ply", &bytes);
    assert_error(
        &message(load_replica_ply(&path)),
        "face 0 corner 1 refers to vertex -1, but there are only 4 vertices",
        &path,
    );
    // Same through the general path (a triangle makes the fast path give up).
    let mut bytes = replica_header(4, 1, None).into_bytes();
    bytes.extend(unit_square_vertices());
    bytes.extend(face(&[0, 2, -7], None));
    let path = f.write("tri.ply", &bytes);
    assert_error(
        &message(load_ply(&path)),
        "face 0 corner 2 refers to vertex -7, but there are only 4 vertices",
        &path,
    );
}

#[test]
fn nan_position() {
    let f = Fixture::new();
    let mut bytes = replica_header(4, 1, None).into_bytes();
    let mut vertices = unit_square_vertices();
    vertices[2 * 27 + 4..2 * 27 + 8].copy_from_slice(&f32::NAN.to_le_bytes());
    bytes.extend(vertices);
    bytes.extend(face(&[0, 1, 2, 3], None));
    let path = f.write("mesh.ply", &bytes);
    assert_error(
        &message(load_replica_ply(&path)),
        "vertex 2 has a non-finite position [1.0, NaN, 0.0]",
        &path,
    );
}

#[test]
fn infinite_position_general_path() {
    let f = Fixture::new();
    // 1e300 does not fit in f32: it becomes +inf and must be reported, not rendered.
    let text = "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\n\
                property double z\nelement face 1\nproperty list uchar int vertex_indices\n\
                end_header\n0 0 0\n1e300 0 0\n0 1 0\n3 0 1 2\n";
    let path = f.write("huge.ply", text.as_bytes());
    assert_error(
        &message(load_ply(&path)),
        "vertex 1 has a non-finite position [inf, 0.0, 0.0]",
        &path,
    );
}

#[test]
fn triangle_where_quads_required() {
    let f = Fixture::new();
    let mut bytes = replica_header(4, 2, Some("ushort")).into_bytes();
    bytes.extend(unit_square_vertices());
    bytes.extend(face(&[0, 1, 2, 3], Some(1)));
    bytes.extend(face(&[0, 1, 2], Some(1)));
    let path = f.write("mesh_semantic.ply", &bytes);
    assert_error(
        &message(ReplicaQuadMesh::read_ply(&path)),
        "face 1 has 3 vertices, expected 4 (a quad)",
        &path,
    );
    // The triangle loader fans instead: quad 0 -> 2 triangles, triangle 1 -> 1.
    let mesh = load_replica_ply(&path).unwrap();
    assert_eq!(mesh.triangles, vec![[0, 1, 2], [0, 2, 3], [0, 1, 2]]);
    assert_eq!(mesh.triangle_source_faces, vec![0, 0, 1]);
    assert_eq!(mesh.num_source_faces, 2);
}

#[test]
fn face_with_two_vertices() {
    let f = Fixture::new();
    let mut bytes = replica_header(4, 1, None).into_bytes();
    bytes.extend(unit_square_vertices());
    bytes.extend(face(&[0, 1], None));
    let path = f.write("mesh.ply", &bytes);
    assert_error(
        &message(load_replica_ply(&path)),
        "face 0 has 2 vertices, expected at least 3",
        &path,
    );
}

#[test]
fn object_id_too_large_for_quad_mesh() {
    let f = Fixture::new();
    let mut bytes = replica_header(4, 1, Some("int")).into_bytes();
    bytes.extend(unit_square_vertices());
    bytes.extend(face(&[0, 1, 2, 3], None));
    bytes.extend(70_000_i32.to_le_bytes());
    let path = f.write("mesh_semantic.ply", &bytes);
    assert_error(
        &message(ReplicaQuadMesh::read_ply(&path)),
        "face 0 has object_id 70000, expected 0..=65535",
        &path,
    );
    // The triangle mesh has 32-bit ids and keeps it.
    assert_eq!(
        load_replica_ply(&path).unwrap().triangle_instance_ids,
        vec![70_000, 70_000]
    );
    // A negative int id is rejected by both.
    let mut bytes = replica_header(4, 1, Some("int")).into_bytes();
    bytes.extend(unit_square_vertices());
    bytes.extend(face(&[0, 1, 2, 3], None));
    bytes.extend((-2_i32).to_le_bytes());
    let path = f.write("negative.ply", &bytes);
    assert_error(
        &message(load_replica_ply(&path)),
        "face 0 has object_id -2",
        &path,
    );
}

#[test]
fn unsupported_extension() {
    let f = Fixture::new();
    let path = f.write("mesh.stl", b"solid");
    assert_error(
        &message(load_mesh(&path)),
        "unsupported mesh file extension \"stl\"",
        &path,
    );
}

#[test]
fn gltf_malformed_json() {
    let f = Fixture::new();
    let path = f.write(
        "scene.gltf",
        b"{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [",
    );
    assert_error(&message(load_mesh(&path)), "cannot import glTF", &path);
}

#[test]
fn gltf_bad_instance_id_extras() {
    let f = Fixture::new();
    let json = r#"{"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "scene": 0,
        "nodes": [{"extras": {"instance_id": -3}}]}"#;
    let path = f.write("scene.gltf", json.as_bytes());
    assert_error(
        &message(load_mesh(&path)),
        "glTF node 0: extras.instance_id is -3, expected an unsigned 32-bit integer",
        &path,
    );
}

#[test]
fn gltf_missing_buffer_file() {
    let f = Fixture::new();
    let json = r#"{"asset": {"version": "2.0"},
        "buffers": [{"uri": "missing.bin", "byteLength": 36}]}"#;
    let path = f.write("scene.gltf", json.as_bytes());
    assert_error(&message(load_mesh(&path)), "cannot import glTF", &path);
}

#[test]
fn obj_malformed_sidecar() {
    let f = Fixture::new();
    let path = f.write("room.obj", b"o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    f.write("room.obj.instances.json", br#"{"a": "three"}"#);
    let m = message(load_mesh(&path));
    assert!(m.contains("invalid OBJ instance sidecar"), "{m}");
    assert!(m.contains("line 1 column"), "{m}");
    assert!(m.contains("room.obj.instances.json"), "{m}");
}

#[test]
fn obj_face_index_out_of_range() {
    let f = Fixture::new();
    let path = f.write("room.obj", b"o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
    assert_error(
        &message(load_mesh(&path)),
        "line 5: vertex index 9 is out of range: 3 can be referred to there",
        &path,
    );
}

/// The `obj` fuzz target's crash (fuzz/README.md): tobj multiplied a texture coordinate index
/// that a relative `-201` had wrapped to nearly `usize::MAX` (a panic with debug assertions, a
/// wrong texture coordinate without). Every index is now checked before tobj sees it: the
/// expected counts are those of the file (3 vertices and 1 texture coordinate).
#[test]
fn obj_indices_before_the_first_or_past_the_last_element_are_errors() {
    let f = Fixture::new();
    let cases: [(&[u8], &str); 5] = [
        (
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/-201 2/1 3/1\n",
            "line 5: texture coordinate index -201 is out of range: 1 can be referred to",
        ),
        (
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/9223372036854775807 2/1 3/1\n",
            "line 5: texture coordinate index 9223372036854775807 is out of range",
        ),
        (
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//-2\n",
            "line 5: normal index -2 is out of range: 1 can be referred to",
        ),
        (
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n",
            "line 4: vertex index 0 is out of range",
        ),
        // A relative index counts only what was read before its line.
        (
            b"v 0 0 0\nv 1 0 0\nf -1 -2 -3\nv 0 1 0\n",
            "line 3: vertex index -3 is out of range: 2 can be referred to",
        ),
    ];
    for (i, (bytes, expected)) in cases.iter().enumerate() {
        let path = f.write(&format!("case{i}.obj"), bytes);
        assert_error(&message(load_obj(&path)), expected, &path);
    }
    // The fuzzer's own input, byte for byte.
    let path = f.write(
        "crash.obj",
        b"v%# 0 0\nf 1/-201 1 0\nv 0 1 0\nf 1 2 3 411\nvt  0 1\nf\nf 10\nv 1 1 00 \n>v0\r/-2v!0\x0001",
    );
    assert!(message(load_obj(&path)).contains("crash.obj"));
    // Relative indices within range load as their absolute equivalents.
    let relative = f.write(
        "relative.obj",
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf -3/-3 -2/-2 -1/-1\n",
    );
    let absolute = f.write(
        "absolute.obj",
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n",
    );
    let (a, b) = (
        load_obj(&relative).expect("relative indices"),
        load_obj(&absolute).expect("absolute indices"),
    );
    assert_eq!(a.positions, b.positions);
    assert_eq!(a.triangles, b.triangles);
}

/// xorshift64*, a tiny deterministic generator for the mutation test.
struct XorShift(u64);

impl XorShift {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
}

/// Loads `path` with every PLY entry point; each must return (Ok or an error naming the file),
/// never panic.
fn load_all_ways(path: &Path) {
    let name = path
        .file_name()
        .expect("test files have names")
        .to_string_lossy()
        .into_owned();
    let results = [
        load_replica_ply(path).map(|_| ()),
        load_ply(path).map(|_| ()),
        ReplicaQuadMesh::read_ply(path).map(|_| ()),
    ];
    for r in results {
        if let Err(e) = r {
            let m = e.to_string();
            assert!(m.contains(&name), "{m:?} does not name the file");
        }
    }
}

#[test]
fn every_prefix_and_random_mutations_are_handled_without_panic() {
    let f = Fixture::new();
    let mut bytes = replica_header(4, 2, Some("ushort")).into_bytes();
    bytes.extend(unit_square_vertices());
    bytes.extend(face(&[0, 1, 2, 3], Some(1)));
    bytes.extend(face(&[3, 2, 1, 0], Some(2)));
    let path = f.dir.path().join("mutated.ply");
    for len in 0..=bytes.len() {
        std::fs::write(&path, &bytes[..len]).unwrap();
        load_all_ways(&path);
    }
    let mut rng = XorShift(0x9e37_79b9_7f4a_7c15);
    for _ in 0..1000 {
        let mut mutated = bytes.clone();
        for _ in 0..=(rng.next() % 3) {
            let at = (rng.next() % mutated.len() as u64) as usize;
            mutated[at] = (rng.next() & 0xff) as u8;
        }
        std::fs::write(&path, &mutated).unwrap();
        load_all_ways(&path);
    }
}

/// Found by the `never_panic::gltf` property test: gltf-json's validation indexed `accessors`
/// with the POSITION index before checking it, and panicked (index out of bounds) on a file
/// without accessors. Now the validation error it is, naming the file.
#[test]
fn gltf_position_accessor_past_the_accessors_is_an_error() {
    let f = Fixture::new();
    for (name, json) in [
        (
            "no_accessors.gltf",
            r#"{"asset":{"version":"2.0"},"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}]}"#,
        ),
        (
            "one_accessor.gltf",
            r#"{"asset":{"version":"2.0"},"accessors":[{"componentType":5126,"count":0,"type":"VEC3","min":[0,0,0],"max":[0,0,0]}],
               "meshes":[{"primitives":[{"attributes":{"POSITION":0}},{"attributes":{"POSITION":3}}]}]}"#,
        ),
    ] {
        let path = f.write(name, json.as_bytes());
        let text = message(renderer::mesh::load_gltf(&path));
        assert_error(&text, "meshes", &path);
        assert!(text.contains("POSITION"), "{text}");
    }
}

/// Found by the `gltf` fuzz target: an accessor of another element type than its attribute
/// takes (a VEC4 POSITION, FLOAT indices) tripped the gltf crate's reader assertions (a panic
/// in debug builds, a misread in release). Now an error naming the accessor.
#[test]
fn gltf_accessor_of_the_wrong_element_type_is_an_error() {
    let f = Fixture::new();
    let file = |position_type: &str, index_type: u32| {
        format!(
            r#"{{"asset": {{"version": "2.0"}}, "buffers": [{{"byteLength": 44, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAABAAIAAAA="}}],
            "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 36}}, {{"buffer": 0, "byteOffset": 36, "byteLength": 6}}],
            "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "{position_type}", "min": [0, 0, 0], "max": [1, 1, 0]}},
                          {{"bufferView": 1, "componentType": {index_type}, "count": 3, "type": "SCALAR"}}],
            "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1}}]}}],
            "nodes": [{{"mesh": 0}}], "scenes": [{{"nodes": [0]}}], "scene": 0}}"#
        )
    };
    // The fuzz crash (its index 63 made 1): a VEC4 POSITION accessor.
    let path = f.write("vec4.gltf", file("VEC4", 5123).as_bytes());
    assert_error(
        &message(renderer::mesh::load_gltf(&path)),
        "the Positions accessor 0 is Vec4 of F32, expected Vec3 of F32",
        &path,
    );
    let path = f.write("float_indices.gltf", file("VEC3", 5126).as_bytes());
    assert_error(
        &message(renderer::mesh::load_gltf(&path)),
        "the indices accessor 1 is Scalar of F32",
        &path,
    );
    // The same file with the right types loads.
    let path = f.write("ok.gltf", file("VEC3", 5123).as_bytes());
    assert_eq!(
        renderer::mesh::load_gltf(&path)
            .expect("valid")
            .positions
            .len(),
        3
    );
}

/// The `gltf` fuzz target's second crash (fuzz/README.md): a POSITION accessor of count 0
/// underflowed the gltf crate's end-of-data computation. Counts of 0, and elements reaching past
/// their buffer view (3 VEC3 of f32 = 36 bytes in a 24-byte view), are errors naming the
/// accessor and the view.
#[test]
fn gltf_accessor_outside_its_buffer_view_is_an_error() {
    let f = Fixture::new();
    let file = |count: u32, view_length: u32| {
        format!(
            r#"{{"asset": {{"version": "2.0"}}, "buffers": [{{"byteLength": 44, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAABAAIAAAA="}}],
            "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": {view_length}}}, {{"buffer": 0, "byteOffset": 36, "byteLength": 6}}],
            "accessors": [{{"bufferView": 0, "componentType": 5126, "count": {count}, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}},
                          {{"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}}],
            "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1}}]}}],
            "nodes": [{{"mesh": 0}}], "scenes": [{{"nodes": [0]}}], "scene": 0}}"#
        )
    };
    let path = f.write("count0.gltf", file(0, 36).as_bytes());
    assert_error(
        &message(renderer::mesh::load_gltf(&path)),
        "accessor 0 has count 0, expected at least 1",
        &path,
    );
    let path = f.write("short_view.gltf", file(3, 24).as_bytes());
    assert_error(
        &message(renderer::mesh::load_gltf(&path)),
        "accessor 0 (3 elements of 12 bytes, stride 12, offset 0) does not fit its buffer view 0 of 24 bytes",
        &path,
    );
    let path = f.write("ok.gltf", file(3, 36).as_bytes());
    assert_eq!(
        renderer::mesh::load_gltf(&path)
            .expect("valid")
            .positions
            .len(),
        3
    );
}

/// Issue 9, item 6: the mesh and PTex loaders never panic on arbitrary bytes. Inputs are a
/// valid file with random bytes spliced in (so the parsers get past the magic and the header)
/// or plain random bytes; the loaders return `Ok` or `Err`, and an `Err` names the file.
mod never_panic {
    use std::path::Path;

    use proptest::prelude::*;
    use renderer::mesh::{PlyOptions, ReplicaQuadMesh, load_gltf, load_obj, load_ply_with};
    use renderer::ptex::{PtexAtlas, PtexParameters, parse_sorted_faces};

    const ASCII_PLY: &str = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n\
        property float y\nproperty float z\nproperty uchar red\nproperty uchar green\n\
        property uchar blue\nelement face 1\nproperty list uchar int vertex_indices\n\
        end_header\n0 0 0 255 0 0\n1 0 0 0 255 0\n0 1 0 0 0 255\n3 0 1 2\n";
    const OBJ: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\n";
    const GLTF: &str = r#"{"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
        "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
        "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3",
        "min":[0,0,0],"max":[1,1,0]}],"bufferViews":[{"buffer":0,"byteLength":36}],
        "buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}]}"#;
    const PARAMETERS: &str = r#"{"splitSize": 0.0, "tileSize": 8, "atlasSize": 64}"#;

    /// `base` with `bytes` written over it at `at` (and past its end when longer).
    fn spliced(base: &[u8], at: usize, bytes: &[u8]) -> Vec<u8> {
        let mut out = base.to_vec();
        let at = at % (base.len() + 1);
        for (i, &b) in bytes.iter().enumerate() {
            match out.get_mut(at + i) {
                Some(slot) => *slot = b,
                None => out.push(b),
            }
        }
        out
    }

    fn input(base: &'static str) -> impl Strategy<Value = Vec<u8>> {
        prop_oneof![
            (any::<usize>(), prop::collection::vec(any::<u8>(), 1..12))
                .prop_map(move |(at, bytes)| spliced(base.as_bytes(), at, &bytes)),
            (any::<usize>(), "[0-9 .\\-e]{1,6}").prop_map(move |(at, text)| spliced(
                base.as_bytes(),
                at,
                text.as_bytes()
            )),
            any::<usize>().prop_map(move |n| base.as_bytes()[..n % base.len()].to_vec()),
            prop::collection::vec(any::<u8>(), 0..256),
        ]
    }

    fn file(name: &str, bytes: &[u8]) -> (tempfile::TempDir, std::path::PathBuf) {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).expect("write");
        (dir, path)
    }

    fn names_the_file<T, E: std::fmt::Display>(result: Result<T, E>, path: &Path) -> bool {
        result
            .err()
            .is_none_or(|e| e.to_string().contains(&path.display().to_string()))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        #[test]
        fn ply(bytes in input(ASCII_PLY), fast_path in any::<bool>()) {
            let (_dir, path) = file("mesh.ply", &bytes);
            let options = PlyOptions { require_binary_little_endian: false, fast_path };
            let _ = load_ply_with(&path, options);
            let _ = ReplicaQuadMesh::read_ply_with(&path, options);
        }

        #[test]
        fn obj(bytes in input(OBJ)) {
            let (_dir, path) = file("mesh.obj", &bytes);
            prop_assert!(names_the_file(load_obj(&path), &path));
        }

        #[test]
        fn gltf(bytes in input(GLTF), binary in any::<bool>()) {
            let name = if binary { "mesh.glb" } else { "mesh.gltf" };
            let (_dir, path) = file(name, &bytes);
            prop_assert!(names_the_file(load_gltf(&path), &path));
        }

        #[test]
        fn ptex_parameters(bytes in input(PARAMETERS)) {
            if let Ok(text) = std::str::from_utf8(&bytes) {
                let path = Path::new("parameters.json");
                prop_assert!(names_the_file(PtexParameters::parse(text, path), path));
            }
        }

        #[test]
        fn ptex_sorted_faces(bytes in prop::collection::vec(any::<u8>(), 0..256)) {
            let path = Path::new("sorted_faces.bin");
            prop_assert!(names_the_file(parse_sorted_faces(&bytes, path), path));
        }

        #[test]
        fn ptex_atlas(bytes in input("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 2 +X 2\n\x02\x02\x00\x02")) {
            let (_dir, path) = file("0-color-ptex.hdr", &bytes);
            prop_assert!(names_the_file(PtexAtlas::read(&path), &path));
        }
    }
}
