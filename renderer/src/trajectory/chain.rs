//! From habitat-sim's camera pose (y-up world, camera looking along -z) to what `pose.txt`
//! holds: camera-to-world in the Replica z-up world with OpenCV camera axes (x right, y down,
//! z forward). replica-format.md section 5.3: `R_pose = H^T R_q F`, `t_pose = H^T p`, with
//! `H = [[1,0,0],[0,0,1],[0,-1,0]]` (Replica to habitat) and `F = diag(1, -1, -1)`.

use glam::{DMat3, DQuat, DVec3};
use schema::Pose;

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

/// The pose as the published script writes it: the chain computed in float32 and each value
/// widened back to `f64`, so that printing the shortest `f64` representation gives the published
/// text (`0.786191463470459`).
#[must_use]
pub fn published_pose(habitat: &HabitatPose) -> Option<Pose> {
    let pose = pose_from_habitat(habitat)?;
    let round = |v: DVec3| {
        DVec3::new(
            f64::from(v.x as f32),
            f64::from(v.y as f32),
            f64::from(v.z as f32),
        )
    };
    Some(Pose {
        rotation: DMat3::from_cols(
            round(pose.rotation.x_axis),
            round(pose.rotation.y_axis),
            round(pose.rotation.z_axis),
        ),
        translation: round(pose.translation),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identity_habitat_rotation() {
        // replica-format.md 5.3: identity habitat rotation -> R_pose = [[1,0,0],[0,0,1],[0,-1,0]].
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
}
