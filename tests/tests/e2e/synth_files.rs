//! `replica-ssg synth`: every file of the scene folder and of `ReplicaSSG/` has the layout of
//! docs/replica-format.md and docs/replicassg-formats.md.

use crate::synth_common;

use synth_common::{VERTEX_PROPERTIES, read_json, read_ply, replica_class_names, synth};

#[test]
fn ply_headers_are_exactly_replicas() {
    let dir = tempfile::tempdir().unwrap();
    synth(dir.path(), "room_synth", 3);
    let scene = dir.path().join("data/room_synth");
    let mesh = read_ply(&scene.join("mesh.ply"), false);
    let semantic = read_ply(&scene.join("habitat/mesh_semantic.ply"), true);
    let expected_mesh = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\n{VERTEX_PROPERTIES}element face {}\n\
         property list uchar int vertex_indices\nend_header\n",
        mesh.positions.len(),
        mesh.quads.len()
    );
    assert_eq!(mesh.header, expected_mesh);
    let expected_semantic = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\n{VERTEX_PROPERTIES}element face {}\n\
         property list uchar int vertex_indices\nproperty ushort object_id\nend_header\n",
        semantic.positions.len(),
        semantic.quads.len()
    );
    assert_eq!(semantic.header, expected_semantic);
    // Small scale: a few thousand quads at most tens of thousands (CI renders it on a CPU).
    assert!(
        mesh.quads.len() > 2_000 && mesh.quads.len() < 40_000,
        "{} quads",
        mesh.quads.len()
    );
    // Same geometry in both files.
    assert_eq!(mesh.positions, semantic.positions);
    assert_eq!(mesh.quads, semantic.quads);
    // Unit normals, indices in range, non-degenerate quads.
    for n in &mesh.normals {
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        assert!((len - 1.0).abs() < 1e-4, "normal {n:?}");
    }
    for q in &mesh.quads {
        assert!(q.iter().all(|&v| (v as usize) < mesh.positions.len()));
        let mut sorted = *q;
        sorted.sort_unstable();
        assert!(
            sorted.windows(2).all(|w| w[0] != w[1]),
            "degenerate quad {q:?}"
        );
    }
    // The vertex colours vary (shading), and differ between the two files (class colours).
    let distinct: std::collections::BTreeSet<[u8; 3]> = mesh.colors.iter().copied().collect();
    assert!(
        distinct.len() > 100,
        "{} distinct vertex colours",
        distinct.len()
    );
    assert_ne!(mesh.colors, semantic.colors);
}

