//! Kim et al.'s merger on hand-computed cases: the merge rule `0.5 class + 0.4 position +
//! 0.1 colour > threshold` against every node, the published one-hot class quirk, the merged
//! node's class sums, colour and points, and relationship votes (docs/fross-variants.md
//! section 3). Similarity values are worked out by hand in the comments.

use fross::GlobalGraph as _;
use fross::kim::similarity::ClassTopMode;
use fross::kim::{ColorImage, KimFrame, KimGraph, KimOptions};
use fross::{DepthImage, FrameObject, FrameRelationship};
use glam::{DMat3, DVec3};
use schema::{Intrinsics, Pose};

const SIZE: u32 = 100;

fn intrinsics() -> Intrinsics {
    Intrinsics {
        width: SIZE,
        height: SIZE,
        fx: 50.0,
        fy: 50.0,
        cx: 50.0,
        cy: 50.0,
    }
}

fn one_hot(class: usize) -> Vec<f64> {
    let mut v = vec![0.0; 10];
    v[class] = 1.0;
    v
}

/// A 40 x 40 box at `(u, 50)`: its 8 x 8 centre window (size 40 < 60: 8/20 .. 12/20).
fn object(class: u32, u: i64) -> FrameObject {
    FrameObject {
        class,
        center_u: u,
        center_v: 50,
        width: 40,
        height: 40,
    }
}

struct Scene {
    depth: Vec<f64>,
    rgb: Vec<u8>,
}

impl Scene {
    /// Depth 1 m everywhere; the left half red, the right half blue.
    fn new() -> Self {
        let n = (SIZE * SIZE) as usize;
        let mut rgb = Vec::with_capacity(3 * n);
        for _v in 0..SIZE {
            for u in 0..SIZE {
                rgb.extend_from_slice(if u < 50 { &[255, 0, 0] } else { &[0, 0, 255] });
            }
        }
        Self {
            depth: vec![1.0; n],
            rgb,
        }
    }

    fn update(
        &self,
        graph: &mut KimGraph,
        objects: &[FrameObject],
        scores: &[Vec<f64>],
        relationships: &[FrameRelationship],
        translation: DVec3,
    ) {
        let frame = KimFrame {
            objects,
            class_scores: scores,
            relationships,
            depth: DepthImage {
                width: SIZE,
                height: SIZE,
                depth_meters: &self.depth,
            },
            color: ColorImage {
                width: SIZE,
                height: SIZE,
                rgb: &self.rgb,
            },
            pose: Pose {
                rotation: DMat3::IDENTITY,
                translation,
            },
            intrinsics: intrinsics(),
        };
        graph.update(&frame).expect("update");
    }
}

fn options(class_top: ClassTopMode) -> KimOptions {
    KimOptions {
        threshold: 0.85,
        class_top,
        num_predicates: 3,
    }
}

#[test]
fn the_same_box_twice_merges_with_similarity_one() {
    // Same class (top 3 {3, 0, 1} twice: 1.0), same mean (1.0), same colour (1.0):
    // 0.5 + 0.4 + 0.1 = 1.0 > 0.85.
    let scene = Scene::new();
    let mut g = KimGraph::new(options(ClassTopMode::Published));
    scene.update(&mut g, &[object(3, 25)], &[one_hot(3)], &[], DVec3::ZERO);
    let first_points = g.nodes().next().expect("node").points.len();
    assert!(first_points > 10);
    scene.update(&mut g, &[object(3, 25)], &[one_hot(3)], &[], DVec3::ZERO);
    let nodes: Vec<_> = g.nodes().collect();
    assert_eq!(nodes.len(), 1);
    assert_eq!(nodes[0].detections, 2);
    assert_eq!(nodes[0].points.len(), 2 * first_points);
    assert_eq!(nodes[0].class_scores[3], 2.0);
    assert_eq!(nodes[0].colour, [255, 0, 0]);
    assert_eq!(nodes[0].top_class(), 3);
}

