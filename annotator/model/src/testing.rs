//! Tiny datasets for tests and demos: the published class mapping, `objects.json`, an empty
//! `relationships.json`, `info_semantic.json` with oriented boxes and, with
//! [`write_tiny_meshes`], Replica-format meshes of the same boxes.

use std::path::{Path, PathBuf};

use schema::SchemaError;

/// The published class mapping of this source tree, `replica_ssg/data/replica_to_visual_genome.json`
/// (what the tests write into their tiny datasets).
pub const PUBLISHED_MAPPING_PATH: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../replica_ssg/data/replica_to_visual_genome.json"
);

/// The bytes of [`PUBLISHED_MAPPING_PATH`].
///
/// # Errors
/// When the file cannot be read (outside this source tree).
pub fn published_mapping_json() -> std::io::Result<Vec<u8>> {
    std::fs::read(PUBLISHED_MAPPING_PATH)
}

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

/// Width and height of [`write_tiny_sequence`]'s frames (90 degrees: `fx = fy = 32`).
pub const TINY_SEQUENCE_SIZE: (u32, u32) = (64, 48);

/// Writes a rendered sequence of scene `tiny` that FROSS can run on, with its evaluation cloud:
/// three identical frames from the origin looking along +x (`Pose::from_yaw_pitch`) at a wall
/// 2 m away (uniform depth), the table (id 1) boxed in the left half (`u` 4..28, `v` 8..40) and
/// the chair (id 3) in the right half (`u` 36..60), the relationship `table near chair` in each
/// frame; `ReplicaSSG/test_scans.txt` listing `tiny`; `2DSG/test.json` and `2DSG/rel.json`;
/// and `labels.instances.annotated.v2.ply` with one point per pixel centre on the wall (id 1
/// left of the centre column, id 3 right of it). The book (id 2) is nowhere.
///
/// # Errors
/// When a file cannot be written or the mapping read.
pub fn write_tiny_sequence(root: &Path) -> Result<(), SchemaError> {
    use glam::DVec3;
    use schema::coco::{CocoAnnotation, CocoFile, CocoImage, FrameRelationship, RelFile};
    use schema::sequence::{DepthImage, SequenceInfo, write_pose_txt};
    use schema::{DatasetLayout, FrameFile, Intrinsics, Pose, SceneList, Split};

    let layout = DatasetLayout::new(root);
    let mapping = schema::ClassMapping::read(&layout.mapping_json())?;
    let mkdir = |path: &Path| {
        std::fs::create_dir_all(path).map_err(|source| SchemaError::Write {
            path: path.to_owned(),
            source,
        })
    };
    let scene = "tiny";
    let (w, h) = TINY_SEQUENCE_SIZE;
    let frames = 3;
    mkdir(&layout.sequence_dir(scene))?;
    mkdir(&layout.two_d_sg_dir())?;
    SequenceInfo::new(Intrinsics::from_hfov(w, h, 90.0), frames).write(&layout.info_txt(scene))?;
    let depth = DepthImage::from_meters(w, h, &vec![2.0; (w * h) as usize], 1000);
    let pose = Pose::from_yaw_pitch(DVec3::ZERO, 0.0, 0.0);
    let class = |name: &str| mapping.vg_class_of(name).map_or(0, |(c, _)| c.0 as u32);
    let near = mapping.predicate_index("near").map_or(0, |p| p.0);
    let mut coco = CocoFile::default();
    let mut rel = RelFile {
        rel_categories: mapping.vg_predicates().to_vec(),
        ..RelFile::default()
    };
    for frame in 0..frames {
        depth.write_pgm(&layout.frame_file(scene, frame, FrameFile::DepthPgm))?;
        write_pose_txt(&layout.frame_file(scene, frame, FrameFile::Pose), &pose)?;
        let image = frame as u64;
        coco.images.push(CocoImage {
            id: image,
            file_name: format!("{scene}-{frame:06}.jpg"),
            width: w,
            height: h,
        });
        for (k, (name, x)) in [("table", 4), ("chair", 36)].into_iter().enumerate() {
            coco.annotations.push(CocoAnnotation {
                id: image * 2 + k as u64,
                category_id: class(name) + 1,
                iscrowd: 0,
                image_id: image,
                area: 24 * 32,
                bbox: [x, 8, 24, 32],
            });
        }
        rel.split_mut(Split::Test).insert(
            image,
            vec![FrameRelationship {
                subject: 0,
                object: 1,
                predicate_index: near,
            }],
        );
    }
    coco.categories = CocoFile::categories_of(mapping.vg_classes());
    coco.write(&layout.coco_json(Split::Test))?;
    rel.write(&layout.rel_json())?;
    SceneList::new(vec![scene.to_owned()]).write(&layout.split_file(Split::Test))?;
    let k = Intrinsics::from_hfov(w, h, 90.0);
    let mut cloud = schema::instance_cloud::InstanceCloud::default();
    for v in 0..h {
        for u in 0..w {
            let camera = k.unproject(f64::from(u) + 0.5, f64::from(v) + 0.5, 2.0);
            let id = if u < w / 2 { 1 } else { 3 };
            cloud.points.push(schema::instance_cloud::InstancePoint {
                position: pose.transform_point(camera).as_vec3(),
                color: [200, 200, 200],
                object_id: id,
            });
        }
    }
    cloud.write(&layout.instance_cloud_ply(scene))
}
