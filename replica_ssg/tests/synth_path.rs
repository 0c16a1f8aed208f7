//! `replica-ssg synth`: the keyframes (habitat frame, `w, x, y, z`) see every annotated object
//! from several keyframes and sides, checked through the frame chain of replica-format.md 5.3:
//! `R_pose = H^T R_q F`, `t_pose = H^T p`, with `H = [[1,0,0],[0,0,1],[0,-1,0]]`,
//! `F = diag(1, -1, -1)`, and the 960 x 540, 90 degree pinhole (fx = fy = 480, cx = 480, cy = 270).

#[expect(dead_code, reason = "this test uses part of the shared helpers")]
mod synth_common;

use synth_common::{published_mapping, read_json, synth};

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
        let mapping = published_mapping();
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
            let mut azimuths = Vec::new();
            for (r, camera) in &poses {
                let rel = [0, 1, 2].map(|k| centre[k] - camera[k]);
                let x = apply(&transpose(r), rel);
                if x[2] <= 0.1 {
                    continue;
                }
                let (u, v) = (480.0 * x[0] / x[2] + 480.0, 480.0 * x[1] / x[2] + 270.0);
                if (0.0..960.0).contains(&u) && (0.0..540.0).contains(&v) {
                    azimuths.push((camera[1] - centre[1]).atan2(camera[0] - centre[0]));
                }
            }
            assert!(
                azimuths.len() >= 3,
                "seed {seed}: {class} {} seen by {} keyframes",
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
    }
}
