//! Evaluation on constructed cases: the matching rules, the one-to-one step, tie rules, ranks
//! and recalls (docs/fross-spec.md section 4).

use fross::eval::{
    GtObject, GtScene, GtTriplet, MatchOptions, PredictedEdge, PredictedNode, PredictedScene,
    UNMATCHED_RANK, evaluate, match_scene,
};

/// Ground truth: object 0 (id 10, class 1) around the origin, object 1 (id 11, class 2) around
/// (5, 0, 0), object 2 (id 13, class 4) around (0, 5, 0); four points each, 5 cm apart.
fn ground_truth() -> GtScene {
    let mut gt = GtScene {
        name: "constructed".into(),
        objects: vec![
            GtObject { id: 10, class: 1 },
            GtObject { id: 11, class: 2 },
            GtObject { id: 13, class: 4 },
        ],
        ..GtScene::default()
    };
    for (object, centre) in [[0.0, 0.0], [5.0, 0.0], [0.0, 5.0]].iter().enumerate() {
        for offset in [[0.0, 0.0], [0.05, 0.0], [0.0, 0.05], [0.05, 0.05]] {
            gt.points
                .push([centre[0] + offset[0], centre[1] + offset[1], 0.0]);
            gt.point_objects.push(object as u32);
        }
    }
    gt
}

/// `n` points within 2 cm of object `object`'s first point, or 1 m away from everything.
fn points(near: &[(usize, usize)]) -> Vec<[f64; 3]> {
    let centres = [[0.0, 0.0], [5.0, 0.0], [0.0, 5.0], [2.5, 2.5]];
    let mut out = Vec::new();
    for &(object, n) in near {
        for i in 0..n {
            let c = centres[object];
            out.push([c[0] + 0.001 * i as f64, c[1], 0.01]);
        }
    }
    out
}

const FAR: usize = 3;

fn node(class: u32, near: &[(usize, usize)]) -> PredictedNode {
    PredictedNode {
        class,
        points: points(near),
    }
}

#[test]
fn share_and_ratio_thresholds_are_inclusive() {
    let gt = ground_truth();
    let nodes = vec![
        // 4 of 8 in object 0, 3 in object 1: share 0.5, ratio 0.375 / 0.5 = 0.75: matches.
        node(1, &[(0, 4), (1, 3), (FAR, 1)]),
        // 2 of 5: share 0.4 < 0.5: no match.
        node(1, &[(2, 2), (FAR, 3)]),
        // 4 and 4: equal counts, ratio 1: no match (whichever comes first).
        node(2, &[(1, 4), (2, 4)]),
        // 5 in object 1, 4 in object 2 of 9: ratio 0.8 > 0.75: no match.
        node(2, &[(1, 5), (2, 4)]),
    ];
    let m = match_scene(&gt, &nodes, &MatchOptions::default());
    assert_eq!(m.node_candidate, [Some((0, 4)), None, None, None]);
    assert_eq!(m.object_to_node, [Some(0), None, None]);
}

#[test]
fn points_beyond_the_radius_count_in_the_total_only() {
    let gt = ground_truth();
    // 0.15 m from object 0's nearest point: no neighbour.
    let mut off = node(1, &[(0, 3)]);
    off.points.push([-0.15, 0.0, 0.0]);
    off.points.push([-0.15, 0.0, 0.0]);
    off.points.push([-0.15, 0.0, 0.0]);
    off.points.push([-0.15, 0.0, 0.0]);
    // 3 of 7 = 0.43 < 0.5: no match; with a 0.2 m radius 7 of 7 in object 0.
    let m = match_scene(&gt, std::slice::from_ref(&off), &MatchOptions::default());
    assert_eq!(m.object_to_node[0], None);
    let wide = MatchOptions {
        radius_meters: 0.2,
        ..MatchOptions::default()
    };
    let m = match_scene(&gt, &[off], &wide);
    assert_eq!(m.node_candidate, [Some((0, 7))]);
}

#[test]
fn one_to_one_takes_the_largest_count_then_the_first_node() {
    let gt = ground_truth();
    let nodes = vec![
        node(1, &[(0, 3)]),
        node(1, &[(0, 5)]),
        node(1, &[(0, 5), (FAR, 1)]),
        node(2, &[(1, 2)]),
        node(2, &[(1, 2)]),
    ];
    let m = match_scene(&gt, &nodes, &MatchOptions::default());
    assert_eq!(
        m.node_candidate,
        [
            Some((0, 3)),
            Some((0, 5)),
            Some((0, 5)),
            Some((1, 2)),
            Some((1, 2))
        ]
    );
    // Object 0: nodes 1 and 2 tie at 5: the first wins. Object 1: nodes 3 and 4 tie: node 3.
    assert_eq!(m.object_to_node, [Some(1), Some(3), None]);
}

