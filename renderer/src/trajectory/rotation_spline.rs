//! Rotation interpolation with continuous angular rate and acceleration, with the semantics of
//! `scipy.spatial.transform.RotationSpline` (scipy 1.13 to 1.17): per segment a cubic in the
//! rotation vector of the relative rotation, interior angular rates solved from a
//! block-tridiagonal system with a fixed-point iteration for the non-linear term.

use glam::{DMat3, DQuat, DVec3};

use super::cubic_spline::{check_knots, segment_index};
use super::error::TrajectoryError;

/// scipy's iteration limit of the angular-rate solver.
const MAX_ITER: usize = 10;
/// scipy's relative tolerance of the angular-rate solver.
const TOL: f64 = 1e-9;

/// `scipy.spatial.transform.Rotation.from_rotvec` for one rotation vector (radians).
#[must_use]
pub fn quat_from_rotvec(rotvec: DVec3) -> DQuat {
    let angle = rotvec.length();
    let scale = if angle <= 1e-3 {
        let angle2 = angle * angle;
        0.5 - angle2 / 48.0 + angle2 * angle2 / 3840.0
    } else {
        (angle / 2.0).sin() / angle
    };
    let v = rotvec * scale;
    DQuat::from_xyzw(v.x, v.y, v.z, (angle / 2.0).cos())
}

/// `scipy.spatial.transform.Rotation.as_rotvec` for one unit quaternion: the rotation vector of
/// angle in `[0, pi]`.
#[must_use]
pub fn rotvec_from_quat(q: DQuat) -> DVec3 {
    let q = if q.w < 0.0 { -q } else { q };
    let xyz = DVec3::new(q.x, q.y, q.z);
    let angle = 2.0 * xyz.length().atan2(q.w);
    let scale = if angle <= 1e-3 {
        let angle2 = angle * angle;
        2.0 + angle2 / 12.0 + 7.0 * angle2 * angle2 / 2880.0
    } else {
        angle / (angle / 2.0).sin()
    };
    xyz * scale
}

/// `scipy.spatial.transform.Rotation.from_quat`: the quaternion divided by its norm.
///
/// Returns `None` for a zero or non-finite quaternion.
#[must_use]
pub fn normalized(q: DQuat) -> Option<DQuat> {
    let norm = (q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w).sqrt();
    (norm > 0.0 && norm.is_finite()).then(|| q / norm)
}

fn skew(v: DVec3) -> DMat3 {
    // Columns of [[0, -z, y], [z, 0, -x], [-y, x, 0]].
    DMat3::from_cols(
        DVec3::new(0.0, v.z, -v.y),
        DVec3::new(-v.z, 0.0, v.x),
        DVec3::new(v.y, -v.x, 0.0),
    )
}

/// Matrix taking angular rates to rotation-vector derivatives at attitude `rotvec`.
fn angular_rate_to_rotvec_dot(rotvec: DVec3) -> DMat3 {
    let norm = rotvec.length();
    let k = if norm > 1e-4 {
        (1.0 - 0.5 * norm / (0.5 * norm).tan()) / (norm * norm)
    } else {
        1.0 / 12.0 + 1.0 / 720.0 * norm * norm
    };
    let s = skew(rotvec);
    DMat3::IDENTITY + 0.5 * s + k * (s * s)
}

/// Matrix taking rotation-vector derivatives to angular rates at attitude `rotvec`.
fn rotvec_dot_to_angular_rate(rotvec: DVec3) -> DMat3 {
    let norm = rotvec.length();
    let (k1, k2) = if norm > 1e-4 {
        (
            (1.0 - norm.cos()) / (norm * norm),
            (norm - norm.sin()) / (norm * norm * norm),
        )
    } else {
        (0.5 - norm * norm / 24.0, 1.0 / 6.0 - norm * norm / 120.0)
    };
    let s = skew(rotvec);
    DMat3::IDENTITY - k1 * s + k2 * (s * s)
}

/// The term of the angular acceleration quadratic in the rotation-vector derivative.
fn angular_acceleration_nonlinear_term(rotvec: DVec3, rotvec_dot: DVec3) -> DVec3 {
    let norm = rotvec.length();
    let dp = rotvec.dot(rotvec_dot);
    let cp = rotvec.cross(rotvec_dot);
    let ccp = rotvec.cross(cp);
    let dccp = rotvec_dot.cross(cp);
    let (k1, k2, k3) = if norm > 1e-4 {
        let n2 = norm * norm;
        (
            (-norm * norm.sin() - 2.0 * (norm.cos() - 1.0)) / (n2 * n2),
            (-2.0 * norm + 3.0 * norm.sin() - norm * norm.cos()) / (n2 * n2 * norm),
            (norm - norm.sin()) / (n2 * norm),
        )
    } else {
        let n2 = norm * norm;
        (
            1.0 / 12.0 - n2 / 180.0,
            -1.0 / 60.0 + n2 / 12604.0,
            1.0 / 6.0 - n2 / 120.0,
        )
    };
    dp * (k1 * cp + k2 * ccp) + k3 * dccp
}

