//! Tessellation of the layout's boxes and cylinders into a Replica-style quad mesh: every quad is
//! counter-clockwise seen from outside, vertices are shared inside one flat or smooth surface,
//! and every quad carries its object's instance id.

use glam::{DVec3, Vec3};

use super::layout::{Layout, Part, Shape, SynthObject};

/// A quad mesh with per-vertex normals and colours and a per-quad instance id.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct QuadMesh {
    /// Vertex positions, Replica world (metres, z up).
    pub positions: Vec<Vec3>,
    /// Unit vertex normals.
    pub normals: Vec<Vec3>,
    /// Shaded vertex colours (object colour times a light term), 8-bit RGB.
    pub colors: Vec<[u8; 3]>,
    /// Quads as vertex indices, counter-clockwise seen from the front; edge `e` runs from
    /// corner `e` to corner `(e + 1) % 4`.
    pub quads: Vec<[u32; 4]>,
    /// Instance id of every quad (never 0).
    pub quad_object_ids: Vec<u16>,
    /// Brightness factor of every quad's texture tile (light term times a gentle checker).
    pub quad_shades: Vec<f32>,
}

/// Direction of the baked light (unit length), used for vertex colours and textures.
fn light_direction() -> DVec3 {
    DVec3::new(0.3, 0.45, 0.84).normalize()
}

/// Light term of a surface with normal `normal`: ambient plus a soft directional part.
fn light(normal: DVec3) -> f64 {
    0.68 + 0.32 * normal.dot(light_direction()).max(0.0)
}

/// A small deterministic hash of a vertex index, in `[-1, 1]`.
fn vertex_noise(index: usize) -> f64 {
    let mut x = (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    x ^= x >> 29;
    x = x.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x ^= x >> 32;
    // 16 bits of hash to [-1, 1].
    f64::from(u16::try_from(x & 0xFFFF).unwrap_or(0)) / 32767.5 - 1.0
}

/// Accumulates geometry for one object at a time.
struct Emitter<'a> {
    mesh: &'a mut QuadMesh,
    object: &'a SynthObject,
}

