//! The online global 3D scene graph: nodes, predicate votes and Hellinger merging
//! (docs/fross-spec.md section 3).
//!
//! Nodes live in slots. A node keeps its slot (and a stable id) for its lifetime; the slots of
//! merged nodes are reused for later nodes, lowest free slot first, and nodes are reported in slot
//! order, as the published code does. Memory grows with nodes plus edges: edges are a sparse map
//! from ordered slot pairs to predicate count vectors, with per-node adjacency lists so that a
//! merge only touches the edges of the merged node. Merge candidates are indexed by class, and
//! within a class by a grid over the means that skips nodes provably too far to merge
//! (`fross/src/candidates.rs`, docs/fross-performance.md section 1), so an update costs about the
//! same at 10 and at 10,000 nodes.
//!
//! One [`SceneGraph::update`] call per frame; the graph is readable after any frame.

use std::cmp::Reverse;
use std::collections::hash_map::Entry;
use std::collections::{BinaryHeap, VecDeque};

use glam::DVec3;

use crate::candidates::CandidateIndex;
use crate::gaussian::Gaussian;
use crate::hashing::KeyMap;
use crate::hellinger::{determinant, hellinger_with_determinants};
use crate::lift::{self, Frame, JacobianMode, LiftedFrame, SampleCountMode};

/// Default Hellinger distance threshold below which two nodes merge (the paper's 0.85).
pub const DEFAULT_HELLINGER_THRESHOLD: f64 = 0.85;

/// Number of predicates of ReplicaSSG / Visual Genome (`VisualGenome_rel`).
pub const DEFAULT_NUM_PREDICATES: usize = 50;

/// Which weights the Gaussian merge uses (docs/fross-spec.md section 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum WeightMode {
    /// The published code: the number of sample points each node holds (both 1 if both hold
    /// none; a node with none merged into one with some has weight 0). The default.
    #[default]
    Points,
    /// The paper: the number of detections merged into each node.
    Detections,
}

impl WeightMode {
    /// The option's name on the command line and in `predictions.json`.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Points => "points",
            Self::Detections => "detections",
        }
    }
}

/// What happens when a node's only merge candidate sits in slot 0.
///
/// The published code skips the merge: it counts the non-zero entries of its array of candidate
/// slots, and `[0]` has none (docs/fross-spec.md section 5.1). This is not in the paper; it was
/// found by replaying the published per-frame trace of the golden fixture
/// (`reference/fross_hell0.85_trace.json`), whose first scene's table is a lone candidate in
/// slot 0 at a Hellinger distance of 0.59 and is not merged until a second table node exists.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum LoneSlotZero {
    /// A lone candidate in slot 0 is no candidate (the published behaviour, the default).
    #[default]
    Published,
    /// A lone candidate in slot 0 is compared like any other.
    Fixed,
}

impl LoneSlotZero {
    /// The option's name on the command line and in `predictions.json`.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Published => "published",
            Self::Fixed => "fixed",
        }
    }
}

/// The options of a FROSS run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrossOptions {
    /// Merge when the Hellinger distance is below this (default 0.85).
    pub hellinger_threshold: f64,
    /// Jacobian form of the covariance lifting (default: the published one).
    pub jacobian: JacobianMode,
    /// Merge weights (default: sample points).
    pub weights: WeightMode,
    /// Sample point sharing (default: the real counts).
    pub sample_count: SampleCountMode,
    /// Length of every edge's predicate count vector (default 50).
    pub num_predicates: usize,
    /// Whether a lone merge candidate in slot 0 counts (default: the published quirk).
    pub lone_slot_zero: LoneSlotZero,
}

impl Default for FrossOptions {
    fn default() -> Self {
        Self {
            hellinger_threshold: DEFAULT_HELLINGER_THRESHOLD,
            jacobian: JacobianMode::default(),
            weights: WeightMode::default(),
            sample_count: SampleCountMode::default(),
            num_predicates: DEFAULT_NUM_PREDICATES,
            lone_slot_zero: LoneSlotZero::default(),
        }
    }
}

