//! glTF (two nodes, extras, transforms) and OBJ (two objects, sidecar) loading.

use renderer::mesh::{load_gltf, load_mesh, load_obj, obj_sidecar_path};

/// One triangle (0,0,0), (1,0,0), (0,1,0) as f32 positions, then u16 indices 0 1 2 (+ padding).
fn triangle_buffer() -> Vec<u8> {
    let mut b = Vec::new();
    for v in [0.0_f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    for i in [0_u16, 1, 2, 0] {
        b.extend_from_slice(&i.to_le_bytes());
    }
    b
}

const SCENE_GLTF: &str = r#"{
  "asset": {"version": "2.0"},
  "scene": 0,
  "scenes": [{"nodes": [0, 1]}],
  "nodes": [
    {"mesh": 0, "translation": [10, 0, 0], "extras": {"instance_id": 7}},
    {"scale": [2, 2, 2], "children": [2], "extras": {"instance_id": 9, "label": "lamp"}},
    {"mesh": 0, "translation": [0, 0, 1]}
  ],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
  "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.25, 1.0, 1.0]}}],
  "buffers": [{"uri": "scene.bin", "byteLength": 44}],
  "bufferViews": [
    {"buffer": 0, "byteOffset": 0, "byteLength": 36},
    {"buffer": 0, "byteOffset": 36, "byteLength": 6}
  ],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
     "min": [0, 0, 0], "max": [1, 1, 0]},
    {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}
  ]
}"#;

#[test]
fn gltf_two_nodes_with_extras_and_transforms() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("scene.bin"), triangle_buffer()).unwrap();
    let path = dir.path().join("scene.gltf");
    std::fs::write(&path, SCENE_GLTF).unwrap();
    for mesh in [load_gltf(&path).unwrap(), load_mesh(&path).unwrap()] {
        assert_eq!(mesh.num_triangles(), 2);
        assert_eq!(mesh.triangles, vec![[0, 1, 2], [3, 4, 5]]);
        // Node 0: translated by +10 x, id 7. Node 2: child of the scale-2 node 1, translated by
        // +1 z before scaling, so z = 2; no extras of its own, so it inherits 9.
        let positions: Vec<[f32; 3]> = mesh.positions.iter().map(glam::Vec3::to_array).collect();
        assert_eq!(
            positions,
            vec![
                [10.0, 0.0, 0.0],
                [11.0, 0.0, 0.0],
                [10.0, 1.0, 0.0],
                [0.0, 0.0, 2.0],
                [2.0, 0.0, 2.0],
                [0.0, 2.0, 2.0],
            ]
        );
        assert_eq!(mesh.triangle_instance_ids, vec![7, 9]);
        assert_eq!(mesh.triangle_source_faces, vec![0, 1]);
        assert_eq!(mesh.num_source_faces, 2);
        // No NORMAL attribute: computed, the triangle faces +Z.
        assert!(mesh.normals.iter().all(|n| n.to_array() == [0.0, 0.0, 1.0]));
        // Base colour factor (0.5, 0.25, 1.0) linear -> sRGB bytes (188, 137, 255), computed with
        // the sRGB transfer function in python: round(255 * (1.055 * c^(1/2.4) - 0.055)).
        assert!(mesh.colors.iter().all(|&c| c == [188, 137, 255]));
        assert_eq!(mesh.instance_ids(), vec![7, 9]);
    }
}

const ROOM_OBJ: &str = "# two objects
o chair
v 0 0 0
v 1 0 0
v 0 1 0
f 1 2 3
o table
v 0 0 1
v 2 0 1
v 2 2 1
v 0 2 1
f 4 5 6 7
";

