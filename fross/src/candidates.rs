//! A spatial index over the means of same-class nodes that yields, for a node, every merge
//! candidate whose Hellinger distance may be below the threshold and provably no other
//! (docs/fross-performance.md section 1).
//!
//! # The bound
//!
//! For Gaussians `a`, `b` with symmetric positive definite covariances `A`, `B`, mean difference
//! `d` and `S = (A + B) / 2`, the Bhattacharyya distance is
//! `D = 1/8 d^T S^-1 d + 1/2 ln(det S / sqrt(det A det B))` and the Hellinger distance
//! `H = sqrt(1 - exp(-D))`. For a threshold `0 < t < 1` let `L = -ln(1 - t^2)`; then
//! `H < t` if and only if `D < L`. Proof that `H < t` implies `|d|^2 < 4 L (tr A + tr B)`:
//!
//! 1. The log term is `>= 0`: `ln det` is concave on positive definite matrices, so
//!    `ln det((A + B) / 2) >= (ln det A + ln det B) / 2`.
//! 2. `d^T S^-1 d >= |d|^2 / lambda_max(S)`, and `lambda_max(S) <= (lambda_max(A) +
//!    lambda_max(B)) / 2 <= (tr A + tr B) / 2`, as the eigenvalues of a positive definite
//!    matrix are positive and sum to its trace.
//! 3. Hence `D >= |d|^2 / (4 (tr A + tr B))`, and `D < L` gives `|d|^2 < 4 L (tr A + tr B)`.
//!
//! A candidate `k` of node `i` is therefore skipped only when
//! `|mu_i - mu_k|^2 >= 4 L (1 + MARGIN) (tr_i + tr_k)`: its distance is not below the threshold,
//! so it can neither be the merge partner (the nearest candidate, which must be below the
//! threshold to merge) nor change which candidate is nearest among those below it. The merge
//! decision of [`crate::SceneGraph`] is thus exactly that of comparing every same-class node.
//!
//! # Floating point
//!
//! The graph compares computed distances, so the bound must hold for them too. The margin
//! (1 %) absorbs rounding and the slight asymmetry of lifted covariances (`R S R^T` in floating
//! point): the index only prunes nodes that are *regular*: finite mean within 10^6 m,
//! covariance entries finite, diagonal within 10^6 m^2, asymmetry `|S_rc - S_cr| <= 1e-9 tr S`,
//! leading minors positive and `det S >= 1e-6 (tr S)^3` (so `lambda_min >= 4e-6 lambda_max`: a
//! condition number below 2.5e5 keeps the relative rounding error of every term near 1e-10, and
//! the asymmetric part changes `D` by a relative 1e-7 at most). Irregular nodes (degenerate
//! covariances, which give NaN distances that win the published `argmin`) are compared with
//! every node of their class, and an irregular node compares with every node. With `t >= 1`
//! (no finite `L`) or `L` below `1e-4` nothing is pruned.
//!
//! # The index
//!
//! Per class, a uniform grid of cubes (a hash map from a packed cell key to the cell's nodes,
//! each with its mean and trace) over regular means. A query for node `i` visits the cells
//! meeting the cube of half-width `R = sqrt(4 L (1 + MARGIN) (tr_i + T))`, `T` at least the
//! largest trace in the class, then tests each node against its own pair radius. The cell edge
//! is `2 R` for `tr_i = T` when the class grid is (re)built, so a query visits at most
//! 2 x 2 x 2 cells, and at most 3 x 3 x 3 until the largest trace quadruples; the grid is
//! rebuilt then, and after four times as many insertions as the class has regular nodes
//! (amortised constant time), which also lets `T` shrink again. When the cells to visit
//! outnumber the class's occupied cells the query scans the class's cells instead. A class of
//! at most 24 nodes has no grid: its query scans the class with the pair test, and its
//! insertions and removals cost one trace; the grid is built from the class's nodes by the
//! first query after the class outgrows that.
//!
//! Three things keep a re-detection (a new node that merges into an existing one at once) cheap
//! in a class with a grid: the frame's new nodes wait in a pending list that the class's queries
//! also scan, and enter the grid only if they survive the frame; the merge survivor is rewritten
//! in place when it stays in its cell; and a query visits only the cells inside the box of
//! occupied cell coordinates.

