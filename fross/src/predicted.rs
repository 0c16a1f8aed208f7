//! From a predicted 2D scene graph (`schema::predicted_2dsg`) to the frame FROSS merges: which
//! boxes are kept, their integer boxes, which relationships are kept and their predicates
//! (docs/fross-variants.md section 2).
//!
//! Two stages, as in the published `main.py`: [`detect`] (objects; its classes feed the keyframe
//! decision) and, for keyframes only, [`relations`]. Two rules:
//!
//! - [`PredictedFilter::Published`] (the default), the published `sg_prediction.py`: a box is
//!   kept when its best class probability is strictly above the threshold (compared in float32,
//!   as torch compares a float32 tensor with a Python float); a version 2 box is the normalised
//!   `(cx, cy, w, h)` times the colour image's width and height in float32, each truncated to an
//!   integer; every ordered pair `(s, o)` of kept boxes scores
//!   `max_p(clamp(rel[s,o,p], 0, 1) * clamp(connectivity[s,o], 0, 1)) * score_s * score_o` with
//!   the diagonal set to 0; the `top_k` best pairs are kept (pairs, not triplets; ties in
//!   row-major `(s, o)` order, and pairs of score 0, self-pairs included, are kept when fewer
//!   than `top_k` score above 0), each with its arg-max predicate (the first on ties; 0 for a pair
//!   without scores).
//! - [`PredictedFilter::Triplets`], this project's earlier rule: a box is kept when its best score
//!   is at least the threshold; every `(s, o, p)` triplet of a listed pair between two kept boxes
//!   scores `rel[s,o,p] * connectivity * score_s * score_o`, and the `top_k` best triplets with a
//!   positive score are kept (ties in line order, then predicate order).

use schema::predicted_2dsg::{EgtrFrame, Predicted2dsgFrame, PredictedFrame};

use crate::lift::{FrameObject, FrameRelationship};

/// Published default of `--obj-thresh` (`main.py`: `--obj_thresh`, default 0.7).
pub const DEFAULT_OBJECT_THRESHOLD: f64 = 0.7;
/// Published default of `--rel-topk` (`main.py`: `--rel_topk`, default 10).
pub const DEFAULT_REL_TOP_K: usize = 10;

/// Which filtering rule (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PredictedFilter {
    /// The published `sg_prediction.py` (the default).
    #[default]
    Published,
    /// This project's earlier rule: score >= threshold, top-k over positive triplets.
    Triplets,
}

/// The options of the filter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilterOptions {
    /// The rule.
    pub filter: PredictedFilter,
    /// Class probability threshold of a box.
    pub object_threshold: f64,
    /// Relationships (pairs or triplets, by rule) kept per frame.
    pub top_k: usize,
}

impl Default for FilterOptions {
    fn default() -> Self {
        Self {
            filter: PredictedFilter::default(),
            object_threshold: DEFAULT_OBJECT_THRESHOLD,
            top_k: DEFAULT_REL_TOP_K,
        }
    }
}

/// The kept boxes of one frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Detections {
    /// The kept boxes as FROSS objects, in query order.
    pub objects: Vec<FrameObject>,
    /// For each kept box, its index in the line's boxes / objects.
    pub query: Vec<usize>,
    /// For each kept box, its best class probability.
    pub scores: Vec<f64>,
}

/// A version 2 box in pixels: `trunc(f32(v) * f32(size))` per component.
#[must_use]
pub fn egtr_box(class: u32, center_size: [f32; 4], width: u32, height: u32) -> FrameObject {
    let (w, h) = (width as f32, height as f32);
    // `as i64` truncates toward zero, as numpy's `astype(int)`.
    FrameObject {
        class,
        center_u: (center_size[0] * w) as i64,
        center_v: (center_size[1] * h) as i64,
        width: (center_size[2] * w) as i64,
        height: (center_size[3] * h) as i64,
    }
}

/// Whether a best score is kept under the rule.
fn kept(score: f64, options: &FilterOptions) -> bool {
    match options.filter {
        // torch compares the float32 scores with the threshold cast to float32.
        PredictedFilter::Published => (score as f32) > (options.object_threshold as f32),
        PredictedFilter::Triplets => score >= options.object_threshold,
    }
}

