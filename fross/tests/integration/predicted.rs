//! The predicted-2D-scene-graph filter on hand-computed frames: every rule of the published
//! `sg_prediction.py` (docs/fross-variants.md section 2) and the earlier `triplets` rule.
//! Expected values are worked out by hand in the comments.

use fross::predicted::{self, FilterOptions, PredictedFilter};
use fross::{FrameObject, FrameRelationship};
use schema::predicted_2dsg::{
    EGTR_VERSION, EgtrFrame, EgtrObject, EgtrPair, Predicted2dsgFrame, PredictedBox,
    PredictedFrame, PredictedRelationship,
};

const W: u32 = 192;
const H: u32 = 144;

fn object(center_size: [f32; 4], probs: &[f32]) -> EgtrObject {
    EgtrObject {
        center_size,
        probs: probs.to_vec(),
    }
}

fn pair(subject: u32, object: u32, predicates: &[f32], connectivity: Option<f32>) -> EgtrPair {
    EgtrPair {
        subject,
        object,
        predicates: predicates.to_vec(),
        connectivity,
    }
}

fn frame(objects: Vec<EgtrObject>, pairs: Vec<EgtrPair>) -> PredictedFrame {
    PredictedFrame::V2(EgtrFrame {
        version: EGTR_VERSION,
        scene: "s".into(),
        frame: 0,
        objects,
        pairs,
    })
}

fn published(threshold: f64, top_k: usize) -> FilterOptions {
    FilterOptions {
        filter: PredictedFilter::Published,
        object_threshold: threshold,
        top_k,
    }
}

fn rel(subject: u32, object: u32, predicate: u32) -> FrameRelationship {
    FrameRelationship {
        subject,
        object,
        predicate,
    }
}

const BOX: [f32; 4] = [0.5, 0.5, 0.25, 0.25];

#[test]
fn threshold_is_strict_and_compared_in_float32() {
    // Best probabilities 0.75 (exactly the threshold: dropped), 0.75001 (kept), 0.9 (kept).
    let f = frame(
        vec![
            object(BOX, &[0.75, 0.25]),
            object(BOX, &[0.24999, 0.75001]),
            object(BOX, &[0.1, 0.9]),
        ],
        vec![],
    );
    let d = predicted::detect(&f, W, H, &published(0.75, 10));
    assert_eq!(d.query, vec![1, 2]);
    assert_eq!(
        d.objects.iter().map(|o| o.class).collect::<Vec<_>>(),
        vec![1, 1]
    );
    // The triplets rule keeps a score equal to the threshold.
    let triplets = FilterOptions {
        filter: PredictedFilter::Triplets,
        ..published(0.75, 10)
    };
    let d = predicted::detect(&f, W, H, &triplets);
    assert_eq!(d.query, vec![0, 1, 2]);
    // Float32 comparison: float32(0.3) = 0.30000001192... is not above float32(0.3), although
    // it is above the double 0.3.
    let f = frame(vec![object(BOX, &[0.3, 0.2])], vec![]);
    assert!(
        predicted::detect(&f, W, H, &published(0.3, 10))
            .objects
            .is_empty()
    );
    assert_eq!(
        predicted::detect(&f, W, H, &triplets_at(0.3)).query,
        vec![0]
    );
}

fn triplets_at(threshold: f64) -> FilterOptions {
    FilterOptions {
        filter: PredictedFilter::Triplets,
        object_threshold: threshold,
        top_k: 10,
    }
}

#[test]
fn boxes_are_normalised_centre_size_times_the_image_truncated() {
    // (0.255, 0.5, 0.1, 0.3) at 192 x 144, in float32: 0.255 * 192 = 48.96 -> 48,
    // 0.5 * 144 = 72, 0.1 * 192 = 19.2 -> 19, 0.3 * 144 = 43.2 -> 43.
    // A centre left of the image, -0.01 * 192 = -1.92, truncates toward zero to -1.
    let f = frame(
        vec![
            object([0.255, 0.5, 0.1, 0.3], &[0.0, 1.0]),
            object([-0.01, 0.999, 0.0, 0.0], &[1.0, 0.0]),
        ],
        vec![],
    );
    let d = predicted::detect(&f, W, H, &published(0.7, 10));
    assert_eq!(
        d.objects,
        vec![
            FrameObject {
                class: 1,
                center_u: 48,
                center_v: 72,
                width: 19,
                height: 43,
            },
            FrameObject {
                class: 0,
                center_u: -1,
                // 0.999 * 144 = 143.856 -> 143
                center_v: 143,
                width: 0,
                height: 0,
            },
        ]
    );
}

#[test]
fn pairs_rank_by_best_predicate_times_connectivity_times_both_scores() {
    // Scores 0.8, 1.0, 0.9 (all kept at 0.7).
    // (0, 1): max(0.9, 0.2) * conn 0.5 = 0.45, times 0.8 * 1.0 = 0.36
    // (1, 2): max(0.6) = 0.6 (no connectivity head), times 1.0 * 0.9 = 0.54
    // (2, 0): max(clamp(1.5) = 1, 0.1) * clamp(2) = 1, times 0.9 * 0.8 = 0.72
    // Order: (2, 0), (1, 2), (0, 1); top 2 keeps the first two.
    let f = frame(
        vec![
            object(BOX, &[0.8, 0.2]),
            object(BOX, &[0.0, 1.0]),
            object(BOX, &[0.9, 0.1]),
        ],
        vec![
            pair(0, 1, &[0.2, 0.9, 0.0], Some(0.5)),
            pair(1, 2, &[0.0, 0.0, 0.6], None),
            pair(2, 0, &[1.5, 0.1, -3.0], Some(2.0)),
        ],
    );
    let options = published(0.7, 2);
    let d = predicted::detect(&f, W, H, &options);
    let r = predicted::relations(&f, &d, &options);
    // Arg-max predicates: (2, 0): clamp(1.5) = 1 at index 0; (1, 2): 0.6 at index 2.
    assert_eq!(r, vec![rel(2, 0, 0), rel(1, 2, 2)]);
}

