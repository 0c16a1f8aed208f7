//! Relationship suggestions from the objects' geometry (oriented boxes of `info_semantic.json`
//! or mesh extents, Replica world frame, z up), each with its reason in words.
//!
//! Rules, for an ordered pair (a, b) of boxes; "outline" is the convex hull of b's box
//! projected on the floor plane, "bottom"/"top" the lowest/highest z of a box:
//! - `a in b`: a's centre and all its corners inside b's box grown by [`Thresholds::in_margin_m`],
//!   and a smaller than b;
//! - `a on b`: a's centre inside b's outline, a's bottom within `[-on_below_m, on_above_m]` of b's
//!   top, a's footprint smaller than b's;
//! - `a above b`: a's centre inside b's outline, a's bottom more than `on_above_m` and at most
//!   `above_max_m` above b's top (the `above` inverse rule adds `b under a` when accepted);
//! - `a near b` (one suggestion per unordered pair): the gap between their boxes is below
//!   `near_m` and none of the rules above holds either way.

use std::collections::{BTreeMap, BTreeSet};

use glam::{DVec2, DVec3};

use schema::info_semantic::WorldBox;

/// Distances of the rules, in metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Thresholds {
    /// How far a's bottom may sink into b's top for `on`.
    pub on_below_m: f64,
    /// How far a's bottom may float above b's top for `on`.
    pub on_above_m: f64,
    /// The largest vertical gap for `above`.
    pub above_max_m: f64,
    /// The largest box gap for `near`.
    pub near_m: f64,
    /// Growth of the container's box for `in`.
    pub in_margin_m: f64,
}

impl Default for Thresholds {
    fn default() -> Self {
        Self {
            on_below_m: 0.03,
            on_above_m: 0.05,
            above_max_m: 1.5,
            near_m: 0.3,
            in_margin_m: 0.02,
        }
    }
}

/// The nearly horizontal triangles of one instance's mesh (world frame): tops that can carry
/// things (`up`) and undersides (`down`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Surfaces {
    /// Upward-facing triangles.
    pub up: Vec<[DVec3; 3]>,
    /// Downward-facing triangles.
    pub down: Vec<[DVec3; 3]>,
}

/// Surfaces per instance id.
pub type MeshSurfaces = BTreeMap<u32, Surfaces>;

/// Whether `p` lies in the floor-plane projection of triangle `t` (either winding).
fn in_triangle_xy(t: &[DVec3; 3], p: DVec2) -> bool {
    let (a, b, c) = (t[0].truncate(), t[1].truncate(), t[2].truncate());
    let d1 = cross(a, b, p);
    let d2 = cross(b, c, p);
    let d3 = cross(c, a, p);
    let neg = d1 < 0.0 || d2 < 0.0 || d3 < 0.0;
    let pos = d1 > 0.0 || d2 > 0.0 || d3 > 0.0;
    !(neg && pos)
}

fn mean_z(t: &[DVec3; 3]) -> f64 {
    (t[0].z + t[1].z + t[2].z) / 3.0
}

impl Surfaces {
    /// The height of the highest upward surface under `p` at or below `max_z`.
    fn support_under(&self, p: DVec2, max_z: f64) -> Option<f64> {
        self.up
            .iter()
            .filter(|t| in_triangle_xy(t, p))
            .map(mean_z)
            .filter(|z| *z <= max_z)
            .max_by(f64::total_cmp)
    }

    /// Whether some of the mesh lies over `p`, higher than `z`.
    fn covers(&self, p: DVec2, z: f64) -> bool {
        self.up
            .iter()
            .chain(&self.down)
            .any(|t| mean_z(t) > z && in_triangle_xy(t, p))
    }
}

/// One proposed relationship.
#[derive(Clone, Debug, PartialEq)]
pub struct Suggestion {
    /// Subject id.
    pub subject: u32,
    /// Predicate (a Visual Genome predicate).
    pub predicate: &'static str,
    /// Object id.
    pub object: u32,
    /// Why, in words.
    pub reason: String,
}

impl Suggestion {
    /// `subject predicate object`.
    #[must_use]
    pub fn text(&self) -> String {
        format!("{} {} {}", self.subject, self.predicate, self.object)
    }
}

/// The geometry of one object, precomputed once.
#[derive(Clone, Debug)]
struct Shape {
    id: u32,
    obb: WorldBox,
    min: DVec3,
    max: DVec3,
    hull: Vec<DVec2>,
    area_m2: f64,
}