/// Errors of [`SceneGraph::update`].
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum FrossError {
    /// A relationship's predicate index is not below the number of predicates.
    #[error(
        "relationship {index} of the frame has predicate index {predicate}, expected below {num_predicates}"
    )]
    PredicateOutOfRange {
        /// Index of the relationship in the lifted frame.
        index: usize,
        /// The predicate index.
        predicate: u32,
        /// The number of predicates.
        num_predicates: usize,
    },
    /// The slot count would exceed `u32::MAX`.
    #[error("the graph cannot hold more than {max} nodes")]
    TooManyNodes {
        /// The largest number of slots.
        max: u32,
    },
}

/// What one update did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct UpdateStats {
    /// Objects of the lifted frame that became new nodes.
    pub new_nodes: usize,
    /// Relationships of the lifted frame (before de-duplication).
    pub relationships: usize,
    /// Merges performed.
    pub merges: usize,
    /// Hellinger distances computed.
    pub distance_evaluations: usize,
}

#[derive(Clone, Debug, Default)]
struct Slot {
    alive: bool,
    id: u64,
    class: u32,
    detections: u64,
    points: VecDeque<DVec3>,
    /// Slots this node has an edge to (subject side).
    out: Vec<u32>,
    /// Slots with an edge to this node (object side).
    inc: Vec<u32>,
    /// Position of this slot in its class list.
    class_position: usize,
    /// The covariance determinant (cached: the Hellinger distance needs both).
    determinant: f64,
    /// Whether the slot is in the current frame's merge queue.
    queued: bool,
    /// The node this slot was merged into during the current frame.
    merged_into: Option<u32>,
}

/// A read-only view of one live node.
#[derive(Clone, Copy, Debug)]
pub struct NodeView<'a> {
    /// The node's slot (stable for its lifetime; reused after it is merged away).
    pub slot: u32,
    /// The node's id: unique over the run, in creation order.
    pub id: u64,
    /// Class index.
    pub class: u32,
    /// The node's Gaussian.
    pub gaussian: &'a Gaussian,
    /// Number of detections merged into the node.
    pub detections: u64,
    /// The sample points, in order.
    pub points: &'a VecDeque<DVec3>,
}

/// A read-only view of one edge: an ordered pair of live nodes with a non-zero count vector.
#[derive(Clone, Copy, Debug)]
pub struct Edge<'a> {
    /// Slot of the subject node.
    pub subject: u32,
    /// Slot of the object node.
    pub object: u32,
    /// Votes per predicate.
    pub counts: &'a [u32],
}

impl Edge<'_> {
    /// The majority vote (see [`majority_vote`]).
    #[must_use]
    pub fn top_predicate(&self) -> Option<u32> {
        majority_vote(self.counts)
    }
}

/// The most frequent predicate of a count vector, ties to the higher predicate index (the rank
/// order of the published evaluation); `None` when all counts are 0
/// ([`schema::predictions::majority_vote`] without the count).
#[must_use]
pub fn majority_vote(counts: &[u32]) -> Option<u32> {
    schema::predictions::majority_vote(counts).map(|(index, _)| index)
}

/// The votes of a global graph's edges: per ordered pair of node slots, one count per predicate
/// (only pairs with a vote are kept).
pub type EdgeVotes = KeyMap<(u32, u32), Box<[u32]>>;

/// What both online global graphs answer once frames are merged in: FROSS's [`SceneGraph`] and
/// Kim et al.'s baseline [`crate::kim::KimGraph`]. Each keeps its own nodes; the edges (votes
/// per ordered slot pair) and what is read from them are the same.
pub trait GlobalGraph {
    /// The graph's options.
    type Options;
    /// A read-only view of one live node.
    type Node<'a>
    where
        Self: 'a;

    /// The options.
    fn options(&self) -> &Self::Options;

    /// Number of live nodes.
    fn node_count(&self) -> usize;

    /// Number of frames merged in.
    fn frame_count(&self) -> u64;

    /// The live nodes in slot order.
    fn nodes(&self) -> impl Iterator<Item = Self::Node<'_>>;

    /// The votes of every edge.
    fn edge_votes(&self) -> &EdgeVotes;

    /// Number of edges (ordered node pairs with a non-zero count).
    fn edge_count(&self) -> usize {
        self.edge_votes().len()
    }

