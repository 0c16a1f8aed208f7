//! The baseline of Kim et al. 2019 ("3-D Scene Graph"), as the published FROSS code runs it
//! (`Merging/global_sg_kim.py`, docs/fross-variants.md section 3).
//!
//! Each detected box becomes a node of 3D points sampled in a centre window of the box
//! ([`points`]), with the mean and sample covariance of the points, its class probabilities and
//! the colour of its crop ([`colour`]). A new node is compared with *every* live node (no class
//! gate) by `0.5 class + 0.4 position + 0.1 colour` ([`similarity`]) and merged into the most
//! similar one when that score is strictly above the threshold (the published code passes its
//! Hellinger threshold, 0.85, here). A merge sums the class probabilities, takes the merged-in
//! node's colour, concatenates the points, combines the Gaussians weighted by point counts and
//! adds the relationship votes, exactly as FROSS does; the merge queue and slot reuse are FROSS's
//! (docs/fross-spec.md section 3).

pub mod colour;
pub mod points;
pub mod similarity;

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use glam::{DMat3, DVec3};
use schema::{Intrinsics, Pose};

use crate::gaussian::Gaussian;
use crate::graph::{EdgeVotes, FrossError, GlobalGraph, live_slots};
use crate::lift::{DepthImage, FrameObject, FrameRelationship};
use similarity::ClassTopMode;

/// The similarity threshold `main.py` gives Kim's merger: its `--hellinger_threshold` (0.85).
pub const DEFAULT_KIM_THRESHOLD: f64 = crate::graph::DEFAULT_HELLINGER_THRESHOLD;
/// `main.py` keeps every 2,500th point of a Kim node in its output (`pred_points[::2500]`).
pub const OUTPUT_POINT_STRIDE: usize = 2500;

/// A colour image, row-major RGB.
#[derive(Clone, Copy, Debug)]
pub struct ColorImage<'a> {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `3 * width * height` bytes, row by row.
    pub rgb: &'a [u8],
}

impl ColorImage<'_> {
    /// The pixels of `[x1, x2) x [y1, y2)` (inside the image), row by row.
    fn crop(&self, x1: usize, x2: usize, y1: usize, y2: usize) -> Vec<[u8; 3]> {
        let mut out = Vec::with_capacity((x2 - x1) * (y2 - y1));
        for y in y1..y2 {
            for x in x1..x2 {
                let i = 3 * (y * self.width as usize + x);
                if let Some(p) = self.rgb.get(i..i + 3) {
                    out.push([p[0], p[1], p[2]]);
                }
            }
        }
        out
    }
}

/// Everything Kim's merger needs of one frame.
#[derive(Clone, Copy, Debug)]
pub struct KimFrame<'a> {
    /// The frame's boxes (centre and size, integers).
    pub objects: &'a [FrameObject],
    /// Per object, its class probabilities (one-hot for ground-truth boxes).
    pub class_scores: &'a [Vec<f64>],
    /// The frame's relationships (indices into `objects`).
    pub relationships: &'a [FrameRelationship],
    /// Depth in metres.
    pub depth: DepthImage<'a>,
    /// The colour image.
    pub color: ColorImage<'a>,
    /// Camera-to-world pose.
    pub pose: Pose,
    /// Intrinsics (the published code uses the colour camera's).
    pub intrinsics: Intrinsics,
}

/// The options of Kim's merger.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KimOptions {
    /// Merge when the similarity is strictly above this.
    pub threshold: f64,
    /// How the top-3 classes are chosen.
    pub class_top: ClassTopMode,
    /// Length of every edge's predicate count vector.
    pub num_predicates: usize,
}

impl Default for KimOptions {
    fn default() -> Self {
        Self {
            threshold: DEFAULT_KIM_THRESHOLD,
            class_top: ClassTopMode::default(),
            num_predicates: crate::graph::DEFAULT_NUM_PREDICATES,
        }
    }
}

