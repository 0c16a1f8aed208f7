//! The Hellinger distance between two 3D Gaussians (paper eqs. 8-9, docs/fross-spec.md section 3).

use glam::{DMat3, DVec3};

use crate::gaussian::Gaussian;

/// The determinant of a 3 x 3 matrix, `a . (b x c)` over its columns.
#[must_use]
pub fn determinant(m: &DMat3) -> f64 {
    m.x_axis.dot(m.y_axis.cross(m.z_axis))
}

/// `m^-1 v` and `det m` for a 3 x 3 matrix, without forming the inverse: the rows of the
/// inverse are `(b x c, c x a, a x b) / det` over the columns `a, b, c`.
#[must_use]
pub fn solve(m: &DMat3, v: DVec3) -> (DVec3, f64) {
    let bc = m.y_axis.cross(m.z_axis);
    let ca = m.z_axis.cross(m.x_axis);
    let ab = m.x_axis.cross(m.y_axis);
    let det = m.x_axis.dot(bc);
    (DVec3::new(bc.dot(v), ca.dot(v), ab.dot(v)) / det, det)
}

/// The Bhattacharyya distance
/// `B = 1/8 d^T S^-1 d + 1/2 ln(det S / sqrt(det S_a det S_b))` with `d = mu_a - mu_b` and
/// `S = (S_a + S_b) / 2`, given the determinants of both covariances (cached per node).
#[must_use]
pub fn bhattacharyya(a: &Gaussian, det_a: f64, b: &Gaussian, det_b: f64) -> f64 {
    let d = a.mean - b.mean;
    let s = (a.covariance + b.covariance) * 0.5;
    let (s_inv_d, det_s) = solve(&s, d);
    0.125 * d.dot(s_inv_d) + 0.5 * (det_s / (det_a * det_b).sqrt()).ln()
}

/// The Hellinger distance `H = sqrt(1 - exp(-B))` between two Gaussians, given the determinants
/// of their covariances. 0 for identical Gaussians, close to 1 for far-apart ones. Degenerate
/// input (a singular or indefinite covariance) gives NaN, as the published numpy code does; the
/// merge treats NaN as numpy's `argmin` does (see [`crate::graph`]).
#[must_use]
pub fn hellinger_with_determinants(a: &Gaussian, det_a: f64, b: &Gaussian, det_b: f64) -> f64 {
    (1.0 - (-bhattacharyya(a, det_a, b, det_b)).exp()).sqrt()
}

/// The Hellinger distance between two Gaussians (computes both determinants).
#[must_use]
pub fn hellinger(a: &Gaussian, b: &Gaussian) -> f64 {
    hellinger_with_determinants(a, determinant(&a.covariance), b, determinant(&b.covariance))
}