impl Emitter<'_> {
    fn vertex(&mut self, point_in_object: DVec3, normal_in_object: DVec3) -> u32 {
        let position = self.object.to_world(point_in_object);
        let normal = self.object.rotation() * normal_in_object;
        let index = self.mesh.positions.len();
        let shade = light(normal)
            * (1.0 + 0.04 * vertex_noise(index))
            * (0.93 + 0.07 * (position.z / 2.8).clamp(0.0, 1.0));
        let color = self.object.color.map(|channel| {
            let value = (f64::from(channel) * shade).round().clamp(0.0, 255.0);
            // `value` is in [0, 255] after the clamp.
            value as u8
        });
        self.mesh.positions.push(position.as_vec3());
        self.mesh.normals.push(normal.as_vec3());
        self.mesh.colors.push(color);
        u32::try_from(index).expect("the mesh stays below 2^32 vertices")
    }

    fn quad(&mut self, corners: [u32; 4], shade: f64) {
        self.mesh.quads.push(corners);
        self.mesh.quad_object_ids.push(self.object.id);
        // Shades are in [0.5, 1.2]; f32 is plenty.
        self.mesh.quad_shades.push(shade as f32);
    }

    /// A flat rectangle `origin + s * u + t * v`, s, t in [0, 1], subdivided `nu` x `nv`.
    fn grid(&mut self, origin: DVec3, u: DVec3, v: DVec3, nu: u32, nv: u32) {
        let normal = u.cross(v).normalize();
        let base =
            u32::try_from(self.mesh.positions.len()).expect("the mesh stays below 2^32 vertices");
        for j in 0..=nv {
            for i in 0..=nu {
                let p = origin
                    + u * (f64::from(i) / f64::from(nu))
                    + v * (f64::from(j) / f64::from(nv));
                self.vertex(p, normal);
            }
        }
        let light_term = light(self.object.rotation() * normal);
        let row = nu + 1;
        for j in 0..nv {
            for i in 0..nu {
                let v0 = base + j * row + i;
                let checker = if (i + j) % 2 == 0 { 1.0 } else { 0.9 };
                self.quad([v0, v0 + 1, v0 + row + 1, v0 + row], light_term * checker);
            }
        }
    }

    fn cuboid(&mut self, part: &Part, cell_m: f64) {
        let c = part.center_in_object;
        let h = part.half_extents;
        // (normal axis, u axis, v axis) with u x v = normal.
        let faces = [
            (DVec3::X, DVec3::Y, DVec3::Z),
            (DVec3::NEG_X, DVec3::NEG_Y, DVec3::Z),
            (DVec3::Y, DVec3::NEG_X, DVec3::Z),
            (DVec3::NEG_Y, DVec3::X, DVec3::Z),
            (DVec3::Z, DVec3::X, DVec3::Y),
            (DVec3::NEG_Z, DVec3::Y, DVec3::X),
        ];
        for (n, u, v) in faces {
            let half_u = (u * h).abs().element_sum();
            let half_v = (v * h).abs().element_sum();
            let half_n = (n * h).abs().element_sum();
            let origin = c + n * half_n - u * half_u - v * half_v;
            self.grid(
                origin,
                u * (2.0 * half_u),
                v * (2.0 * half_v),
                divisions(2.0 * half_u, cell_m),
                divisions(2.0 * half_v, cell_m),
            );
        }
    }

    fn cylinder(&mut self, part: &Part, cell_m: f64) {
        let c = part.center_in_object;
        let radius = part.half_extents.x;
        let half_height = part.half_extents.z;
        let circumference = std::f64::consts::TAU * radius;
        // Even, at least 12, so that the cap's centre fan closes with whole quads.
        let segments = (divisions(circumference, cell_m).max(12) + 1) & !1;
        let stacks = divisions(2.0 * half_height, cell_m);
        let rings = divisions(radius, cell_m);
        let angle = |i: u32| std::f64::consts::TAU * f64::from(i % segments) / f64::from(segments);
        let radial = |i: u32| {
            let a = angle(i);
            DVec3::new(a.cos(), a.sin(), 0.0)
        };
        // Side: smooth radial normals; the seam column is duplicated (u wraps to 0).
        let base = self.next_index();
        for k in 0..=stacks {
            let z = -half_height + 2.0 * half_height * f64::from(k) / f64::from(stacks);
            for i in 0..=segments {
                let r = radial(i);
                self.vertex(c + r * radius + DVec3::Z * z, r);
            }
        }
        let row = segments + 1;
        for k in 0..stacks {
            for i in 0..segments {
                let v0 = base + k * row + i;
                let mid = self.object.rotation() * radial(i);
                let checker = if (i + k) % 2 == 0 { 1.0 } else { 0.92 };
                self.quad([v0, v0 + 1, v0 + row + 1, v0 + row], light(mid) * checker);
            }
        }
        // Caps: a fan of quads around the centre, then rings of quads.
        for top in [true, false] {
            let normal = if top { DVec3::Z } else { DVec3::NEG_Z };
            let z = if top { half_height } else { -half_height };
            let centre = self.vertex(c + DVec3::Z * z, normal);
            let ring_base = self.next_index();
            for ring in 1..=rings {
                let r = radius * f64::from(ring) / f64::from(rings);
                for i in 0..segments {
                    self.vertex(c + radial(i) * r + DVec3::Z * z, normal);
                }
            }
            let at = |ring: u32, i: u32| ring_base + (ring - 1) * segments + i % segments;
            let light_term = light(self.object.rotation() * normal);
            for i in (0..segments).step_by(2) {
                let q = [centre, at(1, i), at(1, i + 1), at(1, i + 2)];
                self.quad(oriented(q, top), light_term);
            }
            for ring in 1..rings {
                for i in 0..segments {
                    let q = [
                        at(ring, i),
                        at(ring + 1, i),
                        at(ring + 1, i + 1),
                        at(ring, i + 1),
                    ];
                    let checker = if (i + ring) % 2 == 0 { 1.0 } else { 0.92 };
                    self.quad(oriented(q, top), light_term * checker);
                }
            }
        }
    }

    fn next_index(&self) -> u32 {
        u32::try_from(self.mesh.positions.len()).expect("the mesh stays below 2^32 vertices")
    }
}

