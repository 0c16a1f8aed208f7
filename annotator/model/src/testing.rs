//! Tiny datasets for tests and demos: the published class mapping, `objects.json`, an empty
//! `relationships.json`, `info_semantic.json` with oriented boxes and, with
//! [`write_tiny_meshes`], Replica-format meshes of the same boxes.

use std::path::{Path, PathBuf};

use schema::SchemaError;

/// Writes a tiny dataset (two scenes) into `root`, for tests and the demo: the published class
/// mapping, `objects.json`, an empty `relationships.json`, `info_semantic.json` with boxes.
///
/// # Errors
/// When a file cannot be written.
pub fn write_tiny_dataset(root: &Path, mapping_json: &[u8]) -> Result<(), SchemaError> {
    let ssg = root.join("ReplicaSSG");
    let write = |path: PathBuf, bytes: &[u8]| {
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(|source| SchemaError::Write {
                path: path.clone(),
                source,
            })?;
        }
        schema::io::write_atomic(&path, bytes)
    };
    write(ssg.join("replica_to_visual_genome.json"), mapping_json)?;
    // Scene "tiny": 0 void, 1 table, 2 book on it, 3 chair beside it, 4 wall (no VG class).
    let objects = r#"{"scans": [{"scan": "tiny", "objects": [
        {"label": "unknown", "id": "0"}, {"label": "table", "id": "1"}, {"label": "book", "id": "2"},
        {"label": "chair", "id": "3"}, {"label": "bathtub", "id": "4"}]},
        {"scan": "other", "objects": [{"label": "unknown", "id": "0"}, {"label": "table", "id": "1"}]}]}"#;
    write(ssg.join("objects.json"), objects.as_bytes())?;
    write(
        ssg.join("relationships.json"),
        br#"{"scans": [{"scan": "other", "relationships": []}]}"#,
    )?;
    let info = r#"{"classes": [{"id": 1, "name": "table"}, {"id": 2, "name": "book"}, {"id": 3, "name": "chair"}, {"id": 4, "name": "bathtub"}],
      "objects": [
        {"id": 1, "class_id": 1, "class_name": "table", "oriented_bbox": {"abb": {"center": [0.6, 0.4, 0.375], "sizes": [1.2, 0.8, 0.75]}, "orientation": {"rotation": [0, 0, 0, 1], "translation": [0, 0, 0]}}},
        {"id": 2, "class_id": 2, "class_name": "book", "oriented_bbox": {"abb": {"center": [0.54, 0.34, 0.81], "sizes": [0.08, 0.08, 0.1]}, "orientation": {"rotation": [0, 0, 0, 1], "translation": [0, 0, 0]}}},
        {"id": 3, "class_id": 3, "class_name": "chair", "oriented_bbox": {"abb": {"center": [1.55, 0.25, 0.45], "sizes": [0.5, 0.5, 0.9]}, "orientation": {"rotation": [0, 0, 0, 1], "translation": [0, 0, 0]}}},
        {"id": 4, "class_id": 4, "class_name": "bathtub", "oriented_bbox": {"abb": {"center": [5, 5, 0.3], "sizes": [1.5, 0.7, 0.6]}, "orientation": {"rotation": [0, 0, 0, 1], "translation": [0, 0, 0]}}}
      ],
      "id_to_label": [0, 1, 2, 3, 4]}"#;
    for scene in ["tiny", "other"] {
        write(
            root.join("data")
                .join(scene)
                .join("habitat")
                .join("info_semantic.json"),
            info.as_bytes(),
        )?;
    }
    Ok(())
}

/// One box of the tiny scene: (instance id, min corner, max corner, colour).
pub type TinyBox = (u16, [f32; 3], [f32; 3], [u8; 3]);

/// The boxes of the tiny scene. Id 0 is the floor.
pub const TINY_BOXES: [TinyBox; 5] = [
    (0, [-1.0, -1.0, -0.02], [3.0, 2.0, 0.0], [90, 90, 90]),
    (1, [0.0, 0.0, 0.0], [1.2, 0.8, 0.75], [150, 100, 50]),
    (2, [0.5, 0.3, 0.76], [0.58, 0.38, 0.86], [220, 40, 40]),
    (3, [1.3, 0.0, 0.0], [1.8, 0.5, 0.9], [40, 80, 220]),
    (4, [4.25, 4.65, 0.0], [5.75, 5.35, 0.6], [240, 240, 240]),
];

/// Writes `data/<scene>/mesh.ply` and `data/<scene>/habitat/mesh_semantic.ply` for
/// [`TINY_BOXES`] (one quad per box face, outward normals, one colour per box).
///
/// # Errors
/// When a file cannot be written.
pub fn write_tiny_meshes(root: &Path, scene: &str) -> Result<(), String> {
    let mut mesh = renderer::mesh::ReplicaQuadMesh::default();
    for (id, min, max, color) in TINY_BOXES {
        let corner = |i: usize| {
            [
                if i & 1 == 0 { min[0] } else { max[0] },
                if i & 2 == 0 { min[1] } else { max[1] },
                if i & 4 == 0 { min[2] } else { max[2] },
            ]
        };
        // Faces as corner indices, counter-clockwise seen from outside, with their normals.
        let faces: [([usize; 4], [f32; 3]); 6] = [
            ([0, 2, 6, 4], [-1.0, 0.0, 0.0]),
            ([1, 5, 7, 3], [1.0, 0.0, 0.0]),
            ([0, 4, 5, 1], [0.0, -1.0, 0.0]),
            ([2, 3, 7, 6], [0.0, 1.0, 0.0]),
            ([0, 1, 3, 2], [0.0, 0.0, -1.0]),
            ([4, 6, 7, 5], [0.0, 0.0, 1.0]),
        ];
        for (corners, normal) in faces {
            let base = u32::try_from(mesh.positions.len()).map_err(|e| e.to_string())?;
            for c in corners {
                mesh.positions.push(corner(c));
                mesh.normals.push(normal);
                mesh.colors.push(color);
            }
            mesh.quads.push([base, base + 1, base + 2, base + 3]);
            mesh.quad_object_ids.push(id);
        }
    }
    let dir = root.join("data").join(scene);
    std::fs::create_dir_all(dir.join("habitat")).map_err(|e| e.to_string())?;
    mesh.write_mesh_ply(&dir.join("mesh.ply"))
        .map_err(|e| e.to_string())?;
    mesh.write_semantic_ply(&dir.join("habitat").join("mesh_semantic.ply"))
        .map_err(|e| e.to_string())
}