use crate::gaussian::Gaussian;
use crate::hashing::KeyMap;

/// Relative safety margin on the squared pruning radius (see the module documentation).
const MARGIN: f64 = 0.01;
/// Smallest `L = -ln(1 - t^2)` for which the index prunes.
const MIN_LOG_BOUND: f64 = 1e-4;
/// Largest absolute mean coordinate (metres) and covariance diagonal entry (square metres) of a
/// regular node.
const MAX_MAGNITUDE: f64 = 1e6;
/// Largest asymmetry of a regular covariance, relative to its trace.
const MAX_ASYMMETRY: f64 = 1e-9;
/// Smallest `det / trace^3` of a regular covariance.
const MIN_CONDITIONING: f64 = 1e-6;
/// Smallest cell edge (metres), so that cell coordinates stay far inside `i64`.
const MIN_CELL: f64 = 1e-6;

/// Classes with at most this many nodes are scanned (with the pair bound) instead of querying
/// their grid: cheaper than visiting cells.
const SCAN_CLASS_SIZE: usize = 24;

/// Bits per axis of a packed cell key.
const KEY_BITS: u32 = 21;
/// Cells per axis before packed keys repeat.
const KEY_PERIOD: i64 = 1 << KEY_BITS;

/// A cell's packed key: its three coordinates modulo [`KEY_PERIOD`], 21 bits each. Cells
/// `KEY_PERIOD` apart on an axis share a key, and so a list: that only adds nodes to a query's
/// tests (the pair test rejects them), and a query spanning fewer than `KEY_PERIOD` cells per
/// axis visits each key once. One `u64` hashes and compares faster than three `i64`s.
type CellKey = u64;

#[derive(Clone, Copy, Debug, Default)]
enum Place {
    /// Not in a grid (a free slot, or a node of a class without a grid).
    #[default]
    Absent,
    /// In the grid of its class.
    Regular { key: CellKey, position: u32 },
    /// In the irregular list of its class's grid.
    Irregular { position: u32 },
    /// Added by the current frame to a class that has a grid, not in the grid yet: at
    /// `position` in the index's pending list until [`CandidateIndex::insert_pending`].
    Pending { position: u32 },
}

/// Per slot: the trace of a regular node (NaN for an irregular one; stale for free slots) and
/// its place in its class's grid.
#[derive(Clone, Copy, Debug)]
struct NodeEntry {
    trace: f64,
    place: Place,
}

impl Default for NodeEntry {
    fn default() -> Self {
        Self {
            trace: f64::NAN,
            place: Place::Absent,
        }
    }
}

/// A regular node in a cell: what the pair test needs, next to the slot, so that a query reads
/// one list per cell and no per-slot arrays for the nodes it skips.
#[derive(Clone, Copy, Debug)]
struct Entry {
    mean: glam::DVec3,
    trace: f64,
    slot: u32,
}

#[derive(Clone, Debug, Default)]
struct ClassGrid {
    /// The inverse of the cell edge (per metre): cell coordinates are computed with a
    /// multiplication (a division per axis was 20 % of an insertion's time).
    inverse_edge: f64,
    /// At least the largest trace of a regular node of the class.
    max_trace: f64,
    /// The largest trace when the grid was built.
    built_trace: f64,
    /// Regular insertions since the grid was built.
    inserts: usize,
    regular: usize,
    cells: KeyMap<CellKey, Vec<Entry>>,
    /// The box of cell coordinates of every insertion since the grid was built (it never
    /// shrinks before a rebuild): queries visit only the cells inside it. A room's nodes fill
    /// one or two cells in height, so a query's cube would otherwise look up many empty cells
    /// above and below (docs/fross-performance.md section 5).
    occupied: [[i64; 3]; 2],
    irregular: Vec<u32>,
    /// Emptied cell lists, reused by new cells (no allocation when a node moves between cells
    /// or the grid is rebuilt).
    spare: Vec<Vec<Entry>>,
}

