//! The time of one frame's update (10 objects per frame, 960 x 540 depth) with 10, 100, 1,000 and
//! 10,000 nodes already in the graph, lifting and merging separately, and the memory of a
//! 10,000-node graph (printed; criterion measures time only).
//!
//! Graphs are built like a long sequence would build them: nodes spread over 150 classes and a
//! 20 m x 20 m x 3 m space, 20 sample points each, about 2 edges per node. Every object of the
//! measured frame is a re-detection (a few centimetres off) of an existing node, so merges
//! happen as in a real sequence. The warm-graph cases insert into the same graph frame after
//! frame (the online steady state; a fresh copy every 256 frames keeps the merged nodes' point
//! lists bounded); the fresh-copy cases start each frame from a clone of it.

use std::hint::black_box;

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use fross::GlobalGraph as _;
use fross::gaussian::Gaussian;
use fross::lift::{FrameRelationship, LiftedFrame, LiftedObject};
use fross::{
    DepthImage, Frame, FrameObject, FrossOptions, JacobianMode, LoneSlotZero, SampleCountMode,
    SceneGraph,
};
use glam::{DMat3, DVec3};
use schema::{Intrinsics, Pose};

/// The crate's test generator (xorshift64*), to keep the benchmark free of dependencies.
#[path = "../src/test_rng.rs"]
mod test_rng;
use test_rng::Rng;

fn covariance(rng: &mut Rng) -> DMat3 {
    let s = 0.02 + 0.05 * rng.next();
    DMat3::from_diagonal(DVec3::new(s, s * 0.8, s * 1.2))
}

fn detection(class: u32, mean: DVec3, rng: &mut Rng) -> LiftedObject {
    LiftedObject {
        class,
        gaussian: Gaussian::new(mean, covariance(rng)),
        points: (0..4)
            .map(|i| mean + DVec3::splat(0.01 * f64::from(i)))
            .collect(),
    }
}

/// A graph of `nodes` nodes, with the means of its nodes (for re-detections).
fn graph(nodes: usize) -> (SceneGraph, Vec<(u32, DVec3)>) {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    // `Fixed`: with the published rule a re-detection of the node in slot 0 would not merge
    // when that node is its only candidate, and the graph would grow across iterations.
    let mut graph = SceneGraph::new(FrossOptions {
        lone_slot_zero: LoneSlotZero::Fixed,
        ..FrossOptions::default()
    });
    let mut means = Vec::with_capacity(nodes);
    // Frames of 10 well-separated objects (no merges while building).
    for start in (0..nodes).step_by(10) {
        let objects: Vec<LiftedObject> = (start..(start + 10).min(nodes))
            .map(|n| {
                let class = (n % 150) as u32;
                // Same-class nodes are laid out on a grid 2 m apart: distinct objects.
                let k = (n / 150) as f64;
                let mean = DVec3::new(
                    (k % 10.0) * 2.0 + rng.next() * 0.1,
                    (k / 10.0).floor() * 2.0 + rng.next() * 0.1,
                    rng.next() * 3.0,
                );
                means.push((class, mean));
                let mut o = detection(class, mean, &mut rng);
                o.points = (0..20)
                    .map(|i| mean + DVec3::splat(0.005 * f64::from(i)))
                    .collect();
                o
            })
            .collect();
        let count = objects.len() as u32;
        let relationships = (0..count.saturating_sub(1))
            .flat_map(|i| {
                [
                    FrameRelationship {
                        subject: i,
                        object: i + 1,
                        predicate: 28,
                    },
                    FrameRelationship {
                        subject: i + 1,
                        object: i,
                        predicate: 30,
                    },
                ]
            })
            .collect();
        graph
            .insert(LiftedFrame {
                objects,
                relationships,
            })
            .expect("valid predicates");
    }
    (graph, means)
}