fn counts(votes: &[(usize, u32)]) -> Vec<u32> {
    let mut c = vec![0; 50];
    for &(p, n) in votes {
        c[p] = n;
    }
    c
}

#[test]
fn recalls_ranks_and_per_class_means() {
    let gt = GtScene {
        triplets: vec![
            // Edge 0 -> 1 votes 28 and 30 twice each: the higher index (30) wins the tie.
            GtTriplet {
                subject_id: 10,
                object_id: 11,
                predicate: 30,
            },
            // No edge 1 -> 0.
            GtTriplet {
                subject_id: 11,
                object_id: 10,
                predicate: 28,
            },
            // Object 13 is matched to node 2, the edge votes 5 once and 7 twice: rank of 5 is 1.
            GtTriplet {
                subject_id: 10,
                object_id: 13,
                predicate: 5,
            },
            // Id 12 is not an evaluated object (unknown class): never matched.
            GtTriplet {
                subject_id: 10,
                object_id: 12,
                predicate: 5,
            },
        ],
        ..ground_truth()
    };
    let predicted = PredictedScene {
        nodes: vec![
            node(1, &[(0, 4)]), // object 0, right class
            node(3, &[(1, 4)]), // object 1 (class 2), predicted class 3
            node(4, &[(2, 4)]), // object 2, right class
        ],
        edges: vec![
            PredictedEdge {
                subject: 0,
                object: 1,
                counts: counts(&[(28, 2), (30, 2)]),
            },
            PredictedEdge {
                subject: 0,
                object: 2,
                counts: counts(&[(5, 1), (7, 2)]),
            },
        ],
    };
    let report = evaluate(&[(gt, predicted)], &MatchOptions::default(), 150);
    let ranks: Vec<usize> = report.objects.iter().map(|o| o.rank).collect();
    // Object 1: scores one-hot at 3, ties to the higher index: 3, 149, 148, ..., 4, 2: rank 147.
    assert_eq!(ranks, [0, 147, 0]);
    let predicate_ranks: Vec<usize> = report.triplets.iter().map(|t| t.predicate_rank).collect();
    // Triplet 0: 30 first. Triplet 2: 7 (2 votes), then 5: rank 1.
    assert_eq!(predicate_ranks, [0, UNMATCHED_RANK, 1, UNMATCHED_RANK]);
    assert_eq!(report.object_recall(), 2.0 / 3.0);
    assert_eq!(report.predicate_recall(), 1.0 / 4.0);
    // Triplet 0's subject node has the right class, its object node not.
    assert_eq!(report.relationship_recall(), 0.0);
    // Objects: classes 1, 2, 4 -> 1, 0, 1. Predicates: 5 -> 0/2, 28 -> 0/1, 30 -> 1/1.
    assert_eq!(report.mean_object_recall(), 2.0 / 3.0);
    assert_eq!(report.mean_predicate_recall(), 1.0 / 3.0);
    let per_class: Vec<(u32, usize, usize)> = report
        .predicate_per_class
        .iter()
        .map(|c| (c.class, c.hits, c.total))
        .collect();
    assert_eq!(per_class, [(5, 0, 2), (28, 0, 1), (30, 1, 1)]);
}

#[test]
fn recalls_are_summed_over_scenes_before_dividing() {
    // Scene A: 3 objects, 1 hit; scene B: 1 object, 1 hit: 2 / 4 (not the mean 0.67 of 1/3, 1).
    let a = (
        ground_truth(),
        PredictedScene {
            nodes: vec![node(1, &[(0, 4)])],
            edges: Vec::new(),
        },
    );
    let mut b_gt = ground_truth();
    b_gt.objects.truncate(1);
    b_gt.points.truncate(4);
    b_gt.point_objects.truncate(4);
    let b = (
        b_gt,
        PredictedScene {
            nodes: vec![node(1, &[(0, 4)])],
            edges: Vec::new(),
        },
    );
    let report = evaluate(&[a, b], &MatchOptions::default(), 150);
    assert_eq!(report.object_recall(), 0.5);
    assert_eq!(
        report.objects.iter().map(|o| o.scene).collect::<Vec<_>>(),
        [0, 0, 0, 1]
    );
}