#[test]
fn one_hot_classes_share_two_zero_classes_when_published() {
    // Class 3 vs class 7 (one-hot), boxes at u = 25 and u = 75: window columns 21..29 and
    // 71..79, x = (u - 50) / 50 at depth 1: means -0.51 and +0.49 (the grid is symmetric, so
    // the outlier filter keeps the centre), dx = 1.0 m: z = 0.2 ->
    // 0.112 / 0.2 = 0.56; position (0.56 + 1 + 1) / 3 = 0.85333. Colours red and blue:
    // 1 - sqrt(2 * 255^2) / (255 sqrt 3) = 1 - sqrt(2/3) = 0.18350.
    // Published classes: {3, 0, 1} and {7, 0, 1} share 2: 0.9, total
    // 0.45 + 0.34133 + 0.01835 = 0.80968 < 0.85: not merged.
    // Same, with the boxes only 0.5 m apart (u = 40 and u = 65, window 36..44 and 61..69:
    // means -0.21, 0.29; z = 0.1 inside the window: position 1; colours red and blue):
    // 0.45 + 0.4 + 0.01835 = 0.86835 > 0.85: merged although the classes differ.
    let scene = Scene::new();
    for (mode, far_nodes, near_nodes) in [
        (ClassTopMode::Published, 2, 1),
        // Positive classes share nothing: 0 + 0.4 + 0.018 = 0.418: never merged.
        (ClassTopMode::Positive, 2, 2),
    ] {
        let mut g = KimGraph::new(options(mode));
        scene.update(
            &mut g,
            &[object(3, 25), object(7, 75)],
            &[one_hot(3), one_hot(7)],
            &[],
            DVec3::ZERO,
        );
        assert_eq!(g.node_count(), far_nodes, "{mode:?} far");
        let mut g = KimGraph::new(options(mode));
        scene.update(
            &mut g,
            &[object(3, 40), object(7, 65)],
            &[one_hot(3), one_hot(7)],
            &[],
            DVec3::ZERO,
        );
        assert_eq!(g.node_count(), near_nodes, "{mode:?} near");
    }
}

#[test]
fn position_term_decides_same_class_merges() {
    // The same red box seen from a camera moved by 3 m along x: dx = 3, z = 0.6 ->
    // 0.112 / 0.6 = 0.18667; position (0.18667 + 2) / 3 = 0.72889; total
    // 0.5 + 0.29156 + 0.1 = 0.89156 > 0.85: merged. Moved along x and y by 3 m:
    // position (2 * 0.18667 + 1) / 3 = 0.45778; 0.5 + 0.18311 + 0.1 = 0.78311: not merged.
    let scene = Scene::new();
    for (shift, nodes) in [
        (DVec3::new(3.0, 0.0, 0.0), 1),
        (DVec3::new(3.0, 3.0, 0.0), 2),
    ] {
        let mut g = KimGraph::new(options(ClassTopMode::Published));
        scene.update(&mut g, &[object(3, 25)], &[one_hot(3)], &[], DVec3::ZERO);
        scene.update(&mut g, &[object(3, 25)], &[one_hot(3)], &[], shift);
        assert_eq!(g.node_count(), nodes, "{shift}");
    }
}

#[test]
fn relationships_accumulate_and_the_merged_in_colour_wins() {
    let scene = Scene::new();
    let mut g = KimGraph::new(options(ClassTopMode::Positive));
    let objects = [object(3, 25), object(7, 75)];
    let scores = [one_hot(3), one_hot(7)];
    let rel = [FrameRelationship {
        subject: 0,
        object: 1,
        predicate: 2,
    }];
    scene.update(&mut g, &objects, &scores, &rel, DVec3::ZERO);
    scene.update(&mut g, &objects, &scores, &rel, DVec3::ZERO);
    assert_eq!(g.node_count(), 2);
    let edges = g.edges();
    assert_eq!(edges.len(), 1);
    assert_eq!(edges[0].counts, &[0, 0, 2]);
    // A class-3 box over the blue half at u = 60 (window 56..64, mean x 0.19 vs -0.51:
    // dx = 0.7, z = 0.14 -> 0.8, position (0.8 + 2) / 3 = 0.93333; class: {3} and {3} share 1:
    // 0.8; colour blue vs red 0.1835): 0.4 + 0.37333 + 0.01835 = 0.79168 < 0.85 against node 3;
    // against node 7 (class 0; dx = 0.3: position 1; colour 1): 0 + 0.4 + 0.1 = 0.5.
    // Not merged: 3 nodes.
    scene.update(&mut g, &[object(3, 60)], &[one_hot(3)], &[], DVec3::ZERO);
    assert_eq!(g.node_count(), 3);
}