/// The candidate index of a [`crate::SceneGraph`]: the trace of every node and, for classes
/// that have grown past [`SCAN_CLASS_SIZE`] nodes, a grid by mean. Small classes (most of them
/// in a room) cost one trace per insertion and nothing else.
#[derive(Clone, Debug)]
pub(crate) struct CandidateIndex {
    /// `4 L (1 + MARGIN)`, or `None` when nothing is pruned.
    radius_factor: Option<f64>,
    /// Per slot: its trace and place (one array: one cache line per node, not two).
    nodes: Vec<NodeEntry>,
    grids: KeyMap<u32, ClassGrid>,
    /// The current frame's new nodes of classes with a grid, (class, slot): queries scan them
    /// besides the grid. Most new nodes are re-detections that merge at once, so they are
    /// never inserted into a grid and removed again (docs/fross-performance.md section 5).
    pending: Vec<(u32, u32)>,
    scratch: Vec<u32>,
}

/// The trace of a regular covariance, `None` for an irregular node.
fn regular_trace(g: &Gaussian) -> Option<f64> {
    let m = &g.mean;
    if !(m.is_finite() && m.abs().max_element() <= MAX_MAGNITUDE) {
        return None;
    }
    let c = g.covariance.to_cols_array_2d(); // c[col][row]
    if c.iter().flatten().any(|v| !v.is_finite()) {
        return None;
    }
    let trace = c[0][0] + c[1][1] + c[2][2];
    if !(c[0][0] > 0.0 && c[1][1] > 0.0 && c[2][2] > 0.0)
        || c[0][0].max(c[1][1]).max(c[2][2]) > MAX_MAGNITUDE
    {
        return None;
    }
    let asymmetry = (c[0][1] - c[1][0])
        .abs()
        .max((c[0][2] - c[2][0]).abs())
        .max((c[1][2] - c[2][1]).abs());
    if asymmetry > MAX_ASYMMETRY * trace {
        return None;
    }
    let minor = c[0][0] * c[1][1] - c[0][1] * c[1][0];
    let det = crate::hellinger::determinant(&g.covariance);
    if !(minor > 0.0 && det > 0.0 && det >= MIN_CONDITIONING * trace * trace * trace) {
        return None;
    }
    Some(trace)
}

/// `floor(v)` as an integer for `|v| < 2^62`. `f64::floor` is a libm call on baseline x86-64
/// (no SSE4.1 `roundsd`), measured at 3 % of a 10,000-node update.
fn floor_to_i64(v: f64) -> i64 {
    let t = v as i64; // truncates toward zero
    t - i64::from((t as f64) > v)
}

/// The cell coordinates of `p`, for cells of edge `1 / inverse_edge` (regular means are within
/// 10^6 m, query boxes within a few 10^3 m of them, and edges at least 10^-6 m, so every
/// coordinate is far below 2^62 in magnitude). Monotone in each coordinate, which is all a
/// query needs: the cells between those of a box's corners hold every mean inside the box.
fn cell_of(p: glam::DVec3, inverse_edge: f64) -> [i64; 3] {
    let c = p * inverse_edge;
    [floor_to_i64(c.x), floor_to_i64(c.y), floor_to_i64(c.z)]
}

/// The packed key of a cell, its bits mixed by a bijection (xor-shifts and an odd multiplier),
/// so that distinct packed cells keep distinct keys. The map's multiplicative hash carries a
/// key's low bits only upward, and the hash table picks buckets by the low bits: unmixed, every
/// cell with the same `x` would share a bucket (measured: a class grid rebuild of 67 nodes took
/// 25 us).
fn key_of(cell: [i64; 3]) -> CellKey {
    let axis = |c: i64| (c & (KEY_PERIOD - 1)) as u64;
    let mut k = axis(cell[0]) | axis(cell[1]) << KEY_BITS | axis(cell[2]) << (2 * KEY_BITS);
    k ^= k >> 31;
    k = k.wrapping_mul(0x9e37_79b9_7f4a_7c15);
    k ^ (k >> 29)
}

