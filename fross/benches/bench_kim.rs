//! The time of one frame's update with Kim et al.'s merger (10 objects per frame, 960 x 540
//! depth and colour) with 10, 100, 1,000 and 10,000 nodes already in the graph: node model
//! (window points, outlier filter, colour histogram) and the comparison with every node.
//!
//! Graphs are built from frames of 10 objects of 10 different classes (one-hot, `positive`
//! top-3 classes, so different classes never merge); each group of 15 frames (all 150 classes)
//! is seen from a camera moved 1 m along a grid, so same-class nodes stay distinct. The measured
//! frame re-detects the objects of the first frame, which merge into their nodes.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use fross::GlobalGraph as _;
use fross::kim::similarity::ClassTopMode;
use fross::kim::{ColorImage, KimFrame, KimGraph, KimOptions};
use fross::{DepthImage, FrameObject};
use glam::{DMat3, DVec3};
use schema::{Intrinsics, Pose};

const W: u32 = 960;
const H: u32 = 540;

struct Images {
    depth: Vec<f64>,
    rgb: Vec<u8>,
}

fn images() -> Images {
    let mut rgb = Vec::with_capacity((3 * W * H) as usize);
    for v in 0..H {
        for u in 0..W {
            rgb.extend_from_slice(&[(u % 256) as u8, (v % 256) as u8, ((u / 96) * 25) as u8]);
        }
    }
    Images {
        depth: vec![2.5; (W * H) as usize],
        rgb,
    }
}

fn one_hot(class: usize) -> Vec<f64> {
    let mut v = vec![0.0; 150];
    v[class] = 1.0;
    v
}

fn boxes(frame: usize) -> (Vec<FrameObject>, Vec<Vec<f64>>) {
    (0..10)
        .map(|i| {
            let class = (frame * 10 + i) % 150;
            (
                FrameObject::from_coco(class as u32 + 1, 20 + 94 * i as i64, 170, 80, 200)
                    .expect("box"),
                one_hot(class),
            )
        })
        .unzip()
}

fn pose(frame: usize) -> Pose {
    let g = (frame / 15) as f64;
    Pose {
        rotation: DMat3::IDENTITY,
        translation: DVec3::new((g % 15.0) - 7.0, (g / 15.0).floor() - 3.0, 0.0),
    }
}

fn update(graph: &mut KimGraph, images: &Images, frame: usize) {
    let (objects, scores) = boxes(frame);
    let f = KimFrame {
        objects: &objects,
        class_scores: &scores,
        relationships: &[],
        depth: DepthImage {
            width: W,
            height: H,
            depth_meters: &images.depth,
        },
        color: ColorImage {
            width: W,
            height: H,
            rgb: &images.rgb,
        },
        pose: pose(frame),
        intrinsics: Intrinsics::from_hfov(W, H, 90.0),
    };
    black_box(graph.update(&f).expect("valid predicates"));
}

fn bench_kim(c: &mut Criterion) {
    let images = images();
    let mut group = c.benchmark_group("kim: one frame of 10 objects (warm graph)");
    group.sample_size(10);
    for nodes in [10usize, 100, 1_000, 10_000] {
        let mut graph = KimGraph::new(KimOptions {
            class_top: ClassTopMode::Positive,
            ..KimOptions::default()
        });
        for frame in 0..nodes / 10 {
            update(&mut graph, &images, frame);
        }
        assert_eq!(graph.node_count(), nodes, "distinct nodes while building");
        group.bench_function(format!("{nodes} nodes"), |b| {
            b.iter(|| update(&mut graph, &images, 0));
        });
        assert_eq!(graph.node_count(), nodes, "re-detections merge");
    }
    group.finish();
}

criterion_group!(benches, bench_kim);
criterion_main!(benches);
