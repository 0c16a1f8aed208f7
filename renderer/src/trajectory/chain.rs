//! From habitat-sim's camera pose (y-up world, camera looking along -z) to what `pose.txt`
//! holds: camera-to-world in the Replica z-up world with OpenCV camera axes (x right, y down,
//! z forward). docs/replica-format.md section 5.3: `R_pose = H^T R_q F`, `t_pose = H^T p`, with
//! `H = [[1,0,0],[0,0,1],[0,-1,0]]` (Replica to habitat) and `F = diag(1, -1, -1)`.

use glam::{DMat3, DMat4, DQuat, DVec3};
use schema::{Keyframe, Pose};

/// A camera pose in habitat-sim's world (y up): the camera centre and the camera-to-world
/// rotation of a camera looking along its local -z with +y up. What `trajectories.json` stores
/// and what `extract_path.py` sets as the agent state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HabitatPose {
    /// Camera centre in habitat world coordinates, metres.
    pub position: DVec3,
    /// Camera-to-world rotation (glam stores x, y, z, w; not necessarily normalised).
    pub rotation: DQuat,
}

/// `H`: the rotation taking Replica world points into habitat world points,
/// `p_h = (x_r, z_r, -y_r)` (minus 90 degrees about x).
pub const HABITAT_FROM_REPLICA: DMat3 = DMat3::from_cols(
    DVec3::new(1.0, 0.0, 0.0),
    DVec3::new(0.0, 0.0, -1.0),
    DVec3::new(0.0, 1.0, 0.0),
);

/// `H p`: habitat coordinates of a Replica-world point, `(x, z, -y)` (written out, so that
/// signs of zero are kept as a product with `H` would not).
#[must_use]
pub fn habitat_from_replica(point: DVec3) -> DVec3 {
    DVec3::new(point.x, point.z, -point.y)
}

/// `H^T p`: Replica coordinates of a habitat-world point, `(x, -z, y)` (inverse of
/// [`habitat_from_replica`]).
#[must_use]
pub fn replica_from_habitat(point: DVec3) -> DVec3 {
    DVec3::new(point.x, -point.z, point.y)
}

/// `F = diag(1, -1, -1)`: habitat/OpenGL camera axes to OpenCV camera axes (a half turn about x).
pub const GL_FROM_CV_CAMERA: DMat3 = DMat3::from_diagonal(DVec3::new(1.0, -1.0, -1.0));

/// The rotation matrix of a quaternion as `numpy-quaternion`'s `as_rotation_matrix` computes it
/// (dividing by the squared norm unless it is within 1e-14 of 1).
///
/// Returns `None` for a zero quaternion.
#[must_use]
pub fn rotation_matrix(q: DQuat) -> Option<DMat3> {
    let (w, x, y, z) = (q.w, q.x, q.y, q.z);
    let n = w * w + x * x + y * y + z * z;
    if !n.is_finite() || n <= 0.0 {
        return None;
    }
    let n = if (n - 1.0).abs() < 1e-14 { 1.0 } else { n };
    let rows = [
        [
            1.0 - 2.0 * (y * y + z * z) / n,
            2.0 * (x * y - z * w) / n,
            2.0 * (x * z + y * w) / n,
        ],
        [
            2.0 * (x * y + z * w) / n,
            1.0 - 2.0 * (x * x + z * z) / n,
            2.0 * (y * z - x * w) / n,
        ],
        [
            2.0 * (x * z - y * w) / n,
            2.0 * (y * z + x * w) / n,
            1.0 - 2.0 * (x * x + y * y) / n,
        ],
    ];
    Some(DMat3::from_cols_array_2d(&rows).transpose())
}