impl ClassGrid {
    /// Appends `entry` to the list of cell `cell`, whose key is returned with the entry's
    /// position (a spare list for a new cell).
    fn push(&mut self, cell: [i64; 3], entry: Entry) -> (CellKey, u32) {
        let [lo, hi] = &mut self.occupied;
        for a in 0..3 {
            lo[a] = lo[a].min(cell[a]);
            hi[a] = hi[a].max(cell[a]);
        }
        let key = key_of(cell);
        let spare = &mut self.spare;
        let list = self
            .cells
            .entry(key)
            .or_insert_with(|| spare.pop().unwrap_or_default());
        list.push(entry);
        (key, (list.len() - 1) as u32)
    }
}

impl CandidateIndex {
    /// An empty index for merges below `threshold`.
    pub(crate) fn new(threshold: f64) -> Self {
        let log_bound = -(1.0 - threshold * threshold).ln();
        let radius_factor = (threshold > 0.0
            && threshold < 1.0
            && log_bound.is_finite()
            && log_bound >= MIN_LOG_BOUND)
            .then_some(4.0 * log_bound * (1.0 + MARGIN));
        Self {
            radius_factor,
            nodes: Vec::new(),
            grids: KeyMap::default(),
            pending: Vec::new(),
            scratch: Vec::new(),
        }
    }

    /// Whether the index prunes at all (else every same-class node is a candidate).
    #[cfg(test)]
    pub(crate) fn prunes(&self) -> bool {
        self.radius_factor.is_some()
    }

    /// How many classes have a grid.
    #[cfg(test)]
    pub(crate) fn grids(&self) -> usize {
        self.grids.len()
    }

    /// Adds the node in `slot` (class `class`, Gaussian `gaussians[slot]`).
    pub(crate) fn insert(&mut self, slot: u32, class: u32, gaussians: &[Gaussian]) {
        let Some(factor) = self.radius_factor else {
            return;
        };
        self.set_entry(slot, Place::Absent, gaussians);
        self.insert_into_grid(slot, class, factor, gaussians);
    }

    /// Records the trace of the node in `slot` and its place (the slot's entry created if new).
    fn set_entry(&mut self, slot: u32, place: Place, gaussians: &[Gaussian]) {
        let s = slot as usize;
        if self.nodes.len() <= s {
            self.nodes.resize(s + 1, NodeEntry::default());
        }
        self.nodes[s] = NodeEntry {
            trace: regular_trace(&gaussians[s]).unwrap_or(f64::NAN),
            place,
        };
    }

    /// Adds the node in `slot` (its entry set) to its class's grid, if the class has one.
    fn insert_into_grid(&mut self, slot: u32, class: u32, factor: f64, gaussians: &[Gaussian]) {
        if let Some(grid) = self.grids.get_mut(&class) {
            grid_insert(
                grid,
                &mut self.nodes,
                &mut self.scratch,
                slot,
                factor,
                gaussians,
            );
        }
    }

    /// Adds a node of the current frame: like [`Self::insert`], except that in a class with a
    /// grid the node waits in the pending list (found by every query of its class) until
    /// [`Self::insert_pending`], which the graph calls once the frame's merges are done.
    pub(crate) fn insert_new(&mut self, slot: u32, class: u32, gaussians: &[Gaussian]) {
        if self.radius_factor.is_none() {
            return;
        }
        let place = if self.grids.contains_key(&class) {
            self.pending.push((class, slot));
            Place::Pending {
                position: (self.pending.len() - 1) as u32,
            }
        } else {
            Place::Absent
        };
        self.set_entry(slot, place, gaussians);
    }

