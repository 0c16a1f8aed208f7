//! The global graph: merge queue order, tie rules, slot reuse, weights and votes
//! (docs/fross-spec.md section 3), on constructed frames.

use fross::GlobalGraph as _;
use fross::gaussian::{Gaussian, at};
use fross::graph::{FrossError, LoneSlotZero, majority_vote};
use fross::lift::{FrameRelationship, LiftedFrame, LiftedObject};
use fross::{FrossOptions, SceneGraph, WeightMode};
use glam::{DMat3, DVec3};

fn object(class: u32, x: f64, points: usize) -> LiftedObject {
    LiftedObject {
        class,
        gaussian: Gaussian::new(DVec3::new(x, 0.0, 0.0), DMat3::IDENTITY),
        points: (0..points).map(|i| DVec3::new(x, i as f64, 0.0)).collect(),
    }
}

fn frame(objects: Vec<LiftedObject>, relationships: &[(u32, u32, u32)]) -> LiftedFrame {
    LiftedFrame {
        objects,
        relationships: relationships
            .iter()
            .map(|&(subject, object, predicate)| FrameRelationship {
                subject,
                object,
                predicate,
            })
            .collect(),
    }
}

fn options(threshold: f64) -> FrossOptions {
    FrossOptions {
        hellinger_threshold: threshold,
        lone_slot_zero: LoneSlotZero::Fixed,
        ..FrossOptions::default()
    }
}

#[test]
fn the_queue_takes_the_last_node_first() {
    // Unit covariances on the x axis at 0, 1, 2.1 (python): H(A,B) = 0.343, H(B,C) = 0.375,
    // H(A,C) = 0.651; threshold 0.5. C is taken first: it merges into B (mean 1.55, x variance
    // 1 + 1.1^2/4 = 1.3025, 2 points); B (already queued) is taken next: H(A, BC) = 0.483, so it
    // merges into A with weights 2 (B) and 1 (A): mean 3.1/3, x variance
    // (2 * 1.3025 + 1) / 3 + 2 * 1.55^2 / 9 = 1.7355555555555555. A survives, in slot 0.
    // (Taking the first node first would merge A into B and keep slot 1.)
    let mut graph = SceneGraph::new(options(0.5));
    let stats = graph
        .insert(frame(
            vec![object(3, 0.0, 1), object(3, 1.0, 1), object(3, 2.1, 1)],
            &[],
        ))
        .expect("insert");
    assert_eq!(stats.merges, 2);
    let nodes: Vec<_> = graph.nodes().collect();
    assert_eq!(nodes.len(), 1);
    assert_eq!(nodes[0].slot, 0);
    assert_eq!(nodes[0].id, 0);
    assert!((nodes[0].gaussian.mean.x - 1.033_333_333_333_333_4).abs() < 1e-15);
    assert!((at(&nodes[0].gaussian.covariance, 0, 0) - 1.735_555_555_555_555_5).abs() < 1e-14);
    assert_eq!(at(&nodes[0].gaussian.covariance, 1, 1), 1.0);
    // Points: the merged node's before the survivor's: C's, then B's, then A's.
    let xs: Vec<f64> = nodes[0].points.iter().map(|p| p.x).collect();
    assert_eq!(xs, [2.1, 1.0, 0.0]);
    assert_eq!(nodes[0].detections, 3);
}

#[test]
fn ties_go_to_the_lowest_slot() {
    // Unit covariances at -1.5 and 1.5 (python): H = 0.822 between them, so with threshold 0.55
    // they stay apart; a node at 0 is at exactly the same distance from both (0.495). After it
    // merges (mean +-0.75, x variance 1.5625) its distance to the other is 0.630: no second merge.
    for order in [[-1.5, 1.5], [1.5, -1.5]] {
        let mut graph = SceneGraph::new(options(0.55));
        graph
            .insert(frame(
                vec![object(7, order[0], 1), object(7, order[1], 1)],
                &[],
            ))
            .expect("insert");
        assert_eq!(graph.node_count(), 2);
        // The node at 0 merges into slot 0, whichever side it holds.
        graph
            .insert(frame(vec![object(7, 0.0, 1)], &[]))
            .expect("insert");
        let nodes: Vec<_> = graph.nodes().collect();
        assert_eq!(nodes.len(), 2);
        assert_eq!(nodes[0].points.len(), 2);
        assert_eq!(nodes[0].gaussian.mean.x, order[0] / 2.0);
        assert_eq!(nodes[1].points.len(), 1);
    }
}