/// A rotation spline through unit quaternions at strictly increasing times.
#[derive(Clone, Debug)]
pub struct RotationSpline {
    times: Vec<f64>,
    /// The (normalised) rotations at the knots.
    rotations: Vec<DQuat>,
    /// Per segment: coefficients of the rotation vector in `(t - t_i)^3, ^2, ^1`.
    coefficients: Vec<[DVec3; 3]>,
}

impl RotationSpline {
    /// Builds the spline through `rotations` (any sign, any non-zero norm) at `times`.
    ///
    /// # Errors
    /// [`TrajectoryError::TooFewKeyframes`] with fewer than 2 rotations,
    /// [`TrajectoryError::LengthMismatch`], [`TrajectoryError::KnotsNotIncreasing`] and
    /// [`TrajectoryError::BadRotation`] for a zero or non-finite quaternion.
    pub fn new(times: &[f64], rotations: &[DQuat]) -> Result<Self, TrajectoryError> {
        check_knots(times, rotations.len())?;
        let n = times.len();
        let rotations = rotations
            .iter()
            .enumerate()
            .map(|(index, &q)| normalized(q).ok_or(TrajectoryError::BadRotation { index }))
            .collect::<Result<Vec<_>, _>>()?;
        let dt: Vec<f64> = times.windows(2).map(|p| p[1] - p[0]).collect();
        let rotvecs: Vec<DVec3> = rotations
            .windows(2)
            .map(|r| rotvec_from_quat(r[0].conjugate() * r[1]))
            .collect();
        let mut angular_rates: Vec<DVec3> = rotvecs.iter().zip(&dt).map(|(&r, &h)| r / h).collect();
        let rotvecs_dot = if n == 2 {
            angular_rates.clone()
        } else {
            solve_for_angular_rates(&dt, &mut angular_rates, &rotvecs)
        };
        let coefficients = (0..n - 1)
            .map(|i| {
                let h = dt[i];
                let (r, w, rd) = (rotvecs[i], angular_rates[i], rotvecs_dot[i]);
                [
                    (-2.0 * r + h * w + h * rd) / (h * h * h),
                    (3.0 * r - 2.0 * h * w - h * rd) / (h * h),
                    w,
                ]
            })
            .collect();
        Ok(Self {
            times: times.to_vec(),
            rotations,
            coefficients,
        })
    }