fn cross(o: DVec2, a: DVec2, b: DVec2) -> f64 {
    (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
}

/// Convex hull (counter-clockwise, Andrew's monotone chain).
fn convex_hull(mut points: Vec<DVec2>) -> Vec<DVec2> {
    points.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    points.dedup_by(|a, b| (*a - *b).length_squared() < 1e-18);
    if points.len() < 3 {
        return points;
    }
    let mut hull: Vec<DVec2> = Vec::with_capacity(points.len() * 2);
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &DVec2>> = if pass == 0 {
            Box::new(points.iter())
        } else {
            Box::new(points.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

fn polygon_area(hull: &[DVec2]) -> f64 {
    let n = hull.len();
    if n < 3 {
        return 0.0;
    }
    (0..n)
        .map(|i| {
            let (a, b) = (hull[i], hull[(i + 1) % n]);
            a.x * b.y - b.x * a.y
        })
        .sum::<f64>()
        .abs()
        * 0.5
}

fn inside_hull(hull: &[DVec2], p: DVec2) -> bool {
    let n = hull.len();
    if n < 3 {
        return false;
    }
    (0..n).all(|i| cross(hull[i], hull[(i + 1) % n], p) >= -1e-12)
}

impl Shape {
    fn new(id: u32, obb: WorldBox) -> Self {
        let (min, max) = obb.aabb();
        let hull = convex_hull(obb.corners().iter().map(|c| c.truncate()).collect());
        let area_m2 = polygon_area(&hull);
        Self {
            id,
            obb,
            min,
            max,
            hull,
            area_m2,
        }
    }

    /// Gap between the world-aligned bounds (0 when they touch or overlap).
    fn gap_m(&self, other: &Self) -> f64 {
        let d = (other.min - self.max)
            .max(self.min - other.max)
            .max(DVec3::ZERO);
        d.length()
    }

    fn contains_grown(&self, p: DVec3, margin_m: f64) -> bool {
        let local = self.obb.world_from_box.transpose() * (p - self.obb.center);
        let h = self.obb.half_extents + DVec3::splat(margin_m);
        local.x.abs() <= h.x && local.y.abs() <= h.y && local.z.abs() <= h.z
    }
}

fn cm(meters: f64) -> String {
    format!("{:.0} cm", meters.abs() * 100.0)
}

fn height_words(gap_m: f64) -> String {
    if gap_m >= 0.0 {
        format!("{} above", cm(gap_m))
    } else {
        format!("{} below", cm(gap_m))
    }
}

/// The shapes of the `eligible` objects' boxes, by id.
fn eligible_shapes(boxes: &BTreeMap<u32, WorldBox>, eligible: &BTreeSet<u32>) -> Vec<Shape> {
    boxes
        .iter()
        .filter(|(id, _)| eligible.contains(id))
        .map(|(id, b)| Shape::new(*id, *b))
        .collect()
}

/// Pairs of objects whose boxes are closer than `max_gap_m`, smaller id first, sorted.
#[must_use]
pub fn nearby_pairs(
    boxes: &BTreeMap<u32, WorldBox>,
    eligible: &BTreeSet<u32>,
    max_gap_m: f64,
) -> Vec<[u32; 2]> {
    let shapes = eligible_shapes(boxes, eligible);
    let mut out = Vec::new();
    for (i, a) in shapes.iter().enumerate() {
        for b in &shapes[i + 1..] {
            if a.gap_m(b) < max_gap_m {
                out.push([a.id, b.id]);
            }
        }
    }
    out
}

/// Proposes relationships between the `eligible` objects (those with a Visual Genome class).
/// `name` gives the word used for an id in the reasons. Sorted by subject, then object.
#[must_use]
pub fn suggest(
    boxes: &BTreeMap<u32, WorldBox>,
    surfaces: &MeshSurfaces,
    eligible: &BTreeSet<u32>,
    name: &dyn Fn(u32) -> String,
    th: &Thresholds,
) -> Vec<Suggestion> {
    let shapes = eligible_shapes(boxes, eligible);
    let mut out = Vec::new();
    // Unordered pairs already related by a vertical or containment rule (no `near` for them).
    let mut related: BTreeSet<[u32; 2]> = BTreeSet::new();
    let reach = th.above_max_m.max(th.near_m);
    for a in &shapes {
        for b in &shapes {
            if a.id == b.id || a.gap_m(b) > reach {
                continue;
            }
            let key = [a.id.min(b.id), a.id.max(b.id)];
            let (na, nb) = (name(a.id), name(b.id));
            let centre_xy = a.obb.center.truncate();
            // With b's mesh: the highest top of b under a's centre, near a's bottom.
            let mesh_support = surfaces.get(&b.id).and_then(|sb| {
                let z = sb.support_under(centre_xy, a.min.z + th.on_below_m)?;
                let gap = a.min.z - z;
                (gap <= th.on_above_m).then_some((gap, sb.covers(centre_xy, a.max.z)))
            });
            // in: inside b's box, unless b's mesh shows a resting on a top with nothing of b
            // over it (a cushion on a sofa's seat is inside the sofa's box, but on it).
            let corners_inside = a
                .obb
                .corners()
                .iter()
                .all(|c| b.contains_grown(*c, th.in_margin_m));
            let open_top = matches!(mesh_support, Some((_, false)));
            if corners_inside
                && b.contains_grown(a.obb.center, 0.0)
                && a.obb.volume() < b.obb.volume()
                && !open_top
            {
                let reason = if matches!(mesh_support, Some((_, true))) {
                    format!("{na} rests inside {nb}'s box, with {nb} over it")
                } else {
                    format!("{na}'s box lies entirely inside {nb}'s box")
                };
                out.push(Suggestion {
                    subject: a.id,
                    predicate: "in",
                    object: b.id,
                    reason,
                });
                related.insert(key);
                continue;
            }
            if let Some((gap, _)) = mesh_support
                && a.area_m2 < b.area_m2
            {
                out.push(Suggestion {
                    subject: a.id,
                    predicate: "on",
                    object: b.id,
                    reason: format!(
                        "{na}'s bottom {} a {nb} surface, over it",
                        height_words(gap)
                    ),
                });
                related.insert(key);
                continue;
            }
            let over = inside_hull(&b.hull, centre_xy);
            if !over {
                continue;
            }
            let gap_z = a.min.z - b.max.z;
            if gap_z >= -th.on_below_m
                && gap_z <= th.on_above_m
                && a.area_m2 < b.area_m2
                && !surfaces.contains_key(&b.id)
            {
                out.push(Suggestion {
                    subject: a.id,
                    predicate: "on",
                    object: b.id,
                    reason: format!(
                        "{na}'s bottom {} the {nb} top, inside its outline",
                        height_words(gap_z)
                    ),
                });
                related.insert(key);
            } else if gap_z > th.on_above_m && gap_z <= th.above_max_m {
                out.push(Suggestion {
                    subject: a.id,
                    predicate: "above",
                    object: b.id,
                    reason: format!(
                        "{na}'s bottom {} above the {nb} top, over its outline",
                        cm(gap_z)
                    ),
                });
                related.insert(key);
            }
        }
    }
    for (i, a) in shapes.iter().enumerate() {
        for b in &shapes[i + 1..] {
            let gap = a.gap_m(b);
            if gap < th.near_m && !related.contains(&[a.id.min(b.id), a.id.max(b.id)]) {
                let reason = if gap == 0.0 {
                    format!("{}'s and {}'s boxes touch", name(a.id), name(b.id))
                } else {
                    format!(
                        "{}'s and {}'s boxes are {} apart",
                        name(a.id),
                        name(b.id),
                        cm(gap)
                    )
                };
                out.push(Suggestion {
                    subject: a.id,
                    predicate: "near",
                    object: b.id,
                    reason,
                });
            }
        }
    }
    out.sort_by_key(|s| (s.subject, s.object));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn aabb(min: [f64; 3], max: [f64; 3]) -> WorldBox {
        WorldBox::axis_aligned(DVec3::from_array(min), DVec3::from_array(max))
    }

    fn setup() -> (BTreeMap<u32, WorldBox>, BTreeSet<u32>) {
        let mut boxes = BTreeMap::new();
        boxes.insert(1, aabb([0.0, 0.0, 0.0], [1.2, 0.8, 0.75])); // table
        boxes.insert(2, aabb([0.5, 0.3, 0.76], [0.58, 0.38, 0.86])); // cup, 1 cm above the top
        boxes.insert(3, aabb([1.3, 0.0, 0.0], [1.8, 0.5, 0.9])); // chair, 10 cm from the table
        boxes.insert(4, aabb([0.2, 0.2, 1.8], [0.8, 0.6, 1.9])); // lamp hanging 1.05 m over the table
        boxes.insert(5, aabb([3.0, 0.0, 0.0], [4.0, 1.0, 1.0])); // box
        boxes.insert(6, aabb([3.2, 0.2, 0.1], [3.5, 0.5, 0.4])); // ball inside the box
        boxes.insert(7, aabb([8.0, 8.0, 0.0], [9.0, 9.0, 1.0])); // far away
        let eligible = boxes.keys().copied().collect();
        (boxes, eligible)
    }

    #[test]
    fn geometry_rules() {
        let (boxes, eligible) = setup();
        let names = |id: u32| {
            ["", "table", "cup", "chair", "lamp", "box", "ball", "sofa"][id as usize].to_owned()
        };
        let s = suggest(
            &boxes,
            &MeshSurfaces::new(),
            &eligible,
            &names,
            &Thresholds::default(),
        );
        let texts: Vec<String> = s.iter().map(Suggestion::text).collect();
        assert_eq!(texts, vec!["1 near 3", "2 on 1", "4 above 1", "6 in 5"]);
        assert_eq!(
            s[1].reason,
            "cup's bottom 1 cm above the table top, inside its outline"
        );
        assert_eq!(s[0].reason, "table's and chair's boxes are 10 cm apart");
        assert_eq!(s[3].reason, "ball's box lies entirely inside box's box");
        assert_eq!(
            s[2].reason,
            "lamp's bottom 105 cm above the table top, over its outline"
        );
    }

    #[test]
    fn rotated_outline() {
        // A long thin shelf rotated 45 degrees about z; a point near the AABB corner but outside
        // the rotated outline is not "on" it.
        let r = glam::DMat3::from_rotation_z(std::f64::consts::FRAC_PI_4);
        let shelf = WorldBox {
            center: DVec3::new(0.0, 0.0, 0.5),
            half_extents: DVec3::new(1.0, 0.1, 0.5),
            world_from_box: r,
        };
        let mut boxes = BTreeMap::new();
        boxes.insert(1, shelf);
        boxes.insert(2, aabb([0.6, 0.6, 1.0], [0.7, 0.7, 1.1])); // over the diagonal: inside
        boxes.insert(3, aabb([0.55, -0.65, 1.0], [0.65, -0.55, 1.1])); // off-diagonal: outside
        let eligible = boxes.keys().copied().collect();
        let s = suggest(
            &boxes,
            &MeshSurfaces::new(),
            &eligible,
            &|i| i.to_string(),
            &Thresholds::default(),
        );
        assert!(s.iter().any(|x| x.text() == "2 on 1"));
        assert!(!s.iter().any(|x| x.text() == "3 on 1"));
    }

    /// Two triangles covering the rectangle `[x0, x1] x [y0, y1]` at height `z`.
    fn rect(x0: f64, y0: f64, x1: f64, y1: f64, z: f64) -> [[DVec3; 3]; 2] {
        let p = |x, y| DVec3::new(x, y, z);
        [
            [p(x0, y0), p(x1, y0), p(x1, y1)],
            [p(x0, y0), p(x1, y1), p(x0, y1)],
        ]
    }

    #[test]
    fn mesh_surfaces_tell_on_a_seat_from_in_a_shelf() {
        let mut boxes = BTreeMap::new();
        let mut surfaces = MeshSurfaces::new();
        // Sofa: seat top at 0.45 m, backrest up to 0.9 m at the back (y 0.8..1.0).
        boxes.insert(1, aabb([0.0, 0.0, 0.0], [2.0, 1.0, 0.9]));
        let mut sofa = Surfaces::default();
        sofa.up.extend(rect(0.0, 0.0, 2.0, 0.8, 0.45));
        sofa.up.extend(rect(0.0, 0.8, 2.0, 1.0, 0.9));
        surfaces.insert(1, sofa);
        // Cushion resting on the seat, inside the sofa's box.
        boxes.insert(2, aabb([0.5, 0.3, 0.45], [0.9, 0.7, 0.6]));
        // Shelf: boards at 0.0 (bottom), 0.4 and 0.8 (top); a book on the middle board.
        boxes.insert(3, aabb([3.0, 0.0, 0.0], [4.0, 0.4, 0.8]));
        let mut shelf = Surfaces::default();
        for z in [0.0, 0.4, 0.8] {
            shelf.up.extend(rect(3.0, 0.0, 4.0, 0.4, z));
        }
        shelf.down.extend(rect(3.0, 0.0, 4.0, 0.4, 0.78));
        surfaces.insert(3, shelf);
        boxes.insert(4, aabb([3.2, 0.1, 0.4], [3.25, 0.3, 0.65]));
        let eligible = boxes.keys().copied().collect();
        let names = |id: u32| ["", "sofa", "cushion", "shelf", "book"][id as usize].to_owned();
        let s = suggest(&boxes, &surfaces, &eligible, &names, &Thresholds::default());
        let texts: Vec<String> = s.iter().map(Suggestion::text).collect();
        assert_eq!(texts, vec!["2 on 1", "4 in 3"]);
        assert_eq!(
            s[0].reason,
            "cushion's bottom 0 cm above a sofa surface, over it"
        );
        assert_eq!(
            s[1].reason,
            "book rests inside shelf's box, with shelf over it"
        );
    }

    #[test]
    fn nearby_pairs_are_unordered_and_thresholded() {
        let (boxes, eligible) = setup();
        // Pairs with box gap < 0.3 m: table-cup (0.01), table-chair (0.10), box-ball (inside, 0).
        assert_eq!(
            nearby_pairs(&boxes, &eligible, 0.3),
            vec![[1, 2], [1, 3], [5, 6]]
        );
    }
}
