//! `replica-ssg synth --scale replica`: at least one million quads, for benchmarks.

use replica_ssg::commands::synth::{Scale, generate};

#[test]
fn replica_scale_reaches_a_million_faces() {
    let scene = generate("big", 4, Scale::Replica);
    let faces = scene.mesh.quads.len();
    assert!(faces >= 1_000_000, "{faces} faces");
    // Not absurdly more than asked for.
    assert!(faces < 1_500_000, "{faces} faces");
    assert_eq!(scene.mesh.quad_object_ids.len(), faces);
    let in_blocks: usize = scene.ptex_blocks.iter().map(Vec::len).sum();
    assert_eq!(in_blocks, faces);
    assert!(scene.ptex_blocks.len() >= 2);
    // The same room as the small scale of the same seed: only the tessellation differs.
    let small = generate("big", 4, Scale::Small);
    assert_eq!(small.layout, scene.layout);
    assert_eq!(small.relationships, scene.relationships);
    assert!(small.mesh.quads.len() < 40_000);
}