    /// Every edge, ordered by (subject slot, object slot).
    fn edges(&self) -> Vec<Edge<'_>> {
        let mut edges: Vec<Edge<'_>> = self
            .edge_votes()
            .iter()
            .map(|(&(subject, object), counts)| Edge {
                subject,
                object,
                counts,
            })
            .collect();
        edges.sort_unstable_by_key(|e| (e.subject, e.object));
        edges
    }

    /// The count vector of edge `subject -> object` (slots), if it exists.
    fn edge(&self, subject: u32, object: u32) -> Option<&[u32]> {
        self.edge_votes().get(&(subject, object)).map(|c| &c[..])
    }
}

/// The slots of a global graph that hold a live node, in slot order, with their slot numbers
/// (the node order of [`GlobalGraph::nodes`] for both graphs).
pub(crate) fn live_slots<S>(
    slots: &[S],
    alive: impl Fn(&S) -> bool,
) -> impl Iterator<Item = (u32, &S)> {
    slots
        .iter()
        .enumerate()
        .filter(move |(_, s)| alive(s))
        .map(|(slot, s)| (slot as u32, s))
}

impl GlobalGraph for SceneGraph {
    type Options = FrossOptions;
    type Node<'a> = NodeView<'a>;

    fn options(&self) -> &FrossOptions {
        &self.options
    }

    fn node_count(&self) -> usize {
        self.live
    }

    /// Number of frames given to [`SceneGraph::update`] or [`SceneGraph::insert`].
    fn frame_count(&self) -> u64 {
        self.frames
    }

    fn nodes(&self) -> impl Iterator<Item = NodeView<'_>> {
        live_slots(&self.slots, |s| s.alive).map(|(slot, s)| NodeView {
            slot,
            id: s.id,
            class: s.class,
            gaussian: &self.gaussians[slot as usize],
            detections: s.detections,
            points: &s.points,
        })
    }

    fn edge_votes(&self) -> &EdgeVotes {
        &self.edges
    }
}

/// The global scene graph of one scene, updated online frame by frame.
#[derive(Clone, Debug)]
pub struct SceneGraph {
    options: FrossOptions,
    /// Gaussians by slot (kept apart from the rest for the candidate loop).
    gaussians: Vec<Gaussian>,
    slots: Vec<Slot>,
    free_slots: BinaryHeap<Reverse<u32>>,
    by_class: KeyMap<u32, Vec<u32>>,
    /// Same-class nodes by mean, for the candidate search.
    candidates: Box<CandidateIndex>,
    edges: EdgeVotes,
    /// Zeroed count vectors of edges merged away, reused by the next new edges.
    spare_counts: Vec<Box<[u32]>>,
    next_id: u64,
    live: usize,
    frames: u64,
    queue: Vec<u32>,
    new_slots: Vec<u32>,
    triplets: Vec<(u32, u32, u32)>,
    /// Slots merged away during the current frame (to reset `merged_into`).
    merged_slots: Vec<u32>,
}

impl SceneGraph {
    /// An empty graph.
    #[must_use]
    pub fn new(options: FrossOptions) -> Self {
        Self {
            options,
            gaussians: Vec::new(),
            slots: Vec::new(),
            free_slots: BinaryHeap::new(),
            by_class: KeyMap::default(),
            candidates: Box::new(CandidateIndex::new(options.hellinger_threshold)),
            edges: KeyMap::default(),
            spare_counts: Vec::new(),
            next_id: 0,
            live: 0,
            frames: 0,
            queue: Vec::new(),
            new_slots: Vec::new(),
            triplets: Vec::new(),
            merged_slots: Vec::new(),
        }
    }

    /// Lifts a frame with this graph's options and merges it in: `lift` then [`Self::insert`].
    ///
    /// # Errors
    /// [`FrossError`] when a relationship names a predicate outside the count vector; the graph
    /// is then unchanged.
    pub fn update(&mut self, frame: &Frame<'_>) -> Result<UpdateStats, FrossError> {
        let lifted = self.lift(frame);
        self.insert(lifted)
    }

    /// Lifts a frame with this graph's options (no change to the graph).
    #[must_use]
    pub fn lift(&self, frame: &Frame<'_>) -> LiftedFrame {
        lift::lift_frame(frame, self.options.jacobian, self.options.sample_count)
    }