/// The `pose.txt` transform of a habitat camera pose, in float64 (closed form of the published
/// chain). Returns `None` for a zero rotation quaternion.
#[must_use]
pub fn pose_from_habitat(habitat: &HabitatPose) -> Option<Pose> {
    let r_q = rotation_matrix(habitat.rotation)?;
    Some(Pose {
        rotation: HABITAT_FROM_REPLICA.transpose() * r_q * GL_FROM_CV_CAMERA,
        translation: HABITAT_FROM_REPLICA.transpose() * habitat.position,
    })
}

/// The habitat camera pose of a `pose.txt` transform (inverse of [`pose_from_habitat`]).
#[must_use]
pub fn habitat_from_pose(pose: &Pose) -> HabitatPose {
    let r_q = HABITAT_FROM_REPLICA * pose.rotation * GL_FROM_CV_CAMERA;
    HabitatPose {
        position: HABITAT_FROM_REPLICA * pose.translation,
        rotation: DQuat::from_mat3(&r_q),
    }
}

impl From<Keyframe> for HabitatPose {
    fn from(keyframe: Keyframe) -> Self {
        Self {
            position: keyframe.translation,
            rotation: keyframe.rotation,
        }
    }
}

/// The `pose.txt` transform of a keyframe of `trajectories.json`, in float64
/// ([`pose_from_habitat`]). Returns `None` for a zero rotation quaternion.
#[must_use]
pub fn pose_from_keyframe(keyframe: &Keyframe) -> Option<Pose> {
    pose_from_habitat(&HabitatPose::from(*keyframe))
}

/// The keyframe of a `pose.txt` transform (inverse of [`pose_from_keyframe`]), its rotation
/// normalised and with `w >= 0`, the one sign convention the keyframes written by this workspace
/// follow.
#[must_use]
pub fn keyframe_from_pose(pose: &Pose) -> Keyframe {
    let habitat = habitat_from_pose(pose);
    let q = habitat.rotation.normalize();
    Keyframe {
        translation: habitat.position,
        rotation: if q.w < 0.0 { -q } else { q },
    }
}

/// `T_hsim_replica`'s off-diagonal terms as the published script computes them: the float32
/// rotation of `quat_from_two_vectors(-Z, -Y)` carries `1.7114270889351246e-08` where `H` has 0.
pub const PUBLISHED_H_EPSILON: f32 = 1.711_427_1e-8;

/// `numpy.linalg.inv` of a float32 4 x 4: numpy inverts in float64 and casts the result back to
/// float32. Returns `None` for a singular matrix.
fn numpy_inv_f32(m: [[f32; 4]; 4]) -> Option<[[f32; 4]; 4]> {
    let rows = m.map(|row| row.map(f64::from));
    let inverse = DMat4::from_cols_array_2d(&rows).transpose().inverse();
    if !inverse.is_finite() {
        return None;
    }
    let t = inverse.transpose().to_cols_array_2d();
    Some(t.map(|row| row.map(|v| v as f32)))
}