    /// Moves the pending nodes (those of the frame still live) into their class grids.
    pub(crate) fn insert_pending(&mut self, gaussians: &[Gaussian]) {
        let Some(factor) = self.radius_factor else {
            return;
        };
        let mut pending = std::mem::take(&mut self.pending);
        for (class, slot) in pending.drain(..) {
            self.nodes[slot as usize].place = Place::Absent;
            self.insert_into_grid(slot, class, factor, gaussians);
        }
        // The list's capacity is kept for the next frame.
        self.pending = pending;
    }

    /// Takes the node in `slot` of class `class` to its new Gaussian `gaussians[slot]` (a merge
    /// survivor): what [`Self::remove`] then [`Self::insert`] do, but a regular node that stays
    /// regular and in its cell is rewritten where it is (one cell lookup instead of a removal
    /// and an insertion, and no insertion counted towards the next rebuild: the cell lists are
    /// unchanged). Per re-detection the merge survivor moves this way, most often within its
    /// cell (docs/fross-performance.md section 5).
    pub(crate) fn update(&mut self, slot: u32, class: u32, gaussians: &[Gaussian]) {
        let s = slot as usize;
        if let (Some(node), Some(grid)) = (self.nodes.get_mut(s), self.grids.get_mut(&class))
            && let Place::Regular { key, position } = node.place
            && let Some(trace) = regular_trace(&gaussians[s])
            && trace <= 4.0 * grid.built_trace
        {
            let mean = gaussians[s].mean;
            if key_of(cell_of(mean, grid.inverse_edge)) == key
                && let Some(entry) = grid
                    .cells
                    .get_mut(&key)
                    .and_then(|list| list.get_mut(position as usize))
            {
                *entry = Entry { mean, trace, slot };
                node.trace = trace;
                grid.max_trace = grid.max_trace.max(trace);
                return;
            }
        }
        self.remove(slot, class);
        self.insert(slot, class, gaussians);
    }

    /// Removes the node in `slot` of class `class`.
    pub(crate) fn remove(&mut self, slot: u32, class: u32) {
        let Some(node) = self.nodes.get_mut(slot as usize) else {
            return;
        };
        let old = std::mem::take(&mut node.place);
        match old {
            Place::Absent => return,
            Place::Pending { position } => {
                self.pending.swap_remove(position as usize);
                if let Some(&(_, moved)) = self.pending.get(position as usize) {
                    self.nodes[moved as usize].place = Place::Pending { position };
                }
                return;
            }
            _ => {}
        }
        let Some(grid) = self.grids.get_mut(&class) else {
            return;
        };
        match old {
            Place::Absent | Place::Pending { .. } => {}
            Place::Irregular { position } => {
                grid.irregular.swap_remove(position as usize);
                if let Some(&moved) = grid.irregular.get(position as usize) {
                    self.nodes[moved as usize].place = Place::Irregular { position };
                }
            }
            Place::Regular { key, position } => {
                grid.regular -= 1;
                if let Some(list) = grid.cells.get_mut(&key) {
                    list.swap_remove(position as usize);
                    if let Some(moved) = list.get(position as usize)
                        && let Place::Regular { position: p, .. } =
                            &mut self.nodes[moved.slot as usize].place
                    {
                        *p = position;
                    }
                    if list.is_empty()
                        && let Some(list) = grid.cells.remove(&key)
                    {
                        grid.spare.push(list);
                    }
                }
            }
        }
    }

