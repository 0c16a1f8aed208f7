//! 3D Gaussians and their weighted merge (paper eqs. 10-11, docs/fross-spec.md section 3).

use glam::{DMat3, DVec3};

/// A 3D Gaussian in world coordinates (metres).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gaussian {
    /// Mean, in metres.
    pub mean: DVec3,
    /// Covariance, in square metres (column-major `glam` matrix; `covariance.col(c)[r]` is row
    /// `r`, column `c`).
    pub covariance: DMat3,
}

impl Gaussian {
    /// A Gaussian from its mean and covariance.
    #[must_use]
    pub const fn new(mean: DVec3, covariance: DMat3) -> Self {
        Self { mean, covariance }
    }

    /// Merges two Gaussians with weights `weight_a` and `weight_b` (docs/fross-spec.md section 3):
    /// `mu = (w_a mu_a + w_b mu_b) / (w_a + w_b)` and
    /// `Sigma = (w_a S_a + w_b S_b) / (w_a + w_b) + w_a w_b d d^T / (w_a + w_b)^2` with
    /// `d = mu_a - mu_b`. The caller guarantees `w_a + w_b > 0`.
    #[must_use]
    pub fn merged(&self, weight_a: f64, other: &Self, weight_b: f64) -> Self {
        let total = weight_a + weight_b;
        let total_squared = total * total;
        let weight_product = weight_a * weight_b;
        let d = self.mean - other.mean;
        let mean = (self.mean * weight_a + other.mean * weight_b) / total;
        // Column by column, dividing (not multiplying by a reciprocal) as numpy does.
        let column = |a: DVec3, b: DVec3, d_c: f64| {
            (a * weight_a + b * weight_b) / total + d * d_c * weight_product / total_squared
        };
        let covariance = DMat3::from_cols(
            column(self.covariance.x_axis, other.covariance.x_axis, d.x),
            column(self.covariance.y_axis, other.covariance.y_axis, d.y),
            column(self.covariance.z_axis, other.covariance.z_axis, d.z),
        );
        Self { mean, covariance }
    }
}

/// The outer product `a b^T`.
#[must_use]
pub fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

/// Row `r`, column `c` of a column-major matrix.
#[must_use]
pub fn at(m: &DMat3, row: usize, col: usize) -> f64 {
    m.col(col)[row]
}

/// A matrix from rows (as written in JSON: `rows[r][c]`).
#[must_use]
pub fn from_rows(rows: &[[f64; 3]; 3]) -> DMat3 {
    DMat3::from_cols_array_2d(rows).transpose()
}

/// The rows of a matrix (`rows[r][c]`).
#[must_use]
pub fn to_rows(m: &DMat3) -> [[f64; 3]; 3] {
    m.transpose().to_cols_array_2d()
}