    /// Adds a lifted frame: its objects become new nodes, its relationships add one vote each
    /// (a triplet repeated within the frame counts once), then the merge queue runs
    /// (docs/fross-spec.md section 3).
    ///
    /// # Errors
    /// [`FrossError`] when a relationship names a predicate outside the count vector, or the
    /// graph is full; the graph is then unchanged.
    pub fn insert(&mut self, frame: LiftedFrame) -> Result<UpdateStats, FrossError> {
        for (index, r) in frame.relationships.iter().enumerate() {
            if r.predicate as usize >= self.options.num_predicates {
                return Err(FrossError::PredicateOutOfRange {
                    index,
                    predicate: r.predicate,
                    num_predicates: self.options.num_predicates,
                });
            }
        }
        let reuse = self.free_slots.len();
        if frame.objects.len() > reuse
            && self.slots.len() + (frame.objects.len() - reuse) > u32::MAX as usize
        {
            return Err(FrossError::TooManyNodes { max: u32::MAX });
        }
        self.frames += 1;
        let mut stats = UpdateStats {
            new_nodes: frame.objects.len(),
            relationships: frame.relationships.len(),
            ..UpdateStats::default()
        };
        self.new_slots.clear();
        for object in frame.objects {
            let slot = self.allocate(object.class, object.gaussian, object.points);
            self.new_slots.push(slot);
        }
        self.triplets.clear();
        self.triplets.extend(frame.relationships.iter().map(|r| {
            (
                self.new_slots[r.subject as usize],
                self.new_slots[r.object as usize],
                r.predicate,
            )
        }));
        self.triplets.sort_unstable();
        self.triplets.dedup();
        // The votes are added after the merges, to the node each new node ended in: merging
        // never reads edges, and a merge adds every vote of the merged node's edges to the same
        // edge of the surviving node (docs/fross-spec.md section 3), so the votes end up where
        // adding them first and moving them with every merge would put them, without creating
        // and moving the frame's edges.
        self.merge_new_nodes(&mut stats);
        self.candidates.insert_pending(&self.gaussians);
        for t in 0..self.triplets.len() {
            let (s, o, p) = self.triplets[t];
            let (s, o) = (self.surviving_slot(s), self.surviving_slot(o));
            self.counts_mut(s, o)[p as usize] += 1;
        }
        for &slot in &self.merged_slots {
            self.slots[slot as usize].merged_into = None;
        }
        self.merged_slots.clear();
        Ok(stats)
    }

    /// The node that slot `s` (live at the start of the current frame's merges) was merged
    /// into, through every later merge of the frame; `s` itself if it was not merged.
    fn surviving_slot(&self, mut s: u32) -> u32 {
        // Each step goes to a node that was live when `s` merged into it; a slot merged away is
        // not reused within the frame, so the chain ends.
        while let Some(k) = self.slots.get(s as usize).and_then(|slot| slot.merged_into) {
            s = k;
        }
        s
    }

    fn allocate(&mut self, class: u32, gaussian: Gaussian, points: Vec<DVec3>) -> u32 {
        let slot = if let Some(Reverse(slot)) = self.free_slots.pop() {
            slot
        } else {
            // Checked by the caller: the slot count fits in u32.
            let slot = self.slots.len() as u32;
            self.slots.push(Slot::default());
            self.gaussians.push(gaussian);
            slot
        };
        let s = slot as usize;
        let members = self.by_class.entry(class).or_default();
        let node = &mut self.slots[s];
        node.alive = true;
        node.id = self.next_id;
        node.class = class;
        node.detections = 1;
        node.points = VecDeque::from(points);
        node.out.clear();
        node.inc.clear();
        node.class_position = members.len();
        members.push(slot);
        self.gaussians[s] = gaussian;
        self.slots[s].determinant = determinant(&gaussian.covariance);
        self.candidates.insert_new(slot, class, &self.gaussians);
        self.next_id += 1;
        self.live += 1;
        slot
    }

    /// The count vector of edge `s -> o`, created (zero) if absent.
    fn counts_mut(&mut self, s: u32, o: u32) -> &mut [u32] {
        match self.edges.entry((s, o)) {
            Entry::Occupied(entry) => entry.into_mut(),
            Entry::Vacant(entry) => {
                self.slots[s as usize].out.push(o);
                self.slots[o as usize].inc.push(s);
                let counts = self
                    .spare_counts
                    .pop()
                    .unwrap_or_else(|| vec![0; self.options.num_predicates].into_boxed_slice());
                entry.insert(counts)
            }
        }
    }