#[test]
fn only_the_same_class_merges_and_threshold_is_strict() {
    // The threshold is the distance itself (unit covariances, means 1 apart).
    let threshold = fross::hellinger::hellinger(
        &Gaussian::new(DVec3::ZERO, DMat3::IDENTITY),
        &Gaussian::new(DVec3::X, DMat3::IDENTITY),
    );
    let mut graph = SceneGraph::new(options(threshold));
    graph
        .insert(frame(vec![object(1, 0.0, 1), object(2, 0.0, 1)], &[]))
        .expect("insert");
    assert_eq!(graph.node_count(), 2);
    // Distance exactly the threshold: not below it, no merge.
    graph
        .insert(frame(vec![object(1, 1.0, 1)], &[]))
        .expect("insert");
    assert_eq!(graph.node_count(), 3);
}

#[test]
fn a_lone_candidate_in_slot_zero_is_skipped_by_the_published_rule() {
    for (rule, expected) in [(LoneSlotZero::Published, 2), (LoneSlotZero::Fixed, 1)] {
        let mut graph = SceneGraph::new(FrossOptions {
            lone_slot_zero: rule,
            ..FrossOptions::default()
        });
        graph
            .insert(frame(vec![object(4, 0.0, 1)], &[]))
            .expect("insert");
        graph
            .insert(frame(vec![object(4, 0.1, 1)], &[]))
            .expect("insert");
        assert_eq!(graph.node_count(), expected, "{rule:?}");
    }
    // With a second candidate, slot 0 can win.
    let mut graph = SceneGraph::new(FrossOptions::default());
    graph
        .insert(frame(vec![object(4, 0.0, 1), object(4, 50.0, 1)], &[]))
        .expect("insert");
    graph
        .insert(frame(vec![object(4, 0.1, 1)], &[]))
        .expect("insert");
    assert_eq!(graph.node_count(), 2);
    assert_eq!(graph.nodes().next().map(|n| n.points.len()), Some(2));
}

#[test]
fn freed_slots_are_reused_lowest_first_and_ids_stay_unique() {
    let mut graph = SceneGraph::new(options(0.5));
    // Slots 0..3: classes 1, 2, 2, 3; the two class-2 nodes are close: slot 2 (taken before
    // slot 1) merges into slot 1, freeing slot 2.
    graph
        .insert(frame(
            vec![
                object(1, 0.0, 1),
                object(2, 0.0, 1),
                object(2, 0.1, 1),
                object(3, 0.0, 1),
            ],
            &[],
        ))
        .expect("insert");
    let slots: Vec<(u32, u64, u32)> = graph.nodes().map(|n| (n.slot, n.id, n.class)).collect();
    assert_eq!(slots, [(0, 0, 1), (1, 1, 2), (3, 3, 3)]);
    // Two new far-away nodes of new classes: slot 2 first, then slot 4.
    graph
        .insert(frame(vec![object(8, 0.0, 1), object(9, 0.0, 1)], &[]))
        .expect("insert");
    let slots: Vec<(u32, u64, u32)> = graph.nodes().map(|n| (n.slot, n.id, n.class)).collect();
    assert_eq!(
        slots,
        [(0, 0, 1), (1, 1, 2), (2, 4, 8), (3, 3, 3), (4, 5, 9)]
    );
}

#[test]
fn votes_count_a_repeated_triplet_once_and_follow_merges() {
    let mut graph = SceneGraph::new(options(0.5));
    // Frame 1: chair (0) on floor (1), twice in the same frame: one vote.
    graph
        .insert(frame(
            vec![object(1, 0.0, 1), object(2, 10.0, 1)],
            &[(0, 1, 30), (0, 1, 30), (1, 0, 42)],
        ))
        .expect("insert");
    assert_eq!(graph.edge(0, 1).map(|c| c[30]), Some(1));
    // Frame 2: the same chair and floor again, plus "chair near floor".
    graph
        .insert(frame(
            vec![object(1, 0.05, 1), object(2, 10.05, 1)],
            &[(0, 1, 30), (0, 1, 28)],
        ))
        .expect("insert");
    assert_eq!(graph.node_count(), 2);
    assert_eq!(graph.edge_count(), 2);
    let counts = graph.edge(0, 1).expect("edge 0 -> 1");
    assert_eq!((counts[30], counts[28]), (2, 1));
    assert_eq!(graph.edge(1, 0).map(|c| c[42]), Some(1));
    assert_eq!(majority_vote(counts), Some(30));
}

#[test]
fn an_edge_between_merged_nodes_becomes_a_self_edge() {
    let mut graph = SceneGraph::new(options(0.5));
    graph
        .insert(frame(
            vec![object(1, 0.0, 1), object(1, 0.1, 1)],
            &[(0, 1, 5), (1, 0, 6)],
        ))
        .expect("insert");
    assert_eq!(graph.node_count(), 1);
    let edges = graph.edges();
    assert_eq!(edges.len(), 1);
    assert_eq!((edges[0].subject, edges[0].object), (0, 0));
    assert_eq!((edges[0].counts[5], edges[0].counts[6]), (1, 1));
}