#[derive(Clone, Debug)]
struct KimSlot {
    alive: bool,
    id: u64,
    scores: Vec<f64>,
    top: Vec<usize>,
    gaussian: Gaussian,
    points: Vec<DVec3>,
    colour: [u8; 3],
    detections: u64,
}

/// A read-only view of one live node.
#[derive(Clone, Copy, Debug)]
pub struct KimNodeView<'a> {
    /// Slot (stable for the node's lifetime).
    pub slot: u32,
    /// Unique id, in creation order.
    pub id: u64,
    /// Summed class probabilities.
    pub class_scores: &'a [f64],
    /// Mean and covariance of the points.
    pub gaussian: &'a Gaussian,
    /// The node's points, in order.
    pub points: &'a [DVec3],
    /// The node's colour (RGB of a CSS3 name).
    pub colour: [u8; 3],
    /// Detections merged into the node.
    pub detections: u64,
}

impl KimNodeView<'_> {
    /// The class ranked first by the published evaluation: the largest score, ties to the higher
    /// index.
    #[must_use]
    pub fn top_class(&self) -> u32 {
        let mut best = 0usize;
        for (i, &s) in self.class_scores.iter().enumerate() {
            if s >= self.class_scores[best] {
                best = i;
            }
        }
        best as u32
    }
}

/// What one update did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct KimStats {
    /// Boxes that became nodes.
    pub new_nodes: usize,
    /// Boxes dropped (empty crop, too few window points).
    pub dropped: usize,
    /// Merges performed.
    pub merges: usize,
    /// Similarities computed.
    pub similarity_evaluations: usize,
}

/// One box made into a node (before it is added).
struct NewNode {
    scores: Vec<f64>,
    points: Vec<DVec3>,
    colour: [u8; 3],
}

/// The global graph of Kim's merger for one scene.
#[derive(Clone, Debug)]
pub struct KimGraph {
    options: KimOptions,
    slots: Vec<KimSlot>,
    free: BinaryHeap<Reverse<u32>>,
    edges: EdgeVotes,
    next_id: u64,
    live: usize,
    frames: u64,
}

impl GlobalGraph for KimGraph {
    type Options = KimOptions;
    type Node<'a> = KimNodeView<'a>;

    fn options(&self) -> &KimOptions {
        &self.options
    }

    fn node_count(&self) -> usize {
        self.live
    }

    /// Number of frames given to [`KimGraph::update`].
    fn frame_count(&self) -> u64 {
        self.frames
    }

    fn nodes(&self) -> impl Iterator<Item = KimNodeView<'_>> {
        live_slots(&self.slots, |s| s.alive).map(|(slot, s)| KimNodeView {
            slot,
            id: s.id,
            class_scores: &s.scores,
            gaussian: &s.gaussian,
            points: &s.points,
            colour: s.colour,
            detections: s.detections,
        })
    }

    fn edge_votes(&self) -> &EdgeVotes {
        &self.edges
    }
}

/// Mean and sample covariance (`np.mean`, `np.cov(rowvar=False)`: divided by `n - 1`).
#[must_use]
pub fn mean_and_covariance(points: &[DVec3]) -> Gaussian {
    let n = points.len() as f64;
    let mean = points.iter().fold(DVec3::ZERO, |a, &p| a + p) / n;
    let mut c = [[0.0f64; 3]; 3];
    for p in points {
        let d = (*p - mean).to_array();
        for (r, row) in c.iter_mut().enumerate() {
            for (k, v) in row.iter_mut().enumerate() {
                *v += d[r] * d[k];
            }
        }
    }
    let covariance = DMat3::from_cols_array_2d(&c) / (n - 1.0);
    Gaussian { mean, covariance }
}

impl KimGraph {
    /// An empty graph.
    #[must_use]
    pub fn new(options: KimOptions) -> Self {
        Self {
            options,
            slots: Vec::new(),
            free: BinaryHeap::new(),
            edges: EdgeVotes::default(),
            next_id: 0,
            live: 0,
            frames: 0,
        }
    }

