//! The arithmetic of the published SLAM scripts, operation for operation, so that their outputs
//! are reproduced bit for bit (docs/slam.md section 3): numpy's 4 x 4 product (an FMA chain),
//! pyquaternion's matrix-to-quaternion trace method with its normalisation, and the explicit
//! quaternion-to-matrix formula of `convert_SLAM_trajectory.py`.

use glam::{DMat3, DQuat, DVec3};
use schema::Pose;

/// A row-major 4 x 4 matrix.
pub type Mat4 = [[f64; 4]; 4];

/// The row-major 4 x 4 of a pose (last row `0 0 0 1`).
#[must_use]
pub fn mat4(pose: &Pose) -> Mat4 {
    let r = pose.rotation;
    let t = pose.translation;
    [
        [r.x_axis.x, r.y_axis.x, r.z_axis.x, t.x],
        [r.x_axis.y, r.y_axis.y, r.z_axis.y, t.y],
        [r.x_axis.z, r.y_axis.z, r.z_axis.z, t.z],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// The pose of the upper 3 x 4 block.
#[must_use]
pub fn pose_of(m: &Mat4) -> Pose {
    Pose {
        rotation: DMat3::from_cols(
            DVec3::new(m[0][0], m[1][0], m[2][0]),
            DVec3::new(m[0][1], m[1][1], m[2][1]),
            DVec3::new(m[0][2], m[1][2], m[2][2]),
        ),
        translation: DVec3::new(m[0][3], m[1][3], m[2][3]),
    }
}

/// `a @ b` as numpy 2.4 with OpenBLAS 0.3.31 (Haswell kernel, the PyPI wheel) computes a 4 x 4
/// float64 product: each entry `a[i][0] * b[0][j]`, then three fused multiply-adds in order `k =
/// 1, 2, 3` (measured on 4,800 entries: all equal; a plain sum differs in 22 % of them).
#[must_use]
pub fn matmul4(a: &Mat4, b: &Mat4) -> Mat4 {
    let mut c = [[0.0; 4]; 4];
    for (i, row) in c.iter_mut().enumerate() {
        for (j, cell) in row.iter_mut().enumerate() {
            let mut sum = a[i][0] * b[0][j];
            for k in 1..4 {
                sum = a[i][k].mul_add(b[k][j], sum);
            }
            *cell = sum;
        }
    }
    c
}

/// `pose_0 @ pose` of two camera-to-world poses with [`matmul4`].
#[must_use]
pub fn compose(first: &Pose, pose: &Pose) -> Pose {
    pose_of(&matmul4(&mat4(first), &mat4(pose)))
}

/// pyquaternion's `Quaternion._from_matrix` (trace method, on the transpose), then `elements /
/// norm` as `convert_to_SLAM_trajectory.py` does; `norm` is `sqrt` of numpy's `dot(q, q)`, a
/// plain sum in index order for four elements. Returns `(w, x, y, z)` as a quaternion.
#[must_use]
pub fn pyquaternion_from_matrix(r: &DMat3) -> DQuat {
    // m = R^T, so m[i][j] = R[j][i] = column i, row j.
    let m = |i: usize, j: usize| r.col(i)[j];
    let (t, q) = if m(2, 2) < 0.0 {
        if m(0, 0) > m(1, 1) {
            let t = 1.0 + m(0, 0) - m(1, 1) - m(2, 2);
            (
                t,
                [m(1, 2) - m(2, 1), t, m(0, 1) + m(1, 0), m(2, 0) + m(0, 2)],
            )
        } else {
            let t = 1.0 - m(0, 0) + m(1, 1) - m(2, 2);
            (
                t,
                [m(2, 0) - m(0, 2), m(0, 1) + m(1, 0), t, m(1, 2) + m(2, 1)],
            )
        }
    } else if m(0, 0) < -m(1, 1) {
        let t = 1.0 - m(0, 0) - m(1, 1) + m(2, 2);
        (
            t,
            [m(0, 1) - m(1, 0), m(2, 0) + m(0, 2), m(1, 2) + m(2, 1), t],
        )
    } else {
        let t = 1.0 + m(0, 0) + m(1, 1) + m(2, 2);
        (
            t,
            [t, m(1, 2) - m(2, 1), m(2, 0) - m(0, 2), m(0, 1) - m(1, 0)],
        )
    };
    let factor = 0.5 / t.sqrt();
    let q = q.map(|v| v * factor);
    let norm = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    let [w, x, y, z] = q.map(|v| v / norm);
    DQuat::from_xyzw(x, y, z, w)
}

/// The rotation matrix `convert_SLAM_trajectory.py` builds from a TUM quaternion, in its order of
/// operations and without normalising the quaternion.
#[must_use]
pub fn matrix_from_tum_quaternion(q: DQuat) -> DMat3 {
    let (x, y, z, w) = (q.x, q.y, q.z, q.w);
    let rows = [
        [
            1.0 - 2.0 * (y * y) - 2.0 * (z * z),
            2.0 * x * y - 2.0 * z * w,
            2.0 * x * z + 2.0 * y * w,
        ],
        [
            2.0 * x * y + 2.0 * z * w,
            1.0 - 2.0 * (x * x) - 2.0 * (z * z),
            2.0 * y * z - 2.0 * x * w,
        ],
        [
            2.0 * x * z - 2.0 * y * w,
            2.0 * y * z + 2.0 * x * w,
            1.0 - 2.0 * (x * x) - 2.0 * (y * y),
        ],
    ];
    DMat3::from_cols(
        DVec3::new(rows[0][0], rows[1][0], rows[2][0]),
        DVec3::new(rows[0][1], rows[1][1], rows[2][1]),
        DVec3::new(rows[0][2], rows[1][2], rows[2][2]),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quaternion_round_trip() {
        // A 90 degree turn about z: R = [[0,-1,0],[1,0,0],[0,0,1]], q = (w, z) = (1/sqrt2, 1/sqrt2).
        let r = DMat3::from_cols(DVec3::Y, -DVec3::X, DVec3::Z);
        let q = pyquaternion_from_matrix(&r);
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!((q.w - h).abs() < 1e-15 && (q.z - h).abs() < 1e-15, "{q:?}");
        assert!(q.x == 0.0 && q.y == 0.0);
        let back = matrix_from_tum_quaternion(q);
        assert!(back.abs_diff_eq(r, 1e-15), "{back:?}");
    }

    /// One rotation per branch of the trace method (a, b twice, c, d), float32 entries as in
    /// `pose.txt`; expected `(x, y, z, w)` from pyquaternion 0.9.9 (`Quaternion._from_matrix(R,
    /// rtol=1e-5, atol=1e-6)`, then `elements / norm`) printed with `repr`, compared exactly.
    #[test]
    fn matches_pyquaternion_bit_for_bit_in_every_branch() {
        let cases: [([f64; 9], [f64; 4]); 5] = [
            (
                [
                    0.9553365111351013,
                    -0.29552021622657776,
                    0.0,
                    0.29552021622657776,
                    0.9553365111351013,
                    0.0,
                    0.0,
                    0.0,
                    1.0,
                ],
                [0.0, 0.0, 0.14943813555798569, 0.9887710774698829],
            ),
            (
                [
                    1.0,
                    0.0,
                    0.0,
                    0.0,
                    -0.8011435866355896,
                    -0.5984721183776855,
                    0.0,
                    0.5984721183776855,
                    -0.8011435866355896,
                ],
                [0.948984621897053, 0.0, 0.0, 0.31532235474654746],
            ),
            (
                [
                    -0.9422223567962646,
                    0.0,
                    0.33498814702033997,
                    0.0,
                    1.0,
                    0.0,
                    -0.33498814702033997,
                    0.0,
                    -0.9422223567962646,
                ],
                [0.0, 0.9854497304913251, 0.0, 0.16996713998468851],
            ),
            (
                [
                    0.0050037517212331295,
                    0.9949962496757507,
                    0.0997869148850441,
                    0.9949962496757507,
                    0.0050037517212331295,
                    -0.0997869148850441,
                    -0.0997869148850441,
                    0.0997869148850441,
                    -0.9899924993515015,
                ],
                [
                    0.7053354692242392,
                    0.7053354692242392,
                    0.0,
                    0.0707372017289696,
                ],
            ),
            (
                [
                    -0.9011897444725037,
                    -0.12041418999433517,
                    0.4163621962070465,
                    0.3297194838523865,
                    -0.8139792084693909,
                    0.47824984788894653,
                    0.28132209181785583,
                    0.568276584148407,
                    0.7732526063919067,
                ],
                [
                    0.18677315975757094,
                    0.28015973963635643,
                    0.9338658307007071,
                    0.12050276897540695,
                ],
            ),
        ];
        for (rows, [x, y, z, w]) in cases {
            let r = DMat3::from_cols_array(&rows).transpose();
            let q = pyquaternion_from_matrix(&r);
            assert_eq!([q.x, q.y, q.z, q.w], [x, y, z, w], "{rows:?}");
        }
    }

    #[test]
    fn product_is_a_pose_product() {
        let a = Pose {
            rotation: DMat3::from_rotation_z(0.3),
            translation: DVec3::new(1.0, 2.0, 3.0),
        };
        let b = Pose {
            rotation: DMat3::from_rotation_x(-0.7),
            translation: DVec3::new(-0.5, 0.25, 4.0),
        };
        let c = compose(&a, &b);
        assert!(c.rotation.abs_diff_eq(a.rotation * b.rotation, 1e-15));
        assert!(
            c.translation
                .abs_diff_eq(a.transform_point(b.translation), 1e-15)
        );
    }
}
