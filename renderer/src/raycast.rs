//! A CPU ray caster over a [`CpuMesh`]: the independent reference the GPU renderer's outputs
//! are checked against (closest hit, both faces, double precision, a bounding-volume hierarchy
//! so that a whole 960 x 540 image of a small scene casts in well under a second).

use glam::DVec3;

use crate::CpuMesh;

/// The closest hit of a ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayHit {
    /// Ray parameter of the hit: `origin + t * direction` (with a direction whose camera z is 1,
    /// `t` is the z-depth).
    pub t: f64,
    /// Index of the triangle hit in [`CpuMesh::triangles`].
    pub triangle: usize,
}

/// A node of the hierarchy: a box and either two children or a range of triangles.
#[derive(Clone, Copy, Debug)]
struct Node {
    min: DVec3,
    max: DVec3,
    /// Children `left, left + 1` when `count == 0`, else the first triangle of the leaf.
    first: u32,
    count: u32,
}

/// Triangles per leaf at most.
const LEAF_SIZE: usize = 4;

/// A ray caster over one mesh.
#[derive(Clone, Debug)]
pub struct RayCaster {
    corners: Vec<[DVec3; 3]>,
    /// Triangle indices, reordered so that every leaf holds a contiguous range.
    order: Vec<u32>,
    nodes: Vec<Node>,
}

fn bounds(corners: &[[DVec3; 3]], triangles: &[u32]) -> (DVec3, DVec3) {
    let mut min = DVec3::splat(f64::INFINITY);
    let mut max = DVec3::splat(f64::NEG_INFINITY);
    for &t in triangles {
        for p in corners[t as usize] {
            min = min.min(p);
            max = max.max(p);
        }
    }
    (min, max)
}

impl RayCaster {
    /// Builds the hierarchy (median splits along the longest axis of the centroids).
    #[must_use]
    pub fn new(mesh: &CpuMesh) -> Self {
        let corners: Vec<[DVec3; 3]> = mesh
            .triangles
            .iter()
            .map(|t| t.map(|v| mesh.positions[v as usize].as_dvec3()))
            .collect();
        let mut order: Vec<u32> = (0..corners.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * corners.len() / LEAF_SIZE + 1);
        let (min, max) = bounds(&corners, &order);
        nodes.push(Node {
            min,
            max,
            first: 0,
            count: order.len() as u32,
        });
        let mut stack = vec![(0_usize, 0_usize, order.len())];
        while let Some((node, start, end)) = stack.pop() {
            if end - start <= LEAF_SIZE {
                continue;
            }
            let slice = &mut order[start..end];
            let centroid = |t: u32| {
                let [a, b, c] = corners[t as usize];
                (a + b + c) / 3.0
            };
            let (cmin, cmax) = slice.iter().fold(
                (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
                |(lo, hi), &t| (lo.min(centroid(t)), hi.max(centroid(t))),
            );
            let extent = cmax - cmin;
            let axis = if extent.x >= extent.y && extent.x >= extent.z {
                0
            } else if extent.y >= extent.z {
                1
            } else {
                2
            };
            let mid = slice.len() / 2;
            slice.select_nth_unstable_by(mid, |&a, &b| {
                centroid(a)[axis].total_cmp(&centroid(b)[axis])
            });
            let left = nodes.len();
            for (s, e) in [(start, start + mid), (start + mid, end)] {
                let (min, max) = bounds(&corners, &order[s..e]);
                nodes.push(Node {
                    min,
                    max,
                    first: s as u32,
                    count: (e - s) as u32,
                });
                stack.push((nodes.len() - 1, s, e));
            }
            nodes[node].first = left as u32;
            nodes[node].count = 0;
        }
        Self {
            corners,
            order,
            nodes,
        }
    }

    /// The closest hit with `t` in `[t_min, t_max]`, if any.
    #[must_use]
    pub fn cast(&self, origin: DVec3, direction: DVec3, t_min: f64, t_max: f64) -> Option<RayHit> {
        if self.corners.is_empty() {
            return None;
        }
        let inverse = direction.recip();
        let mut best: Option<RayHit> = None;
        let mut limit = t_max;
        let mut stack = Vec::with_capacity(64);
        stack.push(0_usize);
        while let Some(index) = stack.pop() {
            let node = &self.nodes[index];
            if !slab_hit(node.min, node.max, origin, inverse, t_min, limit) {
                continue;
            }
            if node.count == 0 {
                stack.push(node.first as usize);
                stack.push(node.first as usize + 1);
                continue;
            }
            let range = node.first as usize..(node.first + node.count) as usize;
            for &triangle in &self.order[range] {
                if let Some(t) = intersect(&self.corners[triangle as usize], origin, direction)
                    && t >= t_min
                    && t <= limit
                {
                    limit = t;
                    best = Some(RayHit {
                        t,
                        triangle: triangle as usize,
                    });
                }
            }
        }
        best
    }
}

fn slab_hit(min: DVec3, max: DVec3, origin: DVec3, inverse: DVec3, t_min: f64, t_max: f64) -> bool {
    let a = (min - origin) * inverse;
    let b = (max - origin) * inverse;
    // NaN (0 * inf on a slab face) is treated as "inside" by min/max's handling below.
    let near = a.min(b).max_element().max(t_min);
    let far = a.max(b).min_element().min(t_max);
    near <= far || near.is_nan() || far.is_nan()
}

/// Möller-Trumbore, both faces; `None` for parallel rays.
fn intersect(corners: &[DVec3; 3], origin: DVec3, direction: DVec3) -> Option<f64> {
    let [a, b, c] = *corners;
    let e1 = b - a;
    let e2 = c - a;
    let p = direction.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-300 {
        return None;
    }
    let inv = 1.0 / det;
    let s = origin - a;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = direction.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    Some(e2.dot(q) * inv)
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;

    #[test]
    fn closest_of_many_triangles_and_misses() {
        // A row of 100 unit triangles at z = 1 .. 100 facing the ray, all around the z axis.
        let mut mesh = CpuMesh::default();
        for k in 0..100_u32 {
            let z = 100.0 - k as f32;
            mesh.positions.extend([
                Vec3::new(-1.0, -1.0, z),
                Vec3::new(1.0, -1.0, z),
                Vec3::new(0.0, 1.0, z),
            ]);
            mesh.triangles.push([3 * k, 3 * k + 1, 3 * k + 2]);
        }
        let caster = RayCaster::new(&mesh);
        let hit = caster
            .cast(DVec3::ZERO, DVec3::Z, 0.0, f64::INFINITY)
            .expect("hits");
        assert_eq!(hit.triangle, 99);
        assert!((hit.t - 1.0).abs() < 1e-12);
        let beyond = caster
            .cast(DVec3::ZERO, DVec3::Z, 1.5, f64::INFINITY)
            .expect("hits");
        assert!((beyond.t - 2.0).abs() < 1e-12);
        assert!(
            caster
                .cast(DVec3::ZERO, DVec3::X, 0.0, f64::INFINITY)
                .is_none()
        );
        assert!(
            caster
                .cast(DVec3::new(5.0, 0.0, 0.0), DVec3::Z, 0.0, 1e9)
                .is_none()
        );
    }
}