    /// Calls `visit` with every node of `i`'s class (not `i`) whose Hellinger distance to `i`
    /// may be below the threshold, each once, in no particular order. `members` is the class's
    /// slot list (`i` among them); a class of more than [`SCAN_CLASS_SIZE`] nodes gets its grid
    /// here, built from `members`.
    pub(crate) fn for_each_candidate(
        &mut self,
        i: u32,
        class: u32,
        members: &[u32],
        gaussians: &[Gaussian],
        mut visit: impl FnMut(u32),
    ) {
        let trace = self.nodes.get(i as usize).map_or(f64::NAN, |n| n.trace);
        let Some(factor) = self.radius_factor.filter(|_| !trace.is_nan()) else {
            members.iter().filter(|&&k| k != i).for_each(|&k| visit(k));
            return;
        };
        let mean = gaussians[i as usize].mean;
        // The pair bound; irregular nodes (NaN trace) are always candidates.
        let may_merge = |nodes: &[NodeEntry], k: u32| {
            let trace_k = nodes[k as usize].trace;
            trace_k.is_nan()
                || (gaussians[k as usize].mean - mean).length_squared() < factor * (trace + trace_k)
        };
        if members.len() <= SCAN_CLASS_SIZE {
            for &k in members {
                if k != i && may_merge(&self.nodes, k) {
                    visit(k);
                }
            }
            return;
        }
        // One lookup of the class grid, built here from `members` the first time.
        let grid = match self.grids.entry(class) {
            std::collections::hash_map::Entry::Occupied(entry) => entry.into_mut(),
            std::collections::hash_map::Entry::Vacant(entry) => {
                let mut grid = ClassGrid::default();
                let mut regular = std::mem::take(&mut self.scratch);
                regular.clear();
                for &k in members {
                    let node = &mut self.nodes[k as usize];
                    if node.trace.is_nan() {
                        node.place = Place::Irregular {
                            position: grid.irregular.len() as u32,
                        };
                        grid.irregular.push(k);
                    } else {
                        regular.push(k);
                    }
                }
                grid.regular = regular.len();
                rebuild(&mut grid, &mut self.nodes, &regular, factor, gaussians);
                self.scratch = regular;
                entry.insert(grid)
            }
        };
        let grid = &*grid;
        for &k in &grid.irregular {
            visit(k);
        }
        for &(c, k) in &self.pending {
            if c == class && k != i && may_merge(&self.nodes, k) {
                visit(k);
            }
        }
        let mut test = |e: &Entry| {
            if e.slot != i && (e.mean - mean).length_squared() < factor * (trace + e.trace) {
                visit(e.slot);
            }
        };
        let half_width = (factor * (trace + grid.max_trace)).sqrt();
        let [occupied_lo, occupied_hi] = grid.occupied;
        let lo = cell_of(mean - half_width, grid.inverse_edge);
        let hi = cell_of(mean + half_width, grid.inverse_edge);
        let lo: [i64; 3] = std::array::from_fn(|a| lo[a].max(occupied_lo[a]));
        let hi: [i64; 3] = std::array::from_fn(|a| hi[a].min(occupied_hi[a]));
        // Empty (0) when the cube misses the occupied box, which is empty itself when the grid
        // holds no regular node (then `lo` is `i64::MAX` and `hi` `i64::MIN`).
        let span = |a: usize| if hi[a] < lo[a] { 0 } else { hi[a] - lo[a] + 1 };
        let spans = [span(0), span(1), span(2)];
        // Scan the occupied cells when that is cheaper, or when packed keys would repeat.
        if spans.iter().any(|&s| s >= KEY_PERIOD)
            || spans.iter().map(|&s| s as u128).product::<u128>() > grid.cells.len() as u128
        {
            grid.cells.values().flatten().for_each(test);
            return;
        }
        for x in lo[0]..=hi[0] {
            for y in lo[1]..=hi[1] {
                for z in lo[2]..=hi[2] {
                    if let Some(list) = grid.cells.get(&key_of([x, y, z])) {
                        list.iter().for_each(&mut test);
                    }
                }
            }
        }
    }
}

