//! `replica-ssg synth` through the renderer (lavapipe in CI): the PTex atlases, their tiles and
//! the `sorted_faces.bin` blocks put every object's own colour on it. Each instance's mean colour
//! rendered from the PTex textures must match its mean colour rendered from the vertex colours
//! of `mesh.ply` (both made from the object's colour), and be further from every other
//! instance's; a wrong tile or block mapping would paint objects with each other's colours.

use std::collections::BTreeMap;
use std::path::Path;

use replica_ssg::commands::render::{ColorMode, RenderConfig};
use replica_ssg::commands::synth::SynthConfig;

const SCENE: &str = "ptex_check";

fn synth_and_render(root: &Path, color: ColorMode) {
    replica_ssg::commands::synth::run(&SynthConfig::new(root, SCENE, 21)).expect("synth");
    let mut args = RenderConfig::new(root, SCENE);
    args.width = 240;
    args.height = 135;
    args.fps = 1.0;
    args.seconds = Some(8.0);
    args.color = color;
    args.jitter = false;
    replica_ssg::commands::render::run(&args).expect("render");
}

/// Per instance id: (sum of RGB, pixel count) over every rendered frame.
fn instance_colours(root: &Path) -> BTreeMap<u16, ([f64; 3], f64)> {
    let sequence = root.join("data").join(SCENE).join("sequence");
    let mut sums: BTreeMap<u16, ([f64; 3], f64)> = BTreeMap::new();
    for frame in 0.. {
        let color_path = sequence.join(format!("frame-{frame:06}.color.jpg"));
        if !color_path.exists() {
            assert!(frame >= 5, "only {frame} frames rendered");
            break;
        }
        let color = image::open(&color_path).expect("color.jpg").to_rgb8();
        let ids = image::open(sequence.join(format!("frame-{frame:06}.instance.png")))
            .expect("instance.png")
            .to_luma16();
        assert_eq!(color.dimensions(), ids.dimensions());
        for (pixel, id) in color.pixels().zip(ids.pixels()) {
            let entry = sums.entry(id.0[0]).or_insert(([0.0; 3], 0.0));
            for c in 0..3 {
                entry.0[c] += f64::from(pixel.0[c]);
            }
            entry.1 += 1.0;
        }
    }
    sums
}

#[test]
fn ptex_colours_match_vertex_colours_per_object() {
    let ptex_root = tempfile::tempdir().expect("temp dir");
    let vertex_root = tempfile::tempdir().expect("temp dir");
    synth_and_render(ptex_root.path(), ColorMode::Ptex);
    synth_and_render(vertex_root.path(), ColorMode::Vertex);
    let ptex = instance_colours(ptex_root.path());
    let vertex = instance_colours(vertex_root.path());
    let mean = |(sum, n): &([f64; 3], f64)| sum.map(|s| s / n);
    let distance = |a: [f64; 3], b: [f64; 3]| {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    };
    // Same scene and cameras: the same pixels belong to the same instances.
    let large: Vec<u16> = ptex
        .iter()
        .filter(|(id, (_, n))| **id != 0 && *n >= 400.0 && vertex.contains_key(id))
        .map(|(id, _)| *id)
        .collect();
    assert!(
        large.len() >= 12,
        "only {} instances are large enough",
        large.len()
    );
    let mut checked = 0;
    for &id in &large {
        let own = distance(mean(&ptex[&id]), mean(&vertex[&id]));
        // Tone mapping (gamma 1/1.6969, saturation 1.5) and the texture pattern make the PTex
        // render somewhat brighter and more saturated, not another colour (measured: at most
        // about 39 here; reversing one sorted_faces block gives 47 to 196 on most objects).
        assert!(
            own < 50.0,
            "instance {id}: PTex {:?} vs vertex {:?}",
            mean(&ptex[&id]),
            mean(&vertex[&id])
        );
        // Closer to its own vertex colour than to any clearly different instance's.
        for &other in &large {
            let apart = distance(mean(&vertex[&id]), mean(&vertex[&other]));
            if apart > 2.0 * own + 30.0 {
                let to_other = distance(mean(&ptex[&id]), mean(&vertex[&other]));
                assert!(to_other > own, "instance {id} looks like instance {other}");
                checked += 1;
            }
        }
    }
    assert!(checked > 50, "{checked} comparisons");
}