#[test]
fn quads_are_counter_clockwise_seen_from_their_normals() {
    let dir = tempfile::tempdir().unwrap();
    synth(dir.path(), "winding", 5);
    let mesh = read_ply(&dir.path().join("data/winding/mesh.ply"), false);
    let sub = |a: [f32; 3], b: [f32; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let cross = |a: [f32; 3], b: [f32; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    for q in &mesh.quads {
        let p: Vec<[f32; 3]> = q.iter().map(|&v| mesh.positions[v as usize]).collect();
        // Triangles (v0, v1, v2) and (v0, v2, v3): the split habitat uses.
        for (a, b, c) in [(0, 1, 2), (0, 2, 3)] {
            let face_normal = cross(sub(p[b], p[a]), sub(p[c], p[a]));
            let n = mesh.normals[q[a] as usize];
            let dot = face_normal[0] * n[0] + face_normal[1] * n[1] + face_normal[2] * n[2];
            assert!(dot > 0.0, "quad {q:?} is clockwise seen from its normal");
        }
    }
}

#[test]
fn info_semantic_ids_and_classes() {
    let dir = tempfile::tempdir().unwrap();
    synth(dir.path(), "ids", 11);
    let scene = dir.path().join("data/ids");
    let info = read_json(&scene.join("habitat/info_semantic.json"));
    let classes = replica_class_names();
    let objects = info["objects"].as_array().unwrap();
    let num_objects = objects.len();
    assert!(num_objects >= 25);
    let id_to_label: Vec<i64> = info["id_to_label"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_i64().unwrap())
        .collect();
    // One entry per id 0..=K, id 0 void.
    assert_eq!(id_to_label.len(), num_objects + 1);
    assert_eq!(id_to_label[0], 0);
    let mut names = std::collections::BTreeSet::new();
    for (k, object) in objects.iter().enumerate() {
        let id = object["id"].as_u64().unwrap() as usize;
        assert_eq!(id, k + 1, "ids are dense 1..=K");
        let name = object["class_name"].as_str().unwrap();
        let class_id = object["class_id"].as_i64().unwrap();
        // Replica class id = 1-based position in the class list.
        let position = classes.iter().position(|c| c == name).unwrap();
        assert_eq!(class_id, position as i64 + 1, "{name}");
        assert_eq!(id_to_label[id], class_id);
        names.insert(name.to_owned());
        let bbox = &object["oriented_bbox"];
        assert_eq!(bbox["abb"]["center"].as_array().unwrap().len(), 3);
        assert!(
            bbox["abb"]["sizes"]
                .as_array()
                .unwrap()
                .iter()
                .all(|s| s.as_f64().unwrap() > 0.0)
        );
        assert_eq!(bbox["orientation"]["rotation"].as_array().unwrap().len(), 4);
    }
    for required in [
        "floor",
        "wall",
        "ceiling",
        "window",
        "door",
        "table",
        "chair",
        "sofa",
        "shelf",
        "book",
        "cup",
        "bowl",
        "vase",
        "lamp",
        "indoor-plant",
        "cushion",
        "picture",
        "bin",
    ] {
        assert!(names.contains(required), "no {required}");
    }
    // Fixed anchors of the class list (docs/replica-format.md 3: room_0's book has category 13).
    assert_eq!(classes.iter().position(|c| c == "book"), Some(12));
    assert_eq!(info["classes"].as_array().unwrap().len(), 101);

    // Every object id appears in the semantic mesh, and no other id.
    let semantic = read_ply(&scene.join("habitat/mesh_semantic.ply"), true);
    let ids: std::collections::BTreeSet<u16> = semantic.object_ids.iter().copied().collect();
    let expected: std::collections::BTreeSet<u16> = (1..=num_objects as u16).collect();
    assert_eq!(ids, expected);

    // Boxes hold their object's vertices: world centre = R (center + translation).
    let bounds = synth_common::instance_bounds(&semantic);
    for object in objects {
        let id = object["id"].as_u64().unwrap() as u16;
        let bbox = &object["oriented_bbox"];
        let v = |x: &serde_json::Value| -> Vec<f64> {
            x.as_array()
                .unwrap()
                .iter()
                .map(|c| c.as_f64().unwrap())
                .collect()
        };
        let (center, sizes) = (v(&bbox["abb"]["center"]), v(&bbox["abb"]["sizes"]));
        let (q, t) = (
            v(&bbox["orientation"]["rotation"]),
            v(&bbox["orientation"]["translation"]),
        );
        let (qx, qy, qz, qw) = (q[0], q[1], q[2], q[3]);
        let local = [center[0] + t[0], center[1] + t[1], center[2] + t[2]];
        // Rotate by the unit quaternion (x, y, z, w): p' = p + 2w (u x p) + 2 u x (u x p).
        let u = [qx, qy, qz];
        let cr = |a: [f64; 3], b: [f64; 3]| {
            [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ]
        };
        let uxp = cr(u, local);
        let uxuxp = cr(u, uxp);
        let world: Vec<f64> = (0..3)
            .map(|i| local[i] + 2.0 * qw * uxp[i] + 2.0 * uxuxp[i])
            .collect();
        let (lo, hi) = bounds[&id];
        for axis in 0..3 {
            let mesh_centre = f64::midpoint(lo[axis], hi[axis]);
            // Yawed boxes have wider axis-aligned bounds but the same centre.
            assert!(
                (world[axis] - mesh_centre).abs() < 1e-3,
                "object {id} centre axis {axis}"
            );
        }
        // z extent is not affected by yaw.
        assert!(
            (sizes[2] - (hi[2] - lo[2])).abs() < 1e-3,
            "object {id} height"
        );
    }
}

#[test]
fn ptex_files() {
    let dir = tempfile::tempdir().unwrap();
    synth(dir.path(), "ptex", 2);
    let scene = dir.path().join("data/ptex");
    let mesh = read_ply(&scene.join("mesh.ply"), false);
    let parameters = read_json(&scene.join("textures/parameters.json"));
    let tile = parameters["tileSize"].as_u64().unwrap() as usize;
    let split = parameters["splitSize"].as_f64().unwrap();
    assert!(tile >= 2 && split > 0.0);

    // sorted_faces.bin: u64 N, then per block u64 M and M u32 face indices.
    let bytes = std::fs::read(scene.join("habitat/sorted_faces.bin")).unwrap();
    let u64_at = |o: usize| u64::from_le_bytes(bytes[o..o + 8].try_into().unwrap()) as usize;
    let num_blocks = u64_at(0);
    assert!(num_blocks >= 2, "{num_blocks} sub-meshes");
    let mut offset = 8;
    let mut blocks = Vec::new();
    for _ in 0..num_blocks {
        let m = u64_at(offset);
        offset += 8;
        let faces: Vec<u32> = (0..m)
            .map(|k| {
                u32::from_le_bytes(
                    bytes[offset + 4 * k..offset + 4 * k + 4]
                        .try_into()
                        .unwrap(),
                )
            })
            .collect();
        offset += 4 * m;
        blocks.push(faces);
    }
    assert_eq!(offset, bytes.len());
    let mut all: Vec<u32> = blocks.iter().flatten().copied().collect();
    all.sort_unstable();
    assert_eq!(
        all,
        (0..mesh.quads.len() as u32).collect::<Vec<_>>(),
        "a permutation of the faces"
    );

    // Each block is the SDK's Morton chunk of splitSize cells (docs/replica-format.md 4.2): faces of
    // one block share the smallest cell code of their corners; here the cells differ along the
    // longest axis only, so the chunk with the lower cell comes first.
    let min = (0..3)
        .map(|a| {
            mesh.positions
                .iter()
                .map(|p| p[a])
                .fold(f32::INFINITY, f32::min)
        })
        .collect::<Vec<_>>();
    let cell = |v: u32, axis: usize| {
        (f64::from(mesh.positions[v as usize][axis] - min[axis]) / split).trunc() as u64
    };
    for (b, block) in blocks.iter().enumerate() {
        for &f in block {
            let q = mesh.quads[f as usize];
            let lowest: Vec<u64> = (0..3)
                .map(|a| q.iter().map(|&v| cell(v, a)).min().unwrap())
                .collect();
            assert_eq!(
                lowest.iter().sum::<u64>(),
                b as u64,
                "face {f} in block {b}"
            );
        }
        // Faces in file order within a block.
        assert!(block.windows(2).all(|w| w[0] < w[1]));
    }

    // Atlases: headerless half-float RGB, square, every face's tile inside.
    let mut total_texels = 0;
    for (i, block) in blocks.iter().enumerate() {
        let atlas = std::fs::read(scene.join(format!("textures/{i}-color-ptex.hdr"))).unwrap();
        assert_eq!(atlas.len() % 6, 0);
        let dim = ((atlas.len() / 6) as f64).sqrt() as usize;
        assert_eq!(dim * dim * 6, atlas.len(), "square atlas");
        let per_row = dim / tile;
        assert!(per_row * per_row >= block.len(), "all tiles fit");
        total_texels += dim * dim;
        // Tone-mapped as habitat does (exposure 0.0125, pow 1/1.6969): mid-range greys.
        let mut sum = 0.0;
        let mut count = 0.0;
        for j in 0..block.len() {
            let (tx, ty) = ((j % per_row) * tile, (j / per_row) * tile);
            for y in 0..tile {
                for x in 0..tile {
                    let o = 6 * ((ty + y) * dim + tx + x);
                    for c in 0..3 {
                        let h = half::f16::from_le_bytes([atlas[o + 2 * c], atlas[o + 2 * c + 1]])
                            .to_f64();
                        assert!(h.is_finite() && (0.0..200.0).contains(&h), "texel {h}");
                        sum += (h * 0.0125).clamp(0.0, 1.0).powf(1.0 / 1.6969);
                        count += 1.0;
                    }
                }
            }
        }
        let mean = sum / count;
        assert!((0.3..0.9).contains(&mean), "mean display value {mean}");
    }
    // A few MB at most.
    assert!(total_texels * 6 < 8_000_000);
}

#[test]
fn annotation_files_merge_with_existing_ones() {
    let dir = tempfile::tempdir().unwrap();
    let folder = dir.path().join("ReplicaSSG");
    std::fs::create_dir_all(&folder).unwrap();
    // Start from the published annotation files.
    let data = workspace_tests::published_data();
    for name in [
        "objects.json",
        "relationships.json",
        "trajectories.json",
        "test_scans.txt",
        "validation_scans.txt",
        "train_scans.txt",
    ] {
        std::fs::copy(data.join(name), folder.join(name)).unwrap();
    }
    synth(dir.path(), "synth_a", 1);
    synth(dir.path(), "synth_b", 2);
    // Re-running a scene replaces its entries instead of adding them again.
    synth(dir.path(), "synth_a", 1);

    let objects = read_json(&folder.join("objects.json"));
    let scans: Vec<&str> = objects["scans"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["scan"].as_str().unwrap())
        .collect();
    assert_eq!(scans.len(), 20);
    assert_eq!(&scans[18..], ["synth_a", "synth_b"]);
    let published = read_json(&data.join("objects.json"));
    assert_eq!(objects["scans"][0], published["scans"][0]);
    let synth_a = &objects["scans"][18]["objects"];
    assert_eq!(
        synth_a[0],
        serde_json::json!({"label": "unknown", "id": "0"})
    );
    let info = read_json(&dir.path().join("data/synth_a/habitat/info_semantic.json"));
    assert_eq!(
        synth_a.as_array().unwrap().len(),
        info["id_to_label"].as_array().unwrap().len()
    );

    let relationships = read_json(&folder.join("relationships.json"));
    assert_eq!(relationships["scans"].as_array().unwrap().len(), 18 + 2);
    let trajectories = read_json(&folder.join("trajectories.json"));
    let keys: Vec<&String> = trajectories.as_object().unwrap().keys().collect();
    assert_eq!(keys.len(), 20);
    assert_eq!(keys[0], "apartment_1");

    // Splits: appended once to test_scans.txt, published lines kept, no trailing newline.
    let test = std::fs::read_to_string(folder.join("test_scans.txt")).unwrap();
    let published_test = std::fs::read_to_string(data.join("test_scans.txt")).unwrap();
    assert_eq!(test, format!("{published_test}\nsynth_a\nsynth_b"));
    assert_eq!(
        std::fs::read_to_string(folder.join("validation_scans.txt")).unwrap(),
        std::fs::read_to_string(data.join("validation_scans.txt")).unwrap()
    );

    // The published formatting (Python json.dump, indent 4, no trailing newline) is kept for
    // the untouched scans: the published text of the first scan appears verbatim.
    let text = std::fs::read_to_string(folder.join("objects.json")).unwrap();
    let published_text = std::fs::read_to_string(data.join("objects.json")).unwrap();
    let first_scan_end = published_text.find("\n        },\n        {").unwrap();
    assert_eq!(text[..first_scan_end], published_text[..first_scan_end]);
    assert!(text.ends_with("\n}"));
}

#[test]
fn fresh_root_gets_the_published_mapping_and_all_split_files() {
    let dir = tempfile::tempdir().unwrap();
    let args = replica_ssg::commands::synth::SynthConfig {
        split: schema::splits::Split::Validation,
        ..replica_ssg::commands::synth::SynthConfig::new(dir.path(), "val_scene", 9)
    };
    replica_ssg::commands::synth::run(&args).unwrap();
    let folder = dir.path().join("ReplicaSSG");
    let mapping = std::fs::read(folder.join("replica_to_visual_genome.json")).unwrap();
    let published =
        std::fs::read(workspace_tests::published_data().join("replica_to_visual_genome.json"))
            .unwrap();
    assert_eq!(mapping, published);
    assert_eq!(
        std::fs::read_to_string(folder.join("validation_scans.txt")).unwrap(),
        "val_scene"
    );
    assert_eq!(
        std::fs::read_to_string(folder.join("test_scans.txt")).unwrap(),
        ""
    );
    assert_eq!(
        std::fs::read_to_string(folder.join("train_scans.txt")).unwrap(),
        ""
    );
    // Relationship predicate indices point into the mapping's VisualGenome_rel.
    let rel_names = synth_common::published_mapping()["VisualGenome_rel"].clone();
    let relationships = read_json(&folder.join("relationships.json"));
    for r in relationships["scans"][0]["relationships"]
        .as_array()
        .unwrap()
    {
        let index = r[2].as_u64().unwrap() as usize;
        assert_eq!(rel_names[index], r[3]);
    }
}

#[test]
fn a_malformed_existing_file_leaves_the_root_untouched() {
    let dir = tempfile::tempdir().unwrap();
    synth(dir.path(), "first", 3);
    let folder = dir.path().join("ReplicaSSG");
    // A trajectory with a 2-element translation: read last of the JSON files.
    std::fs::write(
        folder.join("trajectories.json"),
        r#"{"first": [{"translation": [0, 0], "rotation": [1, 0, 0, 0]}]}"#,
    )
    .unwrap();
    let before: Vec<Vec<u8>> = ["objects.json", "relationships.json", "test_scans.txt"]
        .iter()
        .map(|name| std::fs::read(folder.join(name)).unwrap())
        .collect();
    let args = replica_ssg::commands::synth::SynthConfig::new(dir.path(), "second", 4);
    let error = replica_ssg::commands::synth::synthesize(&args)
        .unwrap_err()
        .to_string();
    assert!(error.contains("trajectories.json"), "{error}");
    assert!(error.contains("$[\"first\"][0].translation"), "{error}");
    let after: Vec<Vec<u8>> = ["objects.json", "relationships.json", "test_scans.txt"]
        .iter()
        .map(|name| std::fs::read(folder.join(name)).unwrap())
        .collect();
    assert!(
        before == after,
        "annotation files changed by a failed synth"
    );
    assert!(!dir.path().join("data/second").exists());
}

#[test]
fn bad_scene_names_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["", "a/b", "..", "x/../y"] {
        let args = replica_ssg::commands::synth::SynthConfig::new(dir.path(), name, 0);
        let error = replica_ssg::commands::synth::synthesize(&args).unwrap_err();
        assert!(error.to_string().contains("scene name"), "{error}");
    }
}

#[test]
fn command_line_reaches_synth() {
    use clap::Parser as _;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let cli = replica_ssg::cli::Cli::try_parse_from([
        "replica-ssg",
        "synth",
        "--out",
        out,
        "--scene",
        "cli_scene",
        "--seed",
        "12",
        "--split",
        "val",
    ])
    .unwrap();
    let code = replica_ssg::run(cli).unwrap();
    assert_eq!(code, std::process::ExitCode::SUCCESS);
    assert!(dir.path().join("data/cli_scene/mesh.ply").exists());
    assert_eq!(
        std::fs::read_to_string(dir.path().join("ReplicaSSG/validation_scans.txt")).unwrap(),
        "cli_scene"
    );
    // `--dataset` is an alias of `--out` (the other commands' name for the root); `--scale`
    // takes `small` and `replica`.
    let parsed = replica_ssg::cli::Cli::try_parse_from([
        "replica-ssg",
        "synth",
        "--dataset",
        out,
        "--scale",
        "replica",
    ]);
    assert!(parsed.is_ok());
    assert!(
        replica_ssg::cli::Cli::try_parse_from(["replica-ssg", "synth", "--scale", "huge"]).is_err()
    );
}