/// Quads listed counter-clockwise seen from +z; reversed for a face seen from -z.
fn oriented(q: [u32; 4], facing_up: bool) -> [u32; 4] {
    if facing_up {
        q
    } else {
        [q[0], q[3], q[2], q[1]]
    }
}

/// Number of cells of at most `cell_m` along a length (at least 1).
fn divisions(length_m: f64, cell_m: f64) -> u32 {
    let n = (length_m / cell_m).ceil();
    if n.is_finite() && n >= 1.0 {
        // Capped far above any real need (a 10 m wall at 1 mm cells is 10_000).
        n.min(1.0e6) as u32
    } else {
        1
    }
}

/// Tessellates every object of the layout with cells of at most `cell_m` metres.
#[must_use]
pub fn tessellate(layout: &Layout, cell_m: f64) -> QuadMesh {
    let mut mesh = QuadMesh::default();
    for object in &layout.objects {
        let mut emitter = Emitter {
            mesh: &mut mesh,
            object,
        };
        for part in &object.parts {
            match part.shape {
                Shape::Box => emitter.cuboid(part, cell_m),
                Shape::Cylinder => emitter.cylinder(part, cell_m),
            }
        }
    }
    mesh
}

/// The number of quads [`tessellate`] makes at `cell_m`, without building the mesh.
#[must_use]
pub fn count_quads(layout: &Layout, cell_m: f64) -> u64 {
    let mut total = 0_u64;
    for object in &layout.objects {
        for part in &object.parts {
            let h = part.half_extents * 2.0;
            total += match part.shape {
                Shape::Box => {
                    let (nx, ny, nz) = (
                        u64::from(divisions(h.x, cell_m)),
                        u64::from(divisions(h.y, cell_m)),
                        u64::from(divisions(h.z, cell_m)),
                    );
                    2 * (ny * nz + nx * nz + nx * ny)
                }
                Shape::Cylinder => {
                    let radius = part.half_extents.x;
                    let segments = u64::from(
                        (divisions(std::f64::consts::TAU * radius, cell_m).max(12) + 1) & !1,
                    );
                    let stacks = u64::from(divisions(h.z, cell_m));
                    let rings = u64::from(divisions(radius, cell_m));
                    segments * stacks + 2 * (segments / 2 + (rings - 1) * segments)
                }
            };
        }
    }
    total
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng as _;

    use super::*;
    use crate::commands::synth::room::generate_layout;

    #[test]
    fn count_matches_tessellation() {
        let layout = generate_layout(&mut rand_chacha::ChaCha8Rng::seed_from_u64(3));
        for cell in [0.5, 0.2, 0.07] {
            let mesh = tessellate(&layout, cell);
            assert_eq!(
                count_quads(&layout, cell),
                mesh.quads.len() as u64,
                "cell {cell}"
            );
            assert_eq!(mesh.quads.len(), mesh.quad_object_ids.len());
            assert_eq!(mesh.quads.len(), mesh.quad_shades.len());
            assert_eq!(mesh.positions.len(), mesh.normals.len());
            assert_eq!(mesh.positions.len(), mesh.colors.len());
        }
    }

    #[test]
    fn unit_box_has_six_faces_of_quads() {
        // A 1 x 2 x 3 box at cells of 1 m: faces 2x3, 1x3, 1x2 (twice each) = 22 quads.
        let layout = Layout {
            length_m: 4.0,
            width_m: 4.0,
            height_m: 4.0,
            objects: vec![SynthObject {
                id: 1,
                class_name: "box",
                class_id: 15,
                position: DVec3::ZERO,
                yaw_rad: 0.0,
                parts: vec![Part {
                    shape: Shape::Box,
                    center_in_object: DVec3::ZERO,
                    half_extents: DVec3::new(0.5, 1.0, 1.5),
                }],
                color: [10, 20, 30],
            }],
        };
        let mesh = tessellate(&layout, 1.0);
        assert_eq!(mesh.quads.len(), 22);
        // Each face a (n+1) x (m+1) grid: 2 * (3*4 + 2*4 + 2*3) = 52 vertices.
        assert_eq!(mesh.positions.len(), 52);
    }
}