#[test]
fn the_diagonal_scores_zero_and_zero_pairs_fill_the_top_k_in_row_major_order() {
    // Two kept boxes; pair (0, 0) is listed with a high score but is on the diagonal: 0.
    // Only (1, 0) is positive. With top_k = 4 the published code keeps all four pairs of the
    // 2 x 2 matrix: (1, 0) first, then the zero pairs in row-major order (0, 0), (0, 1), (1, 1).
    // (0, 0) keeps the arg-max of its listed scores (predicate 1); unlisted pairs get 0.
    let f = frame(
        vec![object(BOX, &[0.1, 0.9]), object(BOX, &[0.95, 0.05])],
        vec![
            pair(0, 0, &[0.1, 0.99, 0.0], None),
            pair(1, 0, &[0.0, 0.0, 0.5], None),
        ],
    );
    let options = published(0.7, 4);
    let d = predicted::detect(&f, W, H, &options);
    let r = predicted::relations(&f, &d, &options);
    assert_eq!(
        r,
        vec![rel(1, 0, 2), rel(0, 0, 1), rel(0, 1, 0), rel(1, 1, 0)]
    );
    // top_k = 2: (1, 0) and the first zero pair (0, 0).
    let options = published(0.7, 2);
    assert_eq!(
        predicted::relations(&f, &d, &options),
        vec![rel(1, 0, 2), rel(0, 0, 1)]
    );
    // top_k larger than n^2 = 4: still 4 pairs.
    let options = published(0.7, 10);
    assert_eq!(predicted::relations(&f, &d, &options).len(), 4);
}

#[test]
fn pairs_with_a_dropped_box_are_ignored_and_ties_keep_row_major_order() {
    // Boxes 0 and 2 kept (box 1 at 0.5 is dropped): kept indices 0, 1. Pairs naming query 1
    // are ignored. (0, 2) and (2, 0) tie at 0.5 * 0.8 * 0.8 = 0.32: row-major order puts the
    // kept pair (0, 1) before (1, 0).
    let f = frame(
        vec![
            object(BOX, &[0.8, 0.2]),
            object(BOX, &[0.5, 0.5]),
            object(BOX, &[0.2, 0.8]),
        ],
        vec![
            pair(2, 0, &[0.5, 0.0], None),
            pair(0, 1, &[0.0, 1.0], None),
            pair(0, 2, &[0.0, 0.5], None),
        ],
    );
    let options = published(0.7, 2);
    let d = predicted::detect(&f, W, H, &options);
    assert_eq!(d.query, vec![0, 2]);
    assert_eq!(
        predicted::relations(&f, &d, &options),
        vec![rel(0, 1, 1), rel(1, 0, 0)]
    );
    // The first maximum wins the predicate: [0.4, 0.4] -> 0.
    let f = frame(
        vec![object(BOX, &[0.8, 0.2]), object(BOX, &[0.2, 0.8])],
        vec![pair(1, 0, &[0.4, 0.4], None)],
    );
    let d = predicted::detect(&f, W, H, &options);
    assert_eq!(predicted::relations(&f, &d, &options)[0], rel(1, 0, 0));
}

#[test]
fn triplets_rule_keeps_positive_triplets_only() {
    // Version 1 line: box scores 0.9 and 0.8; relationship (0, 1) with predicate scores
    // [0.5, 0.25, 0]: triplets 0.5 * 0.72 = 0.36 and 0.25 * 0.72 = 0.18; zero never votes.
    let f = PredictedFrame::V1(Predicted2dsgFrame {
        scene: "s".into(),
        frame: 0,
        boxes: vec![
            PredictedBox {
                corners: [10.5, 20.0, 30.9, 41.0],
                scores: vec![0.9, 0.1],
            },
            PredictedBox {
                corners: [0.0, 0.0, 10.0, 10.0],
                scores: vec![0.2, 0.8],
            },
        ],
        relationships: vec![PredictedRelationship {
            subject: 0,
            object: 1,
            scores: vec![0.5, 0.25, 0.0],
        }],
    });
    let options = FilterOptions {
        filter: PredictedFilter::Triplets,
        object_threshold: 0.7,
        top_k: 10,
    };
    let d = predicted::detect(&f, W, H, &options);
    // Corners: x = 10, y = 20, w = trunc(20.4) = 20, h = 21: centre (20, 30).
    assert_eq!(
        d.objects[0],
        FrameObject {
            class: 0,
            center_u: 20,
            center_v: 30,
            width: 20,
            height: 21,
        }
    );
    assert_eq!(
        predicted::relations(&f, &d, &options),
        vec![rel(0, 1, 0), rel(0, 1, 1)]
    );
    // The same line under the published rule: one pair per (s, o), zero pairs fill up to k:
    // (0, 1) first (0.5 * 0.72), then (0, 0), (1, 0), (1, 1) with predicate 0.
    let options = FilterOptions {
        filter: PredictedFilter::Published,
        ..options
    };
    assert_eq!(
        predicted::relations(&f, &d, &options),
        vec![rel(0, 1, 0), rel(0, 0, 0), rel(1, 0, 0), rel(1, 1, 0)]
    );
}