/// The kept boxes of a frame; `width`, `height`: the colour image's size (for version 2 boxes).
#[must_use]
pub fn detect(
    frame: &PredictedFrame,
    width: u32,
    height: u32,
    options: &FilterOptions,
) -> Detections {
    let mut out = Detections::default();
    match frame {
        PredictedFrame::V1(f) => {
            for (i, b) in f.boxes.iter().enumerate() {
                let Some((class, score)) = b.best_class() else {
                    continue;
                };
                if kept(score, options) {
                    out.objects
                        .push(FrameObject::from_corners(class, b.corners));
                    out.query.push(i);
                    out.scores.push(score);
                }
            }
        }
        PredictedFrame::V2(f) => {
            for (i, o) in f.objects.iter().enumerate() {
                let Some((class, score)) = o.best_class() else {
                    continue;
                };
                if kept(f64::from(score), options) {
                    out.objects
                        .push(egtr_box(class, o.center_size, width, height));
                    out.query.push(i);
                    out.scores.push(f64::from(score));
                }
            }
        }
    }
    out
}

/// The class probabilities of each kept box (for the Kim merger), in kept order.
#[must_use]
pub fn class_probabilities(frame: &PredictedFrame, detections: &Detections) -> Vec<Vec<f64>> {
    detections
        .query
        .iter()
        .map(|&q| match frame {
            PredictedFrame::V1(f) => f.boxes[q].scores.clone(),
            PredictedFrame::V2(f) => f.objects[q].probs.iter().map(|&p| f64::from(p)).collect(),
        })
        .collect()
}

/// One listed pair of kept boxes: kept indices, the raw predicate scores and connectivity.
struct Pair<'a> {
    subject: usize,
    object: usize,
    rel: Rel<'a>,
    connectivity: Option<f32>,
}

enum Rel<'a> {
    V1(&'a [f64]),
    V2(&'a [f32]),
}

impl Pair<'_> {
    /// Published: `clamp(rel, 0, 1) * clamp(connectivity, 0, 1)` per predicate, in float32.
    fn clamped(&self) -> Vec<f32> {
        let c = |v: f32| v.clamp(0.0, 1.0);
        let apply = |r: f32| match self.connectivity {
            Some(k) => c(r) * c(k),
            None => c(r),
        };
        match self.rel {
            Rel::V1(r) => r.iter().map(|&v| apply(v as f32)).collect(),
            Rel::V2(r) => r.iter().map(|&v| apply(v)).collect(),
        }
    }

    /// Triplets: `rel * connectivity` per predicate, in float64.
    fn raw(&self) -> Vec<f64> {
        let k = self.connectivity.map_or(1.0, f64::from);
        match self.rel {
            Rel::V1(r) => r.iter().map(|&v| v * k).collect(),
            Rel::V2(r) => r.iter().map(|&v| f64::from(v) * k).collect(),
        }
    }
}

/// The listed pairs of a line between two kept boxes, in line order.
fn kept_pairs<'a>(frame: &'a PredictedFrame, detections: &Detections) -> Vec<Pair<'a>> {
    let mut kept_index = std::collections::HashMap::with_capacity(detections.query.len());
    for (k, &q) in detections.query.iter().enumerate() {
        kept_index.insert(q, k);
    }
    let find = |s: u32, o: u32| -> Option<(usize, usize)> {
        Some((
            *kept_index.get(&(s as usize))?,
            *kept_index.get(&(o as usize))?,
        ))
    };
    let mut pairs = Vec::new();
    match frame {
        PredictedFrame::V1(Predicted2dsgFrame { relationships, .. }) => {
            for r in relationships {
                if let Some((subject, object)) = find(r.subject, r.object) {
                    pairs.push(Pair {
                        subject,
                        object,
                        rel: Rel::V1(&r.scores),
                        connectivity: None,
                    });
                }
            }
        }
        PredictedFrame::V2(EgtrFrame { pairs: listed, .. }) => {
            for r in listed {
                if let Some((subject, object)) = find(r.subject, r.object) {
                    pairs.push(Pair {
                        subject,
                        object,
                        rel: Rel::V2(&r.predicates),
                        connectivity: r.connectivity,
                    });
                }
            }
        }
    }
    pairs
}