/// Adds `slot` (its trace already in `traces`) to its class's grid, rebuilding the grid when its
/// largest trace has quadrupled or after four times as many insertions as it has regular nodes.
fn grid_insert(
    grid: &mut ClassGrid,
    nodes: &mut [NodeEntry],
    scratch: &mut Vec<u32>,
    slot: u32,
    factor: f64,
    gaussians: &[Gaussian],
) {
    let s = slot as usize;
    let trace = nodes[s].trace;
    if trace.is_nan() {
        nodes[s].place = Place::Irregular {
            position: grid.irregular.len() as u32,
        };
        grid.irregular.push(slot);
        return;
    }
    grid.inserts += 1;
    grid.regular += 1;
    grid.max_trace = grid.max_trace.max(trace);
    if grid.cells.is_empty()
        || grid.max_trace > 4.0 * grid.built_trace
        || grid.inserts > 4 * grid.regular.max(16)
    {
        // Rebuild, the new node with the others.
        scratch.clear();
        scratch.extend(grid.cells.values().flatten().map(|e| e.slot));
        scratch.push(slot);
        rebuild(grid, nodes, scratch, factor, gaussians);
        return;
    }
    let mean = gaussians[s].mean;
    let (key, position) = grid.push(
        cell_of(mean, grid.inverse_edge),
        Entry { mean, trace, slot },
    );
    nodes[s].place = Place::Regular { key, position };
}

/// Rebuilds a class grid over the regular nodes `regular`: the largest trace is recomputed and
/// the cell edge set to the query half-width of a node with that trace.
fn rebuild(
    grid: &mut ClassGrid,
    nodes: &mut [NodeEntry],
    regular: &[u32],
    factor: f64,
    gaussians: &[Gaussian],
) {
    for (_, mut list) in grid.cells.drain() {
        list.clear();
        grid.spare.push(list);
    }
    let max_trace = regular
        .iter()
        .map(|&k| nodes[k as usize].trace)
        .fold(0.0f64, f64::max);
    grid.max_trace = max_trace;
    grid.built_trace = max_trace;
    grid.inverse_edge = 1.0 / (2.0 * (factor * 2.0 * max_trace).sqrt()).max(MIN_CELL);
    grid.inserts = 0;
    grid.occupied = [[i64::MAX; 3], [i64::MIN; 3]];
    for &slot in regular {
        let mean = gaussians[slot as usize].mean;
        let trace = nodes[slot as usize].trace;
        let (key, position) = grid.push(
            cell_of(mean, grid.inverse_edge),
            Entry { mean, trace, slot },
        );
        nodes[slot as usize].place = Place::Regular { key, position };
    }
}

#[cfg(test)]
mod tests {
    use glam::{DMat3, DQuat, DVec3};

    use super::*;
    use crate::hellinger::hellinger;
    use crate::test_rng::Rng;

    /// Rotated, anisotropic covariances as lifting makes them (`R S R^T`, slightly asymmetric
    /// in floating point), a few degenerate ones, means in clusters so that many pairs are near
    /// the threshold.
    fn gaussian(rng: &mut Rng) -> Gaussian {
        let centre = DVec3::new((rng.next() * 4.0).floor(), (rng.next() * 4.0).floor(), 0.0);
        let mean = centre + DVec3::new(rng.next(), rng.next(), rng.next()) * 0.8;
        let scale = 10f64.powf(-3.0 + 3.0 * rng.next());
        let diagonal = DVec3::new(rng.next(), rng.next(), rng.next()) * scale + 1e-4 * scale;
        let rotation = DMat3::from_quat(
            DQuat::from_euler(
                glam::EulerRot::XYZ,
                rng.next() * 6.0,
                rng.next() * 6.0,
                rng.next() * 6.0,
            )
            .normalize(),
        );
        let mut covariance = rotation * DMat3::from_diagonal(diagonal) * rotation.transpose();
        match (rng.next() * 40.0) as u32 {
            0 => covariance = DMat3::ZERO,
            1 => covariance.x_axis = DVec3::ZERO,
            2 => covariance *= -1.0,
            _ => {}
        }
        Gaussian::new(mean, covariance)
    }

