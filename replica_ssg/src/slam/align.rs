//! Umeyama's least-squares similarity alignment of two point sets (IEEE PAMI 13(4), 1991), with
//! the 3 x 3 SVD it needs (one-sided Jacobi, accurate to a few ulps).

use glam::{DMat3, DVec3};

/// The transform that maps estimated positions onto the ground truth: `y = scale * rotation * x +
/// translation`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Similarity {
    /// Rotation.
    pub rotation: DMat3,
    /// Translation.
    pub translation: DVec3,
    /// Scale (1 for a rigid alignment).
    pub scale: f64,
}

impl Similarity {
    /// The identity.
    pub const IDENTITY: Self = Self {
        rotation: DMat3::IDENTITY,
        translation: DVec3::ZERO,
        scale: 1.0,
    };

    /// Maps a point.
    #[must_use]
    pub fn apply(&self, x: DVec3) -> DVec3 {
        self.scale * (self.rotation * x) + self.translation
    }
}

/// Why an alignment is impossible.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum AlignError {
    /// Fewer than 3 point pairs, or the two sets have different lengths.
    #[error("alignment needs at least 3 pairs of positions, found {0}")]
    TooFewPoints(usize),
    /// The positions lie on a line or a point: the rotation is not determined.
    #[error("the positions are degenerate (on a line or a point): alignment is not determined")]
    Degenerate,
}

/// The singular value decomposition `a = u * diag(d) * v^T` of a 3 x 3 matrix: `d` descending and
/// non-negative, `u` and `v` orthogonal.
#[must_use]
pub fn svd3(a: DMat3) -> (DMat3, DVec3, DMat3) {
    let mut w = [a.x_axis, a.y_axis, a.z_axis];
    let mut v = [DVec3::X, DVec3::Y, DVec3::Z];
    for _ in 0..64 {
        let mut rotated = false;
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            let alpha = w[p].length_squared();
            let beta = w[q].length_squared();
            let gamma = w[p].dot(w[q]);
            if gamma == 0.0 || gamma.abs() <= f64::EPSILON * (alpha * beta).sqrt() {
                continue;
            }
            rotated = true;
            let zeta = (beta - alpha) / (2.0 * gamma);
            let t = if zeta.abs() > 1e150 {
                0.5 / zeta
            } else {
                zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt())
            };
            let c = 1.0 / (1.0 + t * t).sqrt();
            let s = c * t;
            let (wp, wq) = (w[p], w[q]);
            w[p] = c * wp - s * wq;
            w[q] = s * wp + c * wq;
            let (vp, vq) = (v[p], v[q]);
            v[p] = c * vp - s * vq;
            v[q] = s * vp + c * vq;
        }
        if !rotated {
            break;
        }
    }
    let mut order = [0, 1, 2];
    let norms = w.map(DVec3::length);
    order.sort_by(|&i, &j| norms[j].total_cmp(&norms[i]));
    let d = DVec3::new(norms[order[0]], norms[order[1]], norms[order[2]]);
    let scale = d.x.max(f64::MIN_POSITIVE);
    let mut u = [DVec3::ZERO; 3];
    let mut vs = [DVec3::ZERO; 3];
    for (k, &i) in order.iter().enumerate() {
        vs[k] = v[i];
        u[k] = if norms[i] > scale * 1e-15 {
            w[i] / norms[i]
        } else {
            DVec3::ZERO
        };
    }
    // Complete u for (numerically) zero singular values.
    if u[0] == DVec3::ZERO {
        u[0] = DVec3::X;
    }
    if u[1] == DVec3::ZERO {
        u[1] = u[0].any_orthonormal_vector();
    }
    if u[2] == DVec3::ZERO {
        u[2] = u[0].cross(u[1]);
    }
    (
        DMat3::from_cols(u[0], u[1], u[2]),
        d,
        DMat3::from_cols(vs[0], vs[1], vs[2]),
    )
}