    /// Adds `counts` to edge `s -> o`; an absent edge takes the vector itself (the same votes
    /// as adding them to zeros, without allocating).
    fn add_edge_counts(&mut self, s: u32, o: u32, counts: Box<[u32]>) {
        match self.edges.entry((s, o)) {
            Entry::Occupied(entry) => {
                add_counts(entry.into_mut(), &counts);
                let mut spare = counts;
                spare.fill(0);
                self.spare_counts.push(spare);
            }
            Entry::Vacant(entry) => {
                self.slots[s as usize].out.push(o);
                self.slots[o as usize].inc.push(s);
                entry.insert(counts);
            }
        }
    }

    fn merge_new_nodes(&mut self, stats: &mut UpdateStats) {
        self.queue.clear();
        for &slot in &self.new_slots {
            self.queue.push(slot);
            self.slots[slot as usize].queued = true;
        }
        let threshold = self.options.hellinger_threshold;
        while let Some(i) = self.queue.pop() {
            self.slots[i as usize].queued = false;
            let Some((k, distance)) = self.best_candidate(i, stats) else {
                continue;
            };
            // NaN (degenerate covariances) never merges, as `nan < threshold` is false in numpy.
            if distance < threshold {
                self.merge(i, k);
                self.slots[i as usize].merged_into = Some(k);
                self.merged_slots.push(i);
                stats.merges += 1;
                if !self.slots[k as usize].queued {
                    self.slots[k as usize].queued = true;
                    self.queue.push(k);
                }
            }
        }
    }

    /// The live node of `i`'s class (other than `i`) at the smallest Hellinger distance, the
    /// lowest slot on ties. A NaN distance wins over every number (numpy's `argmin` returns the
    /// first NaN), the lowest slot among NaNs.
    ///
    /// Nodes that the candidate index proves to be at a distance not below the threshold are
    /// not compared: they can never be the returned node when it is below the threshold, so the
    /// merge decision is that of comparing all of them (docs/fross-performance.md section 1).
    /// The lone-candidate rule still counts every same-class node.
    fn best_candidate(&mut self, i: u32, stats: &mut UpdateStats) -> Option<(u32, f64)> {
        let class = self.slots[i as usize].class;
        let members = self.by_class.get(&class)?;
        let gaussians = &self.gaussians;
        let slots = &self.slots;
        let gaussian_i = &gaussians[i as usize];
        let det_i = slots[i as usize].determinant;
        let mut best: Option<(u32, f64)> = None;
        // `i` is one of its class's members.
        let candidates = members.len() - 1;
        let mut visit = |k: u32| {
            let distance = hellinger_with_determinants(
                gaussian_i,
                det_i,
                &gaussians[k as usize],
                slots[k as usize].determinant,
            );
            stats.distance_evaluations += 1;
            let better = match best {
                None => true,
                Some((best_slot, best_distance)) => {
                    match (distance.is_nan(), best_distance.is_nan()) {
                        (true, false) => true,
                        (false, true) => false,
                        (true, true) => k < best_slot,
                        (false, false) => {
                            distance < best_distance || (distance == best_distance && k < best_slot)
                        }
                    }
                }
            };
            if better {
                best = Some((k, distance));
            }
        };
        self.candidates
            .for_each_candidate(i, class, members, gaussians, &mut visit);
        if self.options.lone_slot_zero == LoneSlotZero::Published
            && candidates == 1
            && i != 0
            && members.contains(&0)
        {
            // The published code tests its array of candidate slots for truth (`.any()`), which
            // is false for `[0]`: a lone candidate in slot 0 counts as no candidate.
            return None;
        }
        best
    }