    /// Every same-class node whose computed distance is below the threshold, or NaN, is
    /// visited, through insertions (pending or direct), merges (in-place updates, or remove +
    /// insert with a new Gaussian), removals and rebuilds; for thresholds from 0.05 to 0.99
    /// (and 1.0, where nothing is pruned).
    #[test]
    fn visits_every_node_that_may_merge() {
        let mut rng = Rng(0x1234_5678_9abc_def1);
        for threshold in [0.05, 0.3, 0.6, 0.85, 0.95, 0.99, 1.0] {
            let mut index = CandidateIndex::new(threshold);
            assert_eq!(index.prunes(), threshold < 1.0);
            let mut gaussians: Vec<Gaussian> = Vec::new();
            let mut classes: Vec<u32> = Vec::new();
            let mut alive: Vec<bool> = Vec::new();
            let mut pruned = 0usize;
            for step in 0..300 {
                // Insert a node, or replace one (a merge), or remove one.
                let action = rng.next();
                let live: Vec<u32> = (0..gaussians.len() as u32)
                    .filter(|&s| alive[s as usize])
                    .collect();
                if action < 0.6 || live.is_empty() {
                    let slot = gaussians.len() as u32;
                    gaussians.push(gaussian(&mut rng));
                    classes.push((rng.next() * 3.0) as u32);
                    alive.push(true);
                    // As a frame's new node (pending while the class has a grid) or directly.
                    if rng.next() < 0.5 {
                        index.insert_new(slot, classes[slot as usize], &gaussians);
                    } else {
                        index.insert(slot, classes[slot as usize], &gaussians);
                    }
                } else {
                    let slot = live[(rng.next() * live.len() as f64) as usize];
                    let class = classes[slot as usize];
                    if action < 0.7 {
                        // A merge survivor: a small move (mostly within its cell), sometimes
                        // a much larger covariance (past the rebuild bound).
                        let g = gaussians[slot as usize];
                        let grow = if rng.next() < 0.2 { 8.0 } else { 1.05 };
                        gaussians[slot as usize] = Gaussian::new(
                            g.mean + DVec3::new(rng.next(), rng.next(), rng.next()) * 0.01,
                            g.covariance * grow,
                        );
                        index.update(slot, class, &gaussians);
                    } else if action < 0.85 {
                        gaussians[slot as usize] = gaussian(&mut rng);
                        if action < 0.78 {
                            index.update(slot, class, &gaussians);
                        } else {
                            index.remove(slot, class);
                            index.insert(slot, class, &gaussians);
                        }
                    } else {
                        index.remove(slot, class);
                        alive[slot as usize] = false;
                    }
                }
                if step % 7 == 0 {
                    index.insert_pending(&gaussians);
                }
                if step % 13 != 0 {
                    continue;
                }
                for i in 0..gaussians.len() as u32 {
                    if !alive[i as usize] {
                        continue;
                    }
                    let class = classes[i as usize];
                    let members: Vec<u32> = (0..gaussians.len() as u32)
                        .filter(|&k| alive[k as usize] && classes[k as usize] == class)
                        .collect();
                    let mut visited = Vec::new();
                    index.for_each_candidate(i, class, &members, &gaussians, |k| visited.push(k));
                    let mut sorted = visited.clone();
                    sorted.sort_unstable();
                    sorted.dedup();
                    assert_eq!(sorted.len(), visited.len(), "each candidate once");
                    for &k in &members {
                        if k == i {
                            continue;
                        }
                        let d = hellinger(&gaussians[i as usize], &gaussians[k as usize]);
                        let must = d.is_nan() || d < threshold;
                        assert!(
                            !must || visited.contains(&k),
                            "threshold {threshold}: {k} at {d} not visited from {i}"
                        );
                        assert!(members.contains(&k));
                        pruned += usize::from(!visited.contains(&k));
                    }
                    assert!(visited.iter().all(|k| members.contains(k) && *k != i));
                }
            }
            if threshold < 1.0 {
                assert!(
                    pruned > 0,
                    "threshold {threshold}: the index pruned nothing"
                );
                assert!(
                    index.grids() > 0,
                    "threshold {threshold}: no class grid was built"
                );
            }
        }
    }
}