    /// The node a box becomes, or `None` when the published code drops it: an empty crop, at
    /// most 10 window points inside the noise range, or (here) fewer than 2 points left by the
    /// outlier filter (the published code would end with a NaN covariance and fail its final
    /// check).
    fn make_node(&self, frame: &KimFrame<'_>, index: usize) -> Option<NewNode> {
        let o = &frame.objects[index];
        let (w, h) = (i64::from(frame.color.width), i64::from(frame.color.height));
        let half = |c: i64, s: i64, sign: f64| (c as f64 + sign * s as f64 / 2.0) as i64;
        let x1 = half(o.center_u, o.width, -1.0).max(0);
        let x2 = half(o.center_u, o.width, 1.0).min(w);
        let y1 = half(o.center_v, o.height, -1.0).max(0);
        let y2 = half(o.center_v, o.height, 1.0).min(h);
        if x2 - x1 <= 0 || y2 - y1 <= 0 {
            return None;
        }
        // In range: 0 <= x1 < x2 <= width, likewise y.
        let crop = frame
            .color
            .crop(x1 as usize, x2 as usize, y1 as usize, y2 as usize);
        let colour = colour::dominant_colour(&crop)?;
        let window = points::window_points(o, &frame.depth, &frame.pose, &frame.intrinsics);
        if window.len() <= points::MIN_WINDOW_POINTS {
            return None;
        }
        let points = points::statistical_outlier_filter(
            &window,
            points::OUTLIER_NEIGHBOURS,
            points::OUTLIER_STD_RATIO,
        );
        if points.len() < 2 {
            return None;
        }
        Some(NewNode {
            scores: frame.class_scores.get(index).cloned().unwrap_or_default(),
            points,
            colour,
        })
    }

    /// Adds one frame: boxes become nodes, relationships between kept boxes add one vote each
    /// (once per triplet and frame), then the merge queue runs.
    ///
    /// # Errors
    /// [`FrossError`] when a relationship names a predicate outside the count vector; the graph
    /// is then unchanged.
    pub fn update(&mut self, frame: &KimFrame<'_>) -> Result<KimStats, FrossError> {
        for (index, r) in frame.relationships.iter().enumerate() {
            if r.predicate as usize >= self.options.num_predicates {
                return Err(FrossError::PredicateOutOfRange {
                    index,
                    predicate: r.predicate,
                    num_predicates: self.options.num_predicates,
                });
            }
        }
        self.frames += 1;
        let mut stats = KimStats::default();
        let mut new_index = vec![None; frame.objects.len()];
        let mut new_nodes = Vec::new();
        for (i, slot) in new_index.iter_mut().enumerate() {
            if let Some(node) = self.make_node(frame, i) {
                *slot = Some(new_nodes.len());
                new_nodes.push(node);
            } else {
                stats.dropped += 1;
            }
        }
        stats.new_nodes = new_nodes.len();
        let slots: Vec<u32> = new_nodes.into_iter().map(|n| self.allocate(n)).collect();
        let mut triplets: Vec<(u32, u32, u32)> = frame
            .relationships
            .iter()
            .filter_map(|r| {
                let s = (*new_index.get(r.subject as usize)?)?;
                let o = (*new_index.get(r.object as usize)?)?;
                Some((slots[s], slots[o], r.predicate))
            })
            .collect();
        triplets.sort_unstable();
        triplets.dedup();
        for (s, o, p) in triplets {
            self.counts_mut(s, o)[p as usize] += 1;
        }
        self.merge_queue(slots, &mut stats);
        Ok(stats)
    }

    fn allocate(&mut self, node: NewNode) -> u32 {
        let gaussian = mean_and_covariance(&node.points);
        let top = similarity::top_classes(&node.scores, self.options.class_top);
        let slot = KimSlot {
            alive: true,
            id: self.next_id,
            scores: node.scores,
            top,
            gaussian,
            points: node.points,
            colour: node.colour,
            detections: 1,
        };
        self.next_id += 1;
        self.live += 1;
        if let Some(Reverse(s)) = self.free.pop() {
            self.slots[s as usize] = slot;
            s
        } else {
            self.slots.push(slot);
            (self.slots.len() - 1) as u32
        }
    }