/// The first index of the largest value (`torch.argmax`); 0 for an empty slice.
fn arg_max(values: &[f32]) -> u32 {
    let mut best = 0usize;
    for (i, &v) in values.iter().enumerate() {
        if v > values[best] {
            best = i;
        }
    }
    best as u32
}

/// The kept relationships of a keyframe, indexing `detections.objects`.
#[must_use]
pub fn relations(
    frame: &PredictedFrame,
    detections: &Detections,
    options: &FilterOptions,
) -> Vec<FrameRelationship> {
    match options.filter {
        PredictedFilter::Published => published_relations(frame, detections, options.top_k),
        PredictedFilter::Triplets => triplet_relations(frame, detections, options.top_k),
    }
}

fn published_relations(
    frame: &PredictedFrame,
    detections: &Detections,
    top_k: usize,
) -> Vec<FrameRelationship> {
    let n = detections.objects.len();
    if n == 0 || top_k == 0 {
        return Vec::new();
    }
    let scores: Vec<f32> = detections.scores.iter().map(|&s| s as f32).collect();
    let pairs = kept_pairs(frame, detections);
    // (score, flat index s * n + o, predicate) of every listed pair; unlisted pairs score 0.
    let mut ranked: Vec<(f32, usize, u32)> = pairs
        .iter()
        .map(|p| {
            let predicates = p.clamped();
            let best = predicates.iter().copied().fold(0.0f32, f32::max);
            let pair_score = if p.subject == p.object {
                0.0
            } else {
                scores[p.subject] * scores[p.object]
            };
            (
                best * pair_score,
                p.subject * n + p.object,
                arg_max(&predicates),
            )
        })
        .collect();
    // Descending score, ties in row-major order (a stable sort of the flattened matrix).
    // (Scores are finite and in [0, 1]; -0.0 equals 0.0 as for numpy.)
    ranked.sort_by(|a, b| {
        b.0.partial_cmp(&a.0)
            .unwrap_or(std::cmp::Ordering::Equal)
            .then(a.1.cmp(&b.1))
    });
    let mut out: Vec<FrameRelationship> = Vec::with_capacity(top_k.min(n * n));
    let relationship = |flat: usize, predicate: u32| FrameRelationship {
        subject: (flat / n) as u32,
        object: (flat % n) as u32,
        predicate,
    };
    let positive = ranked.iter().take_while(|r| r.0 > 0.0).count();
    for &(_, flat, predicate) in ranked.iter().take(positive.min(top_k)) {
        out.push(relationship(flat, predicate));
    }
    if out.len() < top_k {
        // Pairs of score 0 in row-major order: listed ones keep their arg-max predicate,
        // unlisted ones (all scores 0) get predicate 0.
        let mut zero: Vec<(usize, u32)> = ranked[positive..]
            .iter()
            .map(|&(_, flat, p)| (flat, p))
            .collect();
        zero.sort_unstable();
        let mut listed = zero.iter().peekable();
        for flat in 0..n * n {
            if out.len() == top_k {
                break;
            }
            if ranked[..positive].iter().any(|r| r.1 == flat) {
                continue;
            }
            let predicate = match listed.peek() {
                Some(&&(f, p)) if f == flat => {
                    listed.next();
                    p
                }
                _ => 0,
            };
            out.push(relationship(flat, predicate));
        }
    }
    out
}

fn triplet_relations(
    frame: &PredictedFrame,
    detections: &Detections,
    top_k: usize,
) -> Vec<FrameRelationship> {
    let pairs = kept_pairs(frame, detections);
    let mut triplets: Vec<(f64, FrameRelationship)> = Vec::new();
    for p in &pairs {
        let pair = detections.scores[p.subject] * detections.scores[p.object];
        for (predicate, score) in p.raw().into_iter().enumerate() {
            if score.is_nan() || score <= 0.0 {
                continue; // a zero (or NaN) score never votes
            }
            triplets.push((
                score * pair,
                FrameRelationship {
                    subject: p.subject as u32,
                    object: p.object as u32,
                    predicate: predicate as u32,
                },
            ));
        }
    }
    // Stable: ties keep line order, then predicate order.
    triplets.sort_by(|a, b| b.0.total_cmp(&a.0));
    triplets.truncate(top_k);
    triplets.into_iter().map(|(_, r)| r).collect()
}
