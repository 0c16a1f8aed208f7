//! `replica-ssg synth`: the keyframes (habitat frame, `w, x, y, z`) see every annotated object
//! from several keyframes and sides, checked through the frame chain of docs/replica-format.md 5.3:
//! `R_pose = H^T R_q F`, `t_pose = H^T p`, with `H = [[1,0,0],[0,0,1],[0,-1,0]]`,
//! `F = diag(1, -1, -1)`, and the 960 x 540, 90 degree pinhole (fx = fy = 480, cx = 480, cy = 270).

use crate::synth_common;

use synth_common::{instance_bounds, published_mapping, read_json, read_ply, synth};

type M3 = [[f64; 3]; 3];

fn mul(a: &M3, b: &M3) -> M3 {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

fn transpose(a: &M3) -> M3 {
    let mut t = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            t[i][j] = a[j][i];
        }
    }
    t
}

fn apply(a: &M3, v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| (0..3).map(|k| a[i][k] * v[k]).sum())
}

/// Rotation matrix of a unit quaternion given `w, x, y, z`.
fn quat_matrix(q: [f64; 4]) -> M3 {
    let [w, x, y, z] = q;
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
        ],
        [
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
        ],
        [
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

fn rotate_xyzw(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    apply(&quat_matrix([q[3], q[0], q[1], q[2]]), v)
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Moller-Trumbore: whether the segment `from + t (to - from)`, 0 < t < 1, crosses the triangle.
fn segment_hits_triangle(from: [f64; 3], to: [f64; 3], tri: &[[f64; 3]; 3]) -> bool {
    let d = sub(to, from);
    let (e1, e2) = (sub(tri[1], tri[0]), sub(tri[2], tri[0]));
    let p = cross(d, e2);
    let det = dot(e1, p);
    if det.abs() < 1e-12 {
        return false;
    }
    let s = sub(from, tri[0]);
    let u = dot(s, p) / det;
    if !(0.0..=1.0).contains(&u) {
        return false;
    }
    let q = cross(s, e1);
    let v = dot(d, q) / det;
    if v < 0.0 || u + v > 1.0 {
        return false;
    }
    let t = dot(e2, q) / det;
    t > 0.0 && t < 1.0
}

/// Whether the segment crosses the box `(min, max)` (slab test).
fn segment_hits_aabb(from: [f64; 3], to: [f64; 3], lo: [f64; 3], hi: [f64; 3]) -> bool {
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for k in 0..3 {
        let d = to[k] - from[k];
        if d.abs() < 1e-12 {
            if from[k] < lo[k] || from[k] > hi[k] {
                return false;
            }
        } else {
            let (a, b) = ((lo[k] - from[k]) / d, (hi[k] - from[k]) / d);
            t0 = t0.max(a.min(b));
            t1 = t1.min(a.max(b));
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

#[test]
fn keyframes_see_every_annotated_object_from_several_sides() {
    for seed in [0, 5, 99] {
        let dir = tempfile::tempdir().unwrap();
        synth(dir.path(), "path", seed);
        let trajectories = read_json(&dir.path().join("ReplicaSSG/trajectories.json"));
        let keyframes = trajectories["path"].as_array().unwrap();
        assert!(
            (12..=30).contains(&keyframes.len()),
            "{} keyframes",
            keyframes.len()
        );
        let h: M3 = [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]];
        let f: M3 = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]];
        let info = read_json(&dir.path().join("data/path/habitat/info_semantic.json"));
        let objects = info["objects"].as_array().unwrap();
        // Camera-to-world poses in the Replica world with OpenCV axes.
        let poses: Vec<(M3, [f64; 3])> = keyframes
            .iter()
            .map(|k| {
                let p: Vec<f64> = k["translation"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_f64().unwrap())
                    .collect();
                let q: Vec<f64> = k["rotation"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_f64().unwrap())
                    .collect();
                let norm = q.iter().map(|c| c * c).sum::<f64>().sqrt();
                assert!((norm - 1.0).abs() < 1e-5, "unit quaternion");
                // Eye height 1.2 - 1.6 m (floor at habitat y = 0).
                assert!((1.2..=1.6).contains(&p[1]), "height {}", p[1]);
                let r = mul(
                    &mul(&transpose(&h), &quat_matrix([q[0], q[1], q[2], q[3]])),
                    &f,
                );
                (r, apply(&transpose(&h), [p[0], p[1], p[2]]))
            })
            .collect();
        // Keyframes go around the room: consecutive ones are at most ~2 m apart.
        for pair in poses.windows(2) {
            let d: f64 = (0..3)
                .map(|k| (pair[0].1[k] - pair[1].1[k]).powi(2))
                .sum::<f64>()
                .sqrt();
            assert!(d < 2.5, "keyframe step {d} m");
        }
        // Triangles (v0, v1, v2), (v0, v2, v3) of every instance of the semantic mesh, for
        // occlusion tests.
        let semantic = read_ply(
            &dir.path().join("data/path/habitat/mesh_semantic.ply"),
            true,
        );
        let bounds = instance_bounds(&semantic);
        let mut triangles: std::collections::BTreeMap<u16, Vec<[[f64; 3]; 3]>> =
            std::collections::BTreeMap::default();
        for (quad, &id) in semantic.quads.iter().zip(&semantic.object_ids) {
            let p = quad.map(|v| semantic.positions[v as usize].map(f64::from));
            let list = triangles.entry(id).or_default();
            list.push([p[0], p[1], p[2]]);
            list.push([p[0], p[2], p[3]]);
        }
        let occluded = |owner: u16, from: [f64; 3], to: [f64; 3]| {
            triangles.iter().any(|(&id, list)| {
                id != owner
                    && segment_hits_aabb(from, to, bounds[&id].0, bounds[&id].1)
                    && list.iter().any(|tri| segment_hits_triangle(from, to, tri))
            })
        };
        let mapping = published_mapping();
        // In-frustum views whose every sample point is hidden (the check must have teeth).
        let mut num_occluded_views = 0;
        for object in objects {
            let class = object["class_name"].as_str().unwrap();
            let bbox = &object["oriented_bbox"];
            let get = |v: &serde_json::Value| -> Vec<f64> {
                v.as_array()
                    .unwrap()
                    .iter()
                    .map(|c| c.as_f64().unwrap())
                    .collect()
            };
            let (c, t) = (
                get(&bbox["abb"]["center"]),
                get(&bbox["orientation"]["translation"]),
            );
            let q = get(&bbox["orientation"]["rotation"]);
            let centre = rotate_xyzw(
                [q[0], q[1], q[2], q[3]],
                [c[0] + t[0], c[1] + t[1], c[2] + t[2]],
            );
            // The camera is never inside an object's box.
            let sizes = get(&bbox["abb"]["sizes"]);
            for (_, camera) in &poses {
                let rel = [0, 1, 2].map(|k| camera[k] - centre[k]);
                let local = rotate_xyzw([-q[0], -q[1], -q[2], q[3]], rel);
                let inside = (0..3).all(|k| local[k].abs() < sizes[k] / 2.0 + 0.1);
                assert!(!inside, "seed {seed}: a keyframe is inside {class}");
            }
            if mapping["Replica2VisualGenome"][class] == "unknown" {
                continue;
            }
            let id = object["id"].as_u64().unwrap() as u16;
            // Sample points: the box centre and its six face centres.
            let mut samples = vec![centre];
            for axis in 0..3 {
                for sign in [-1.0, 1.0] {
                    let mut offset = [0.0; 3];
                    offset[axis] = sign * sizes[axis] / 2.0;
                    let local = [
                        c[0] + t[0] + offset[0],
                        c[1] + t[1] + offset[1],
                        c[2] + t[2] + offset[2],
                    ];
                    samples.push(rotate_xyzw([q[0], q[1], q[2], q[3]], local));
                }
            }
            let mut azimuths = Vec::new();
            for (r, camera) in &poses {
                let rel = [0, 1, 2].map(|k| centre[k] - camera[k]);
                let x = apply(&transpose(r), rel);
                if x[2] <= 0.1 {
                    continue;
                }
                let (u, v) = (480.0 * x[0] / x[2] + 480.0, 480.0 * x[1] / x[2] + 270.0);
                // In the image, and one sample point not hidden by another instance (the sight
                // line stops 2 cm short of the point, which lies on the surface).
                let clear = samples.iter().any(|&sample| {
                    let d = sub(sample, *camera);
                    let length = dot(d, d).sqrt();
                    let end = [0, 1, 2].map(|k| camera[k] + d[k] * (length - 0.02) / length);
                    !occluded(id, *camera, end)
                });
                let in_image = (0.0..960.0).contains(&u) && (0.0..540.0).contains(&v);
                if in_image && !clear {
                    num_occluded_views += 1;
                }
                if in_image && clear {
                    azimuths.push((camera[1] - centre[1]).atan2(camera[0] - centre[0]));
                }
            }
            assert!(
                azimuths.len() >= 3,
                "seed {seed}: {class} {} seen unoccluded by {} keyframes only",
                object["id"],
                azimuths.len()
            );
            // From several sides: the viewing directions span at least 30 degrees.
            let mut spread: f64 = 0.0;
            for a in &azimuths {
                for b in &azimuths {
                    let mut d = (a - b).abs() % std::f64::consts::TAU;
                    if d > std::f64::consts::PI {
                        d = std::f64::consts::TAU - d;
                    }
                    spread = spread.max(d);
                }
            }
            assert!(
                spread.to_degrees() >= 30.0,
                "seed {seed}: {class} seen from {:.0} degrees only",
                spread.to_degrees()
            );
        }
        assert!(
            num_occluded_views > 0,
            "seed {seed}: no occluded view at all"
        );
    }
}