    /// The knot times.
    #[must_use]
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The rotation at time `t` (outside the knots the first or last segment is extrapolated,
    /// as scipy does).
    #[must_use]
    pub fn evaluate(&self, t: f64) -> DQuat {
        let segment = segment_index(&self.times, t);
        let [c0, c1, c2] = self.coefficients[segment];
        let s = t - self.times[segment];
        let rotvec = ((c0 * s + c1) * s + c2) * s;
        self.rotations[segment] * quat_from_rotvec(rotvec)
    }
}

/// scipy's `_solve_for_angular_rates`. On entry `angular_rates[i] = rotvecs[i] / dt[i]`; on exit
/// `angular_rates[i]` is the angular rate at the start of segment `i` and the returned vector
/// holds each segment's rotation-vector derivative at its end.
fn solve_for_angular_rates(
    dt: &[f64],
    angular_rates: &mut [DVec3],
    rotvecs: &[DVec3],
) -> Vec<DVec3> {
    let segments = rotvecs.len(); // N - 1
    let unknowns = segments - 1; // N - 2 interior knots
    let rate_first = angular_rates[0];
    let a: Vec<DMat3> = rotvecs
        .iter()
        .map(|&r| angular_rate_to_rotvec_dot(r))
        .collect();
    let a_inv: Vec<DMat3> = rotvecs
        .iter()
        .map(|&r| rotvec_dot_to_angular_rate(r))
        .collect();
    // Block row b (unknown = rate at knot b + 1): sub block 2 A_inv[b] / dt[b] (b >= 1), diagonal
    // 4 (1/dt[b] + 1/dt[b+1]) I, super block 2 A[b+1] / dt[b+1] (b + 1 < unknowns).
    let diag: Vec<f64> = (0..unknowns)
        .map(|b| 4.0 * (1.0 / dt[b] + 1.0 / dt[b + 1]))
        .collect();
    let sub: Vec<DMat3> = (0..unknowns).map(|b| a_inv[b] * (2.0 / dt[b])).collect();
    let sup: Vec<DMat3> = (0..unknowns)
        .map(|b| a[b + 1] * (2.0 / dt[b + 1]))
        .collect();
    let mut b0: Vec<DVec3> = (0..unknowns)
        .map(|b| 6.0 * (rotvecs[b] * dt[b].powf(-2.0) + rotvecs[b + 1] * dt[b + 1].powf(-2.0)))
        .collect();
    b0[0] -= 2.0 / dt[0] * (a_inv[0] * rate_first);
    let last = segments - 1;
    b0[unknowns - 1] -= 2.0 / dt[last] * (a[last] * angular_rates[last]);

    let mut rhs = vec![DVec3::ZERO; unknowns];
    let mut scratch = BlockThomas::new(unknowns);
    for _ in 0..MAX_ITER {
        for b in 0..unknowns {
            let rotvec_dot = a[b] * angular_rates[b];
            rhs[b] = b0[b] - angular_acceleration_nonlinear_term(rotvecs[b], rotvec_dot);
        }
        scratch.solve(&sub, &diag, &sup, &rhs);
        let mut converged = true;
        for (old, &new) in angular_rates[..unknowns].iter_mut().zip(&scratch.solution) {
            let delta = (new - *old).abs();
            let bound = TOL * (DVec3::ONE + new.abs());
            if !delta.cmplt(bound).all() {
                converged = false;
            }
            *old = new;
        }
        if converged {
            break;
        }
    }
    let rotvecs_dot: Vec<DVec3> = a
        .iter()
        .zip(angular_rates.iter())
        .map(|(m, &w)| *m * w)
        .collect();
    // Shift: rates at the segment starts are [first, solved...]; the last knot's rate drops out.
    angular_rates.copy_within(0..unknowns, 1);
    angular_rates[0] = rate_first;
    rotvecs_dot
}

/// Block-tridiagonal solver (block Thomas algorithm) with 3 x 3 blocks and scalar diagonal
/// blocks; the system here is block diagonally dominant, so no pivoting is needed.
struct BlockThomas {
    modified_sup: Vec<DMat3>,
    modified_rhs: Vec<DVec3>,
    solution: Vec<DVec3>,
}

impl BlockThomas {
    fn new(n: usize) -> Self {
        Self {
            modified_sup: vec![DMat3::ZERO; n],
            modified_rhs: vec![DVec3::ZERO; n],
            solution: vec![DVec3::ZERO; n],
        }
    }

    /// Solves rows `sub[b] x[b-1] + diag[b] x[b] + sup[b] x[b+1] = rhs[b]` (`sub[0]` and
    /// `sup[n-1]` unused).
    fn solve(&mut self, sub: &[DMat3], diag: &[f64], sup: &[DMat3], rhs: &[DVec3]) {
        let n = diag.len();
        for b in 0..n {
            let mut pivot = DMat3::from_diagonal(DVec3::splat(diag[b]));
            let mut r = rhs[b];
            if b > 0 {
                pivot -= sub[b] * self.modified_sup[b - 1];
                r -= sub[b] * self.modified_rhs[b - 1];
            }
            let inverse = pivot.inverse();
            self.modified_sup[b] = if b + 1 < n {
                inverse * sup[b]
            } else {
                DMat3::ZERO
            };
            self.modified_rhs[b] = inverse * r;
        }
        for b in (0..n).rev() {
            let mut x = self.modified_rhs[b];
            if b + 1 < n {
                x -= self.modified_sup[b] * self.solution[b + 1];
            }
            self.solution[b] = x;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotvec_round_trip() {
        for v in [
            DVec3::new(0.1, -0.2, 0.3),
            DVec3::new(1e-5, 2e-5, 0.0),
            DVec3::new(2.5, 0.5, -1.0),
        ] {
            let back = rotvec_from_quat(quat_from_rotvec(v));
            assert!((back - v).length() < 1e-12, "{v} -> {back}");
        }
    }

    #[test]
    fn rate_matrices_are_inverse() {
        let r = DVec3::new(0.4, -0.7, 1.1);
        let product = angular_rate_to_rotvec_dot(r) * rotvec_dot_to_angular_rate(r);
        assert!(product.abs_diff_eq(DMat3::IDENTITY, 1e-12));
    }
}