    fn counts_mut(&mut self, s: u32, o: u32) -> &mut [u32] {
        let n = self.options.num_predicates;
        self.edges
            .entry((s, o))
            .or_insert_with(|| vec![0; n].into_boxed_slice())
    }

    /// The published queue: pop the last, merge into the most similar live node if above the
    /// threshold, and queue that node unless it is queued.
    fn merge_queue(&mut self, mut queue: Vec<u32>, stats: &mut KimStats) {
        while let Some(i) = queue.pop() {
            if self.live <= 1 {
                continue;
            }
            let Some((k, score)) = self.most_similar(i, stats) else {
                continue;
            };
            if score > self.options.threshold {
                if !queue.contains(&k) {
                    queue.push(k);
                }
                self.merge(i, k);
                stats.merges += 1;
            }
        }
    }

    /// The live node most similar to `i` (not `i`), the first in slot order on ties; a NaN
    /// score wins as numpy's `argmax` returns the first NaN.
    fn most_similar(&self, i: u32, stats: &mut KimStats) -> Option<(u32, f64)> {
        let a = &self.slots[i as usize];
        let mut best: Option<(u32, f64)> = None;
        for (k, b) in self.slots.iter().enumerate() {
            if !b.alive || k == i as usize {
                continue;
            }
            stats.similarity_evaluations += 1;
            let score = similarity::total_score(
                similarity::class_score(&a.top, &b.top),
                similarity::position_score(a.gaussian.mean, b.gaussian.mean),
                similarity::colour_score(a.colour, b.colour),
            );
            let better = match best {
                None => true,
                Some((_, s)) => !s.is_nan() && (score.is_nan() || score > s),
            };
            if better {
                best = Some((k as u32, score));
            }
        }
        best
    }

    /// Merges node `i` into node `k` (`_merge_gaussians(idx, merge_idx)`).
    fn merge(&mut self, i: u32, k: u32) {
        let (iu, ku) = (i as usize, k as usize);
        let (a, b) = (self.slots[iu].points.len(), self.slots[ku].points.len());
        let (wa, wb) = if a == 0 && b == 0 {
            (1.0, 1.0)
        } else {
            (a as f64, b as f64)
        };
        let merged = self.slots[iu]
            .gaussian
            .merged(wa, &self.slots[ku].gaussian, wb);
        let taken = std::mem::replace(
            &mut self.slots[iu],
            KimSlot {
                alive: false,
                id: 0,
                scores: Vec::new(),
                top: Vec::new(),
                gaussian: merged,
                points: Vec::new(),
                colour: [0; 3],
                detections: 0,
            },
        );
        let target = &mut self.slots[ku];
        target.gaussian = merged;
        let mut points = taken.points;
        points.append(&mut target.points);
        target.points = points;
        for (t, s) in target.scores.iter_mut().zip(&taken.scores) {
            *t += s;
        }
        target.top = similarity::top_classes(&target.scores, self.options.class_top);
        target.colour = taken.colour;
        target.detections += taken.detections;
        // Edges: every edge of i moves to k (i -> k, k -> i and i -> i become k -> k).
        let moved: Vec<(u32, u32)> = self
            .edges
            .keys()
            .filter(|&&(s, o)| s == i || o == i)
            .copied()
            .collect();
        for (s, o) in moved {
            if let Some(counts) = self.edges.remove(&(s, o)) {
                let s2 = if s == i { k } else { s };
                let o2 = if o == i { k } else { o };
                for (t, c) in self.counts_mut(s2, o2).iter_mut().zip(counts.iter()) {
                    *t += c;
                }
            }
        }
        self.free.push(Reverse(i));
        self.live -= 1;
    }
}
