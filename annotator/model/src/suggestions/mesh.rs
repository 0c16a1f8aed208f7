//! The geometry the suggestions take from a scene's semantic mesh: per-instance extents (for
//! objects `info_semantic.json` gives no box) and the nearly horizontal triangles.

use std::collections::BTreeMap;

use schema::info_semantic::WorldBox;

use super::propose::MeshSurfaces;

/// Cosine of the largest tilt of a "horizontal" surface (about 25 degrees).
const HORIZONTAL_COS: f32 = 0.9;

/// The nearly horizontal triangles of every instance (id 0 left out): facing up or down by
/// their geometric normal, oriented like the vertex normals.
#[must_use]
pub fn mesh_surfaces(mesh: &renderer::CpuMesh) -> MeshSurfaces {
    let mut out = MeshSurfaces::new();
    for (tri, &id) in mesh.triangles.iter().zip(&mesh.triangle_instance_ids) {
        if id == 0 {
            continue;
        }
        let (Some(&a), Some(&b), Some(&c)) = (
            mesh.positions.get(tri[0] as usize),
            mesh.positions.get(tri[1] as usize),
            mesh.positions.get(tri[2] as usize),
        ) else {
            continue;
        };
        let mut n = (b - a).cross(c - a);
        let len = n.length();
        if len <= f32::EPSILON {
            continue;
        }
        n /= len;
        let vertex_normal: glam::Vec3 = tri
            .iter()
            .filter_map(|&v| mesh.normals.get(v as usize))
            .copied()
            .sum();
        if vertex_normal.dot(n) < 0.0 {
            n = -n;
        }
        if n.z.abs() < HORIZONTAL_COS {
            continue;
        }
        let t = [a.as_dvec3(), b.as_dvec3(), c.as_dvec3()];
        let s = out.entry(id).or_default();
        if n.z > 0.0 {
            s.up.push(t);
        } else {
            s.down.push(t);
        }
    }
    out
}

/// World-axis-aligned extents of every instance of a mesh (id 0 left out).
#[must_use]
pub fn mesh_instance_boxes(mesh: &renderer::CpuMesh) -> BTreeMap<u32, WorldBox> {
    let mut bounds: BTreeMap<u32, (glam::Vec3, glam::Vec3)> = BTreeMap::new();
    for (tri, &id) in mesh.triangles.iter().zip(&mesh.triangle_instance_ids) {
        if id == 0 {
            continue;
        }
        for &v in tri {
            let Some(&p) = mesh.positions.get(v as usize) else {
                continue;
            };
            let e = bounds.entry(id).or_insert((p, p));
            e.0 = e.0.min(p);
            e.1 = e.1.max(p);
        }
    }
    bounds
        .into_iter()
        .map(|(id, (min, max))| (id, WorldBox::axis_aligned(min.as_dvec3(), max.as_dvec3())))
        .collect()
}