/// The pose as the published `extract_path.py` writes it, bit for bit: the float32 chain
/// `inv(F . inv(M) . T_hsim_replica)` with `M = [R_q | p]` in float32, numpy's float64 inverses
/// cast to float32, and the float32 products with the fixed rotations (whose 1.7e-8 terms
/// `PUBLISHED_H_EPSILON` change some last bits). The values are float32 widened to `f64`:
/// printing each with the shortest `f64` representation gives the published `pose.txt` text.
/// Returns `None` for a zero rotation quaternion.
#[must_use]
pub fn published_pose(habitat: &HabitatPose) -> Option<Pose> {
    let r = rotation_matrix(habitat.rotation)?;
    let p = habitat.position;
    let mut m = [[0.0_f32; 4]; 4];
    for (row, out) in m.iter_mut().take(3).enumerate() {
        *out = [
            r.x_axis[row] as f32,
            r.y_axis[row] as f32,
            r.z_axis[row] as f32,
            p[row] as f32,
        ];
    }
    m[3] = [0.0, 0.0, 0.0, 1.0];
    let c1 = numpy_inv_f32(m)?;
    // F . C1 . H in float32: F = diag(1, -1, -1, 1) negates rows 1 and 2; H's columns are
    // (1, 0, 0, 0), (0, e, -1, 0), (0, 1, e, 0), (0, 0, 0, 1) with e = PUBLISHED_H_EPSILON.
    let e = PUBLISHED_H_EPSILON;
    let mut c2 = [[0.0_f32; 4]; 4];
    for (i, (out, row)) in c2.iter_mut().zip(c1.iter()).enumerate() {
        let x = if i == 1 || i == 2 {
            row.map(|v| -v)
        } else {
            *row
        };
        *out = [x[0], x[1] * e - x[2], x[1] + x[2] * e, x[3]];
    }
    let w = numpy_inv_f32(c2)?;
    let widen = |row: usize| {
        DVec3::new(
            f64::from(w[row][0]),
            f64::from(w[row][1]),
            f64::from(w[row][2]),
        )
    };
    let rows = [widen(0), widen(1), widen(2)];
    Some(Pose {
        rotation: DMat3::from_cols(
            DVec3::new(rows[0].x, rows[1].x, rows[2].x),
            DVec3::new(rows[0].y, rows[1].y, rows[2].y),
            DVec3::new(rows[0].z, rows[1].z, rows[2].z),
        ),
        translation: DVec3::new(f64::from(w[0][3]), f64::from(w[1][3]), f64::from(w[2][3])),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identity_habitat_rotation() {
        // docs/replica-format.md 5.3: identity habitat rotation -> R_pose = [[1,0,0],[0,0,1],[0,-1,0]].
        let pose = pose_from_habitat(&HabitatPose {
            position: DVec3::new(1.0, 2.0, 3.0),
            rotation: DQuat::IDENTITY,
        })
        .expect("unit quaternion");
        let expected =
            DMat3::from_cols_array_2d(&[[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])
                .transpose();
        assert!(pose.rotation.abs_diff_eq(expected, 0.0));
        assert_eq!(pose.translation, DVec3::new(1.0, -3.0, 2.0));
        let back = habitat_from_pose(&pose);
        assert!(back.rotation.abs_diff_eq(DQuat::IDENTITY, 1e-15));
        assert_eq!(back.position, DVec3::new(1.0, 2.0, 3.0));
    }

    #[test]
    fn keyframe_round_trip_and_sign() {
        // docs/replica-format.md 5.3 again through the keyframe form: t_pose = (p_x, -p_z, p_y).
        let k = Keyframe::from_arrays([1.0, 2.0, 3.0], [1.0, 0.0, 0.0, 0.0]);
        let pose = pose_from_keyframe(&k).expect("unit quaternion");
        assert_eq!(pose.translation, DVec3::new(1.0, -3.0, 2.0));
        // A turn about habitat y and x; -q is the same rotation and comes back with w >= 0.
        let q = DQuat::from_rotation_y(0.7) * DQuat::from_rotation_x(-0.2);
        for rotation in [q, -q] {
            let k = Keyframe {
                translation: DVec3::new(0.5, 1.5, -2.0),
                rotation,
            };
            let back = keyframe_from_pose(&pose_from_keyframe(&k).expect("unit"));
            assert!(back.rotation.abs_diff_eq(q, 1e-12), "{back:?}");
            assert!((back.translation - k.translation).length() < 1e-12);
        }
        let zero = Keyframe {
            translation: DVec3::ZERO,
            rotation: DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0),
        };
        assert!(pose_from_keyframe(&zero).is_none());
        // The point conversions are H and H^T (docs/replica-format.md 5.1: p_h = (x, z, -y)).
        let p = DVec3::new(0.25, -1.5, 2.0);
        assert_eq!(habitat_from_replica(p), HABITAT_FROM_REPLICA * p);
        assert_eq!(replica_from_habitat(habitat_from_replica(p)), p);
    }
}