#[test]
fn obj_two_objects_with_sidecar() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("room.obj");
    std::fs::write(&path, ROOM_OBJ).unwrap();
    let sidecar = obj_sidecar_path(&path);
    assert_eq!(sidecar, dir.path().join("room.obj.instances.json"));
    std::fs::write(&sidecar, r#"{"table": 8, "chair": 3, "unused": 99}"#).unwrap();

    let mesh = load_mesh(&path).unwrap();
    // chair: 1 triangle; table: quad fanned into (v0, v1, v2), (v0, v2, v3).
    assert_eq!(mesh.triangles, vec![[0, 1, 2], [3, 4, 5], [3, 5, 6]]);
    assert_eq!(mesh.triangle_instance_ids, vec![3, 8, 8]);
    assert_eq!(mesh.triangle_source_faces, vec![0, 1, 1]);
    assert_eq!(mesh.num_source_faces, 2);
    assert_eq!(mesh.positions[6].to_array(), [0.0, 2.0, 1.0]);
    assert!(mesh.normals.iter().all(|n| n.to_array() == [0.0, 0.0, 1.0]));
    assert!(mesh.colors.iter().all(|&c| c == [255, 255, 255]));
    // The table's centroid is the mean of its four corners.
    let (centroids, ids) = mesh.source_face_centroids();
    assert_eq!(centroids[1].to_array(), [1.0, 1.0, 1.0]);
    assert_eq!(ids, vec![3, 8]);

    // Without the sidecar: 1, 2 in file order.
    std::fs::remove_file(&sidecar).unwrap();
    let mesh = load_obj(&path).unwrap();
    assert_eq!(mesh.triangle_instance_ids, vec![1, 2, 2]);
}

#[test]
fn obj_groups_and_vertex_colours() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("groups.obj");
    // Vertex colours 0..1 become bytes: 1.0 -> 255, 0.5 -> 128 (round(127.5)), 0 -> 0.
    let obj = "g left\nv 0 0 0 1 0.5 0\nv 1 0 0 1 0.5 0\nv 0 1 0 1 0.5 0\nf 1 2 3\n\
               g right\nv 5 0 0 0 0 1\nv 6 0 0 0 0 1\nv 5 1 0 0 0 1\nf 4 5 6\n";
    std::fs::write(&path, obj).unwrap();
    std::fs::write(obj_sidecar_path(&path), r#"{"right": 12}"#).unwrap();
    let mesh = load_obj(&path).unwrap();
    // "left" is not in the sidecar: void (0).
    assert_eq!(mesh.triangle_instance_ids, vec![0, 12]);
    assert_eq!(mesh.colors[0], [255, 128, 0]);
    assert_eq!(mesh.colors[3], [0, 0, 255]);
}

/// Packs JSON and a binary buffer into a GLB container (glTF 2.0 spec, "Binary glTF Layout").
fn glb(json: &str, bin: &[u8]) -> Vec<u8> {
    let mut json = json.as_bytes().to_vec();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let mut bin = bin.to_vec();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2_u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

#[test]
fn glb_with_embedded_buffer_and_mirroring_node() {
    // The same triangle; the node mirrors x (scale -1), so the winding is flipped back to CCW.
    let json = r#"{
      "asset": {"version": "2.0"},
      "scenes": [{"nodes": [0]}],
      "nodes": [{"mesh": 0, "scale": [-1, 1, 1], "extras": {"instance_id": 4}}],
      "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
      "buffers": [{"byteLength": 44}],
      "bufferViews": [
        {"buffer": 0, "byteOffset": 0, "byteLength": 36},
        {"buffer": 0, "byteOffset": 36, "byteLength": 6}
      ],
      "accessors": [
        {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
         "min": [0, 0, 0], "max": [1, 1, 0]},
        {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}
      ]
    }"#;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mirrored.glb");
    std::fs::write(&path, glb(json, &triangle_buffer())).unwrap();
    let mesh = load_mesh(&path).unwrap();
    assert_eq!(mesh.positions[1].to_array(), [-1.0, 0.0, 0.0]);
    // (0,0,0), (-1,0,0), (0,1,0) is clockwise from +Z; swapped to (0, 2, 1) it is CCW again,
    // and the computed normal points to +Z.
    assert_eq!(mesh.triangles, vec![[0, 2, 1]]);
    assert!(mesh.normals.iter().all(|n| n.to_array() == [0.0, 0.0, 1.0]));
    assert_eq!(mesh.triangle_instance_ids, vec![4]);
    // No material: white.
    assert_eq!(mesh.colors[0], [255, 255, 255]);
}