/// The measured frame: 10 re-detections of existing nodes, with 10 relationships.
fn redetections(means: &[(u32, DVec3)]) -> LiftedFrame {
    let mut rng = Rng(42);
    let step = (means.len() / 10).max(1);
    let objects: Vec<LiftedObject> = (0..10)
        .map(|i| {
            let (class, mean) = means[(i * step) % means.len()];
            detection(class, mean + DVec3::new(0.03, -0.02, 0.01), &mut rng)
        })
        .collect();
    let relationships = (0..10u32)
        .map(|i| FrameRelationship {
            subject: i,
            object: (i + 1) % 10,
            predicate: 30,
        })
        .collect();
    LiftedFrame {
        objects,
        relationships,
    }
}

fn bench_update(c: &mut Criterion) {
    let intrinsics = Intrinsics::from_hfov(960, 540, 90.0);
    let depth = vec![2.5; 960 * 540];
    let boxes: Vec<FrameObject> = (0..10)
        .map(|i| FrameObject::from_coco(i + 1, 60 + 80 * i64::from(i), 100, 120, 200).expect("box"))
        .collect();
    let frame = Frame {
        objects: &boxes,
        relationships: &[],
        depth: DepthImage {
            width: 960,
            height: 540,
            depth_meters: &depth,
        },
        pose: Pose::IDENTITY,
        intrinsics,
    };
    c.bench_function("lift 10 objects (960 x 540)", |b| {
        b.iter(|| {
            black_box(fross::lift::lift_frame(
                black_box(&frame),
                JacobianMode::Published,
                SampleCountMode::Real,
            ))
        });
    });

    // Steady state: the same graph across frames (warm caches, as online use keeps it). Every
    // object re-detects an existing node and merges into it, so the node and edge counts stay
    // constant; only the merged nodes' sample points grow. So that they do not grow without
    // bound over the millions of frames criterion runs (which would measure the allocator and
    // page faults instead of the graph), each run of `FRAMES_PER_COPY` frames starts from a copy
    // of the graph, made outside the timing.
    const FRAMES_PER_COPY: u64 = 256;
    let mut group = c.benchmark_group("merge one frame of 10 objects (warm graph)");
    for nodes in [10usize, 100, 1_000, 10_000] {
        let (graph, means) = graph(nodes);
        let lifted = redetections(&means);
        if nodes == 10_000 {
            eprintln!(
                "graph of {} nodes, {} edges: about {:.2} MB ({} bytes)",
                graph.node_count(),
                graph.edge_count(),
                graph.memory_bytes() as f64 / 1e6,
                graph.memory_bytes()
            );
        }
        group.bench_function(format!("{nodes} nodes"), |b| {
            b.iter_custom(|iters| {
                let mut elapsed = std::time::Duration::ZERO;
                let mut left = iters;
                while left > 0 {
                    let frames = left.min(FRAMES_PER_COPY);
                    left -= frames;
                    let mut g = graph.clone();
                    // A clone has no spare capacity: its first new node reallocates every
                    // per-slot array (1.8 ms at 10,000 nodes), which a graph growing online
                    // pays once. That frame is not timed.
                    g.insert(lifted.clone()).expect("valid predicates");
                    let mut batch: Vec<LiftedFrame> = (0..frames).map(|_| lifted.clone()).collect();
                    let start = std::time::Instant::now();
                    for f in batch.drain(..) {
                        black_box(g.insert(f).expect("valid predicates"));
                    }
                    elapsed += start.elapsed();
                    assert_eq!(g.node_count(), graph.node_count(), "re-detections merge");
                }
                elapsed
            });
        });
    }
    group.finish();

    // The same from a fresh copy of the graph each time (cold caches after the copy).
    let mut group = c.benchmark_group("merge one frame of 10 objects (fresh copy)");
    for nodes in [10usize, 100, 1_000, 10_000] {
        let (graph, means) = graph(nodes);
        let lifted = redetections(&means);
        group.bench_function(format!("{nodes} nodes"), |b| {
            b.iter_batched(
                || (graph.clone(), lifted.clone()),
                // The graph is returned so that criterion drops it outside the timing.
                |(mut g, f)| {
                    let stats = g.insert(f).expect("valid predicates");
                    (g, black_box(stats))
                },
                BatchSize::LargeInput,
            );
        });
    }
    group.finish();
}

criterion_group!(benches, bench_update);
criterion_main!(benches);