#[test]
fn a_frames_votes_follow_a_chain_of_merges() {
    // Unit covariances on the x axis (python, `H = sqrt(1 - exp(-B))` with diagonal S):
    // frame 1 has A at 0 and B at 2.1 of class 3 (H = 0.651, not merged at threshold 0.5) and D
    // of class 7, with A -> D (predicate 4) and D -> B (9). Frame 2: N at 1 of class 3 and D' on
    // D, with N -> D' (2). D' is taken first and merges into D. N merges into A (H = 0.343
    // against 0.375 for B); A, now at 0.5 with x variance 1 + 1/4 = 1.25, is queued again and
    // merges into B (H = 0.49990). So N's vote ends on B -> D, with A's old vote.
    let mut graph = SceneGraph::new(options(0.5));
    graph
        .insert(frame(
            vec![object(3, 0.0, 1), object(3, 2.1, 1), object(7, 5.0, 1)],
            &[(0, 2, 4), (2, 1, 9)],
        ))
        .expect("frame 1");
    let stats = graph
        .insert(frame(
            vec![object(3, 1.0, 1), object(7, 5.0, 1)],
            &[(0, 1, 2)],
        ))
        .expect("frame 2");
    assert_eq!(stats.merges, 3);
    let slots: Vec<u32> = graph.nodes().map(|n| n.slot).collect();
    assert_eq!(slots, [1, 2]);
    assert_eq!(graph.edge_count(), 2);
    let b_to_d = graph.edge(1, 2).expect("edge B -> D");
    assert_eq!(
        (b_to_d[2], b_to_d[4], b_to_d.iter().sum::<u32>()),
        (1, 1, 2)
    );
    let d_to_b = graph.edge(2, 1).expect("edge D -> B");
    assert_eq!((d_to_b[9], d_to_b.iter().sum::<u32>()), (1, 1));
}

#[test]
fn majority_vote_ties_go_to_the_higher_predicate() {
    let mut counts = vec![0u32; 50];
    assert_eq!(majority_vote(&counts), None);
    counts[3] = 2;
    counts[40] = 2;
    counts[10] = 1;
    assert_eq!(majority_vote(&counts), Some(40));
}

#[test]
fn weights_by_points_or_by_detections() {
    // Points: A has 3 points, B 1: mean (1 * 4 + 3 * 0) / 4 = 1 with B taken (last) and merged
    // into A. Detections: 1 and 1: mean 2.
    for (mode, expected) in [(WeightMode::Points, 1.0), (WeightMode::Detections, 2.0)] {
        let mut graph = SceneGraph::new(FrossOptions {
            weights: mode,
            hellinger_threshold: 0.99,
            lone_slot_zero: LoneSlotZero::Fixed,
            ..FrossOptions::default()
        });
        graph
            .insert(frame(vec![object(1, 0.0, 3), object(1, 4.0, 1)], &[]))
            .expect("insert");
        let node = graph.nodes().next().expect("one node");
        assert_eq!(node.gaussian.mean.x, expected, "{mode:?}");
    }
    // No points on either side: both weigh 1. None merged into some: weight 0.
    for (points, expected) in [((0, 0), 2.0), ((3, 0), 0.0)] {
        let mut graph = SceneGraph::new(FrossOptions {
            hellinger_threshold: 0.99,
            lone_slot_zero: LoneSlotZero::Fixed,
            ..FrossOptions::default()
        });
        graph
            .insert(frame(
                vec![object(1, 0.0, points.0), object(1, 4.0, points.1)],
                &[],
            ))
            .expect("insert");
        let node = graph.nodes().next().expect("one node");
        assert_eq!(node.gaussian.mean.x, expected, "{points:?}");
    }
}

#[test]
fn a_predicate_outside_the_vector_is_an_error_and_changes_nothing() {
    let mut graph = SceneGraph::new(FrossOptions::default());
    let error = graph
        .insert(frame(
            vec![object(1, 0.0, 1), object(2, 0.0, 1)],
            &[(0, 1, 50)],
        ))
        .expect_err("predicate 50 of 50");
    assert_eq!(
        error,
        FrossError::PredicateOutOfRange {
            index: 0,
            predicate: 50,
            num_predicates: 50
        }
    );
    assert_eq!(graph.node_count(), 0);
    assert_eq!(graph.frame_count(), 0);
}

#[test]
fn memory_grows_with_nodes_and_edges_not_their_square() {
    let mut graph = SceneGraph::new(options(0.1));
    for f in 0..100 {
        let objects = (0..10)
            .map(|i| object(i, f64::from(f) * 100.0 + f64::from(i), 1))
            .collect();
        graph
            .insert(frame(objects, &[(0, 1, 3), (2, 3, 4)]))
            .expect("insert");
    }
    assert_eq!(graph.node_count(), 1000);
    assert_eq!(graph.edge_count(), 200);
    // 1000 x 1000 x 50 u32 counts would be 200 MB; the graph stays far below 1 MB.
    assert!(graph.memory_bytes() < 1 << 20, "{}", graph.memory_bytes());
}