    /// Merges node `i` into node `k`: `k` survives with the weighted Gaussian, `i`'s points
    /// prepended to its own, `i`'s detections and every vote of `i`'s edges; `i`'s slot is freed.
    fn merge(&mut self, i: u32, k: u32) {
        let (iu, ku) = (i as usize, k as usize);
        let (weight_i, weight_k) = match self.options.weights {
            WeightMode::Points => {
                let (a, b) = (self.slots[iu].points.len(), self.slots[ku].points.len());
                if a == 0 && b == 0 {
                    (1.0, 1.0)
                } else {
                    (a as f64, b as f64)
                }
            }
            WeightMode::Detections => (
                self.slots[iu].detections as f64,
                self.slots[ku].detections as f64,
            ),
        };
        let merged = self.gaussians[iu].merged(weight_i, &self.gaussians[ku], weight_k);
        self.gaussians[ku] = merged;
        self.slots[ku].determinant = determinant(&merged.covariance);
        let class = self.slots[ku].class;
        self.candidates.remove(i, class);
        self.candidates.update(k, class, &self.gaussians);

        // Points: i's before k's, moving the shorter list.
        let mut points_i = std::mem::take(&mut self.slots[iu].points);
        let points_k = &mut self.slots[ku].points;
        if points_i.len() <= points_k.len() {
            while let Some(p) = points_i.pop_back() {
                points_k.push_front(p);
            }
        } else {
            points_i.append(points_k);
            *points_k = points_i;
        }
        self.slots[ku].detections += self.slots[iu].detections;

        // Edges out of i (a self-edge of i, or an edge i -> k, becomes a self-edge of k).
        let out = std::mem::take(&mut self.slots[iu].out);
        for &o in &out {
            let Some(counts) = self.edges.remove(&(i, o)) else {
                continue;
            };
            if o != i {
                remove_value(&mut self.slots[o as usize].inc, i);
            }
            let o2 = if o == i { k } else { o };
            self.add_edge_counts(k, o2, counts);
        }
        let inc = std::mem::take(&mut self.slots[iu].inc);
        for &s in &inc {
            if s == i {
                continue; // the self-edge, moved above
            }
            let Some(counts) = self.edges.remove(&(s, i)) else {
                continue;
            };
            remove_value(&mut self.slots[s as usize].out, i);
            self.add_edge_counts(s, k, counts);
        }
        // Keep the adjacency buffers' capacity for the slot's next node.
        let slot = &mut self.slots[iu];
        slot.out = out;
        slot.out.clear();
        slot.inc = inc;
        slot.inc.clear();

        // Class index and slot.
        let class = slot.class;
        let position = slot.class_position;
        slot.alive = false;
        if let Some(members) = self.by_class.get_mut(&class) {
            members.swap_remove(position);
            if let Some(&moved) = members.get(position) {
                self.slots[moved as usize].class_position = position;
            }
        }
        self.free_slots.push(Reverse(i));
        self.live -= 1;
    }

    /// An estimate of the heap memory the graph holds, in bytes (capacities of its buffers plus
    /// a per-entry estimate for the hash maps).
    #[must_use]
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of;
        let slots: usize = self
            .slots
            .iter()
            .map(|s| {
                s.points.capacity() * size_of::<DVec3>()
                    + (s.out.capacity() + s.inc.capacity()) * size_of::<u32>()
            })
            .sum();
        let edge_entry = size_of::<(u32, u32)>() + size_of::<Box<[u32]>>() + 8;
        let edges = self.edges.capacity() * edge_entry
            + (self.edges.len() + self.spare_counts.len())
                * self.options.num_predicates
                * size_of::<u32>()
            + self.spare_counts.capacity() * size_of::<Box<[u32]>>();
        let classes: usize = self
            .by_class
            .values()
            .map(|v| v.capacity() * size_of::<u32>() + 32)
            .sum();
        slots
            + self.slots.capacity() * size_of::<Slot>()
            + self.gaussians.capacity() * size_of::<Gaussian>()
            + self.free_slots.capacity() * size_of::<u32>()
            + edges
            + classes
            + (self.queue.capacity() + self.new_slots.capacity() + self.merged_slots.capacity())
                * size_of::<u32>()
            + self.triplets.capacity() * size_of::<(u32, u32, u32)>()
    }
}

fn add_counts(target: &mut [u32], source: &[u32]) {
    for (t, s) in target.iter_mut().zip(source) {
        *t += s;
    }
}

fn remove_value(list: &mut Vec<u32>, value: u32) {
    if let Some(position) = list.iter().position(|&v| v == value) {
        list.swap_remove(position);
    }
}
