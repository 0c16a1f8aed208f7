//! One-to-one matching of predicted nodes to ground-truth objects (docs/fross-spec.md section 4).
//!
//! 1. For each predicted node with sample points `P`: each point's nearest ground-truth point
//!    within the radius (0.1 m); `count[g]` = how many of `P`'s points have theirs in object `g`,
//!    `share[g] = count[g] / |P|`.
//! 2. Objects ordered by count, largest first, ties the later object first; `a` the first and
//!    `b` the second. The node matches `a` if `share[a] >= 0.5` and `share[b] / share[a] <= 0.75`.
//! 3. Each object takes, among the nodes that matched it, the one with the largest count (the
//!    first node on ties).

use kiddo::{ImmutableKdTree, SquaredEuclidean};

use super::{GtScene, PredictedNode};

/// Parameters of the matching.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MatchOptions {
    /// Largest distance from a sample point to its nearest ground-truth point, in metres (0.1).
    pub radius_meters: f64,
    /// Smallest share of a node's points in its best object (0.5).
    pub min_share: f64,
    /// Largest ratio of the second-best object's share to the best's (0.75).
    pub max_second_ratio: f64,
}

impl Default for MatchOptions {
    fn default() -> Self {
        Self {
            radius_meters: 0.1,
            min_share: 0.5,
            max_second_ratio: 0.75,
        }
    }
}

/// The matching of one scene.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SceneMatch {
    /// For each ground-truth object (index into `GtScene::objects`), its node (index into the
    /// predicted nodes), if any.
    pub object_to_node: Vec<Option<usize>>,
    /// For each node, the object it matched in step 2 and its point count there (before the
    /// one-to-one step 3).
    pub node_candidate: Vec<Option<(usize, u32)>>,
    /// For each ground-truth object, the node with the most sample points on it (points whose
    /// nearest ground-truth point within the radius is the object's) and that count, matched or
    /// not (the first node on ties): where an unmatched object's points went.
    pub dominant_node: Vec<Option<(usize, u32)>>,
}

/// Matches a scene's predicted nodes to its ground-truth objects.
#[must_use]
pub fn match_scene(gt: &GtScene, nodes: &[PredictedNode], options: &MatchOptions) -> SceneMatch {
    let object_count = gt.objects.len();
    let mut result = SceneMatch {
        object_to_node: vec![None; object_count],
        node_candidate: vec![None; nodes.len()],
        dominant_node: vec![None; object_count],
    };
    if gt.points.is_empty() || object_count == 0 {
        return result;
    }
    let tree: ImmutableKdTree<f64, 3> = ImmutableKdTree::new_from_slice(&gt.points);
    let radius_squared = options.radius_meters * options.radius_meters;
    let mut counts = vec![0u32; object_count];
    let mut touched: Vec<usize> = Vec::new();
    for (node_index, node) in nodes.iter().enumerate() {
        if node.points.is_empty() {
            continue;
        }
        for point in &node.points {
            let nearest = tree.nearest_one::<SquaredEuclidean>(point);
            if nearest.distance > radius_squared {
                continue;
            }
            let Some(&object) = usize::try_from(nearest.item)
                .ok()
                .and_then(|i| gt.point_objects.get(i))
            else {
                continue;
            };
            let object = object as usize;
            if object >= object_count {
                continue;
            }
            if counts[object] == 0 {
                touched.push(object);
            }
            counts[object] += 1;
        }
        // Order by (count, index) descending: ties put the later object first.
        let mut first: Option<(u32, usize)> = None;
        let mut second: Option<(u32, usize)> = None;
        for &object in &touched {
            let key = (counts[object], object);
            if first.is_none_or(|f| key > f) {
                second = first;
                first = Some(key);
            } else if second.is_none_or(|s| key > s) {
                second = Some(key);
            }
        }
        // Objects with a zero count only matter as the second: their share is 0.
        let total = node.points.len() as f64;
        if let Some((count_a, a)) = first {
            let share_a = f64::from(count_a) / total;
            let share_b = second.map_or(0.0, |(count_b, _)| f64::from(count_b) / total);
            if share_a >= options.min_share && share_b / share_a <= options.max_second_ratio {
                result.node_candidate[node_index] = Some((a, count_a));
            }
        }
        for &object in &touched {
            let dominant = &mut result.dominant_node[object];
            if dominant.is_none_or(|(_, c)| counts[object] > c) {
                *dominant = Some((node_index, counts[object]));
            }
            counts[object] = 0;
        }
        touched.clear();
    }
    // One-to-one: the largest count, the first node on ties.
    let mut best: Vec<Option<(u32, usize)>> = vec![None; object_count];
    for (node_index, candidate) in result.node_candidate.iter().enumerate() {
        if let Some((object, count)) = *candidate
            && best[object].is_none_or(|(c, _)| count > c)
        {
            best[object] = Some((count, node_index));
        }
    }
    for (slot, b) in result.object_to_node.iter_mut().zip(best) {
        *slot = b.map(|(_, node)| node);
    }
    result
}
