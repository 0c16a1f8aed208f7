//! Helpers shared by the `synth_*` tests: plain byte readers of the generated files, written
//! from docs/replica-format.md (not from the code under test).

#![expect(
    clippy::unwrap_used,
    reason = "test helpers: a failure is a test failure"
)]

use std::path::Path;

use replica_ssg::commands::synth::SynthConfig;

/// The vertex block of `mesh.ply` / `mesh_semantic.ply` (docs/replica-format.md 2.2/2.3).
pub const VERTEX_PROPERTIES: &str = "property float x\nproperty float y\nproperty float z\n\
property float nx\nproperty float ny\nproperty float nz\n\
property uchar red\nproperty uchar green\nproperty uchar blue\n";

/// Relationships (subject class, predicate, object class) that the furnished room of `synth`
/// has for every seed: its structure is fixed, only sizes and positions vary (the objects of
/// `synth/layout.rs` and the rules of `synth/relations.rs`).
pub const ROOM_FACTS: [(&str, &str, &str); 12] = [
    ("cup", "on", "table"),
    ("bowl", "on", "table"),
    ("vase", "on", "table"),
    ("cushion", "on", "sofa"),
    ("book", "in", "shelf"),
    ("indoor-plant", "in", "pot"),
    ("lamp", "above", "table"),
    ("table", "under", "lamp"),
    ("table", "with", "chair"),
    ("chair", "near", "chair"),
    ("cup", "near", "cup"),
    ("cushion", "near", "cushion"),
];

/// Runs `synth` (small scale) into `root`.
pub fn synth(root: &Path, scene: &str, seed: u64) {
    let args = SynthConfig::new(root, scene, seed);
    replica_ssg::commands::synth::run(&args).expect("synth runs");
}

/// A parsed binary Replica PLY.
pub struct Ply {
    pub header: String,
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    pub colors: Vec<[u8; 3]>,
    pub quads: Vec<[u32; 4]>,
    pub object_ids: Vec<u16>,
}

fn f32_at(bytes: &[u8], offset: usize) -> f32 {
    f32::from_le_bytes(bytes[offset..offset + 4].try_into().unwrap())
}

/// Reads a PLY with the exact layout of docs/replica-format.md: 27-byte vertices, 17-byte faces
/// (`mesh.ply`) or 19-byte faces with a trailing u16 id (`semantic`).
pub fn read_ply(path: &Path, semantic: bool) -> Ply {
    let bytes = std::fs::read(path).unwrap();
    let end = b"end_header\n";
    let header_len = bytes.windows(end.len()).position(|w| w == end).unwrap() + end.len();
    let header = String::from_utf8(bytes[..header_len].to_vec()).unwrap();
    let count = |name: &str| -> usize {
        header
            .lines()
            .find_map(|l| l.strip_prefix(&format!("element {name} ")))
            .unwrap()
            .parse()
            .unwrap()
    };
    let (num_vertices, num_faces) = (count("vertex"), count("face"));
    let face_bytes = if semantic { 19 } else { 17 };
    assert_eq!(
        bytes.len(),
        header_len + 27 * num_vertices + face_bytes * num_faces,
        "{path:?} size"
    );
    let mut ply = Ply {
        header,
        positions: Vec::with_capacity(num_vertices),
        normals: Vec::with_capacity(num_vertices),
        colors: Vec::with_capacity(num_vertices),
        quads: Vec::with_capacity(num_faces),
        object_ids: Vec::with_capacity(num_faces),
    };
    for v in 0..num_vertices {
        let o = header_len + 27 * v;
        ply.positions.push([
            f32_at(&bytes, o),
            f32_at(&bytes, o + 4),
            f32_at(&bytes, o + 8),
        ]);
        ply.normals.push([
            f32_at(&bytes, o + 12),
            f32_at(&bytes, o + 16),
            f32_at(&bytes, o + 20),
        ]);
        ply.colors
            .push([bytes[o + 24], bytes[o + 25], bytes[o + 26]]);
    }
    let faces = header_len + 27 * num_vertices;
    for f in 0..num_faces {
        let o = faces + face_bytes * f;
        assert_eq!(bytes[o], 4, "face {f} of {path:?} is a quad");
        let index = |k: usize| {
            let v = i32::from_le_bytes(bytes[o + 1 + 4 * k..o + 5 + 4 * k].try_into().unwrap());
            u32::try_from(v).unwrap()
        };
        ply.quads.push([index(0), index(1), index(2), index(3)]);
        if semantic {
            ply.object_ids
                .push(u16::from_le_bytes([bytes[o + 17], bytes[o + 18]]));
        }
    }
    ply
}

/// The Replica class list order (1-based ids) from the published mapping file's key order.
pub fn replica_class_names() -> Vec<String> {
    let text = std::fs::read_to_string(
        workspace_tests::published_data().join("replica_to_visual_genome.json"),
    )
    .unwrap();
    let value: serde_json::Value = serde_json::from_str(&text).unwrap();
    value["Replica2VisualGenome"]
        .as_object()
        .unwrap()
        .keys()
        .cloned()
        .collect()
}

/// The published mapping as JSON.
pub fn published_mapping() -> serde_json::Value {
    let text = std::fs::read_to_string(
        workspace_tests::published_data().join("replica_to_visual_genome.json"),
    )
    .unwrap();
    serde_json::from_str(&text).unwrap()
}

/// Reads a JSON file.
pub fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// World axis-aligned bounds of every instance id's vertices in a semantic PLY.
pub fn instance_bounds(ply: &Ply) -> std::collections::BTreeMap<u16, ([f64; 3], [f64; 3])> {
    let mut bounds = std::collections::BTreeMap::new();
    for (quad, &id) in ply.quads.iter().zip(&ply.object_ids) {
        let entry = bounds
            .entry(id)
            .or_insert(([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]));
        for &v in quad {
            let p = ply.positions[v as usize];
            for (axis, &value) in p.iter().enumerate() {
                entry.0[axis] = entry.0[axis].min(f64::from(value));
                entry.1[axis] = entry.1[axis].max(f64::from(value));
            }
        }
    }
    bounds
}