/// Umeyama's alignment of `x` (estimate) onto `y` (ground truth), as `evo`'s
/// `umeyama_alignment` computes it: means, `sigma_x = mean |x - mean_x|^2`, the covariance
/// `mean (y - mean_y)(x - mean_x)^T`, its SVD `U D V^T`, `S = diag(1, 1, sign det(U) det(V))`,
/// `R = U S V^T`, `scale = trace(D S) / sigma_x` (with `with_scale`, else 1), `t = mean_y - scale
/// R mean_x`.
///
/// # Errors
/// [`AlignError`] for fewer than 3 pairs or degenerate positions.
pub fn umeyama(x: &[DVec3], y: &[DVec3], with_scale: bool) -> Result<Similarity, AlignError> {
    let n = x.len();
    if n < 3 || y.len() != n {
        return Err(AlignError::TooFewPoints(n.min(y.len())));
    }
    let count = n as f64;
    let mean_x = x.iter().copied().sum::<DVec3>() / count;
    let mean_y = y.iter().copied().sum::<DVec3>() / count;
    let sigma_x = x
        .iter()
        .map(|p| (*p - mean_x).length_squared())
        .sum::<f64>()
        / count;
    let mut cov = DMat3::ZERO;
    for (p, q) in x.iter().zip(y) {
        let (dx, dy) = (*p - mean_x, *q - mean_y);
        // outer(dy, dx): column j is dy * dx[j].
        cov += DMat3::from_cols(dy * dx.x, dy * dx.y, dy * dx.z);
    }
    cov *= 1.0 / count;
    let (u, d, v) = svd3(cov);
    if d.y <= f64::EPSILON * d.x.max(1.0) || sigma_x == 0.0 {
        return Err(AlignError::Degenerate);
    }
    let mut s = DVec3::ONE;
    if u.determinant() * v.determinant() < 0.0 {
        s.z = -1.0;
    }
    let rotation = u * DMat3::from_diagonal(s) * v.transpose();
    let scale = if with_scale { d.dot(s) / sigma_x } else { 1.0 };
    Ok(Similarity {
        rotation,
        translation: mean_y - scale * (rotation * mean_x),
        scale,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn svd_reconstructs() {
        let a = DMat3::from_cols(
            DVec3::new(2.0, -1.0, 0.5),
            DVec3::new(0.3, 4.0, -2.0),
            DVec3::new(1.0, 1.0, 1e-3),
        );
        let (u, d, v) = svd3(a);
        let back = u * DMat3::from_diagonal(d) * v.transpose();
        assert!(back.abs_diff_eq(a, 1e-13), "{back:?}");
        assert!(d.x >= d.y && d.y >= d.z && d.z >= 0.0);
        assert!((u.transpose() * u).abs_diff_eq(DMat3::IDENTITY, 1e-14));
        assert!((v.transpose() * v).abs_diff_eq(DMat3::IDENTITY, 1e-14));
    }

    #[test]
    fn recovers_a_similarity() {
        // y = 2 R x + t exactly: Umeyama returns (R, t, 2) with scale, and a rotation (not a
        // reflection) even for a planar set.
        let truth = Similarity {
            rotation: DMat3::from_euler(glam::EulerRot::ZYX, 0.4, -0.2, 1.1),
            translation: DVec3::new(0.5, -3.0, 2.0),
            scale: 2.0,
        };
        let x: Vec<DVec3> = (0..20)
            .map(|i| {
                let a = f64::from(i) * 0.7;
                DVec3::new(a.cos() * 3.0, a.sin(), 0.1 * f64::from(i % 3))
            })
            .collect();
        let y: Vec<DVec3> = x.iter().map(|p| truth.apply(*p)).collect();
        let found = umeyama(&x, &y, true).unwrap();
        assert!(found.rotation.abs_diff_eq(truth.rotation, 1e-12));
        assert!(found.translation.abs_diff_eq(truth.translation, 1e-12));
        assert!((found.scale - 2.0).abs() < 1e-12);
        let rigid = umeyama(&x, &y, false).unwrap();
        assert_eq!(rigid.scale, 1.0);
        assert!(rigid.rotation.abs_diff_eq(truth.rotation, 1e-12));
        let line: Vec<DVec3> = (0..5).map(|i| DVec3::X * f64::from(i)).collect();
        assert_eq!(umeyama(&line, &line, false), Err(AlignError::Degenerate));
        assert_eq!(
            umeyama(&line[..2], &line[..2], false),
            Err(AlignError::TooFewPoints(2))
        );
    }
}
