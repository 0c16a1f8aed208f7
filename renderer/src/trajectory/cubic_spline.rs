//! Cubic spline interpolation of 3-vectors with scipy's default `not-a-knot` boundary
//! conditions (`scipy.interpolate.CubicSpline(x, y)`, axis 0).

use glam::{DMat3, DVec3};

use super::error::TrajectoryError;

/// A piecewise cubic through `(knot_i, value_i)`, `C2` everywhere and with a continuous third
/// derivative at the second and the second-to-last knots (`not-a-knot`). With two knots it is the
/// straight line, with three the single parabola through them, as in scipy.
#[derive(Clone, Debug)]
pub struct CubicSpline {
    knots: Vec<f64>,
    /// Per segment: coefficients of `(x - knot_i)^3, ^2, ^1, ^0`.
    coefficients: Vec<[DVec3; 4]>,
}

impl CubicSpline {
    /// Builds the spline.
    ///
    /// # Errors
    /// [`TrajectoryError::TooFewKeyframes`] with fewer than 2 knots,
    /// [`TrajectoryError::KnotsNotIncreasing`] when the knots are not strictly increasing or
    /// not finite, and [`TrajectoryError::LengthMismatch`] when the lengths differ.
    pub fn new(knots: &[f64], values: &[DVec3]) -> Result<Self, TrajectoryError> {
        check_knots(knots, values.len())?;
        let n = knots.len();
        let dx: Vec<f64> = knots.windows(2).map(|p| p[1] - p[0]).collect();
        let slope: Vec<DVec3> = values
            .windows(2)
            .zip(&dx)
            .map(|(v, &h)| (v[1] - v[0]) / h)
            .collect();
        let derivatives = if n == 2 {
            vec![slope[0], slope[0]]
        } else if n == 3 {
            parabola_derivatives(&dx, &slope)
        } else {
            not_a_knot_derivatives(knots, &dx, &slope)
        };
        // scipy: t = (s_i + s_{i+1} - 2 m_i) / h; c0 = t / h; c1 = (m_i - s_i) / h - t.
        let coefficients = (0..n - 1)
            .map(|i| {
                let h = dx[i];
                let t = (derivatives[i] + derivatives[i + 1] - 2.0 * slope[i]) / h;
                [
                    t / h,
                    (slope[i] - derivatives[i]) / h - t,
                    derivatives[i],
                    values[i],
                ]
            })
            .collect();
        Ok(Self {
            knots: knots.to_vec(),
            coefficients,
        })
    }

    /// The knots.
    #[must_use]
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// The value at `x`; outside the knots the first or last cubic is extrapolated, as scipy's
    /// default `extrapolate=True` does.
    #[must_use]
    pub fn evaluate(&self, x: f64) -> DVec3 {
        let segment = segment_index(&self.knots, x);
        let [c0, c1, c2, c3] = self.coefficients[segment];
        let s = x - self.knots[segment];
        ((c0 * s + c1) * s + c2) * s + c3
    }
}

/// Checks the knots of a spline through `num_values` values: as many knots as values, at least
/// 2, finite and strictly increasing.
///
/// # Errors
/// [`TrajectoryError::LengthMismatch`], [`TrajectoryError::TooFewKeyframes`] or
/// [`TrajectoryError::KnotsNotIncreasing`], checked in that order.
pub(crate) fn check_knots(knots: &[f64], num_values: usize) -> Result<(), TrajectoryError> {
    let n = knots.len();
    if n != num_values {
        return Err(TrajectoryError::LengthMismatch {
            knots: n,
            values: num_values,
        });
    }
    if n < 2 {
        return Err(TrajectoryError::TooFewKeyframes { count: n });
    }
    for (index, pair) in knots.windows(2).enumerate() {
        if !pair[0].is_finite() || !pair[1].is_finite() || pair[1] <= pair[0] {
            return Err(TrajectoryError::KnotsNotIncreasing { index: index + 1 });
        }
    }
    Ok(())
}

/// The segment of `x` as scipy's `PPoly` picks it: the last knot `<= x` (right-continuous),
/// clamped to the first and last segments.
pub(crate) fn segment_index(knots: &[f64], x: f64) -> usize {
    let segments = knots.len().saturating_sub(1).max(1);
    let after = knots.partition_point(|&k| k <= x);
    after.saturating_sub(1).min(segments - 1)
}

/// Three knots with not-a-knot at both ends: the parabola through the points (scipy solves the
/// same 3 x 3 system).
fn parabola_derivatives(dx: &[f64], slope: &[DVec3]) -> Vec<DVec3> {
    // Rows: s0 + s1 = 2 m0; dx1 s0 + 2 (dx0 + dx1) s1 + dx0 s2 = 3 (dx0 m1 + dx1 m0); s1 + s2 = 2 m1.
    let a = DMat3::from_cols_array(&[
        1.0,
        dx[1],
        0.0,
        1.0,
        2.0 * (dx[0] + dx[1]),
        1.0,
        0.0,
        dx[0],
        1.0,
    ]);
    let inverse = a.inverse();
    let mut out = vec![DVec3::ZERO; 3];
    for axis in 0..3 {
        let rhs = DVec3::new(
            2.0 * slope[0][axis],
            3.0 * (dx[0] * slope[1][axis] + dx[1] * slope[0][axis]),
            2.0 * slope[1][axis],
        );
        let solution = inverse * rhs;
        for (k, value) in out.iter_mut().enumerate() {
            value[axis] = solution[k];
        }
    }
    out
}

/// Four or more knots: the tridiagonal system for the first derivatives at the knots, with
/// scipy's not-a-knot end rows, solved with Gaussian elimination with partial pivoting
/// (like LAPACK's `gtsv`; scipy calls the banded `gbsv`).
fn not_a_knot_derivatives(x: &[f64], dx: &[f64], slope: &[DVec3]) -> Vec<DVec3> {
    let n = x.len();
    let mut lower = vec![0.0; n]; // lower[i] = M[i][i-1]
    let mut diag = vec![0.0; n];
    let mut upper = vec![0.0; n]; // upper[i] = M[i][i+1]
    let mut rhs = vec![DVec3::ZERO; n];
    for i in 1..n - 1 {
        lower[i] = dx[i];
        diag[i] = 2.0 * (dx[i - 1] + dx[i]);
        upper[i] = dx[i - 1];
        rhs[i] = 3.0 * (dx[i] * slope[i - 1] + dx[i - 1] * slope[i]);
    }
    let d = x[2] - x[0];
    diag[0] = dx[1];
    upper[0] = d;
    rhs[0] = ((dx[0] + 2.0 * d) * dx[1] * slope[0] + dx[0] * dx[0] * slope[1]) / d;
    let d = x[n - 1] - x[n - 3];
    // scipy: A[1, -1] = dx[-2]; A[-1, -2] = x[-1] - x[-3];
    // b[-1] = (dx[-1]^2 slope[-2] + (2d + dx[-1]) dx[-2] slope[-1]) / d, with dx of length n - 1.
    diag[n - 1] = dx[n - 3];
    lower[n - 1] = d;
    rhs[n - 1] = (dx[n - 2] * dx[n - 2] * slope[n - 3]
        + (2.0 * d + dx[n - 2]) * dx[n - 3] * slope[n - 2])
        / d;
    solve_tridiagonal(lower, diag, upper, rhs)
}

/// Solves a tridiagonal system (`lower[0]` and `upper[n-1]` unused) with partial pivoting, as
/// LAPACK's `gtsv` does; a second super-diagonal holds the fill-in of row swaps.
fn solve_tridiagonal(
    mut lower: Vec<f64>,
    mut diag: Vec<f64>,
    mut upper: Vec<f64>,
    mut rhs: Vec<DVec3>,
) -> Vec<DVec3> {
    let n = diag.len();
    let mut upper2 = vec![0.0; n];
    for i in 0..n - 1 {
        let below = lower[i + 1];
        if below.abs() > diag[i].abs() {
            // Swap rows i and i+1.
            let (d, u, u2, r) = (diag[i], upper[i], upper2[i], rhs[i]);
            diag[i] = below;
            upper[i] = diag[i + 1];
            upper2[i] = if i + 2 < n { upper[i + 1] } else { 0.0 };
            rhs[i] = rhs[i + 1];
            let factor = d / diag[i];
            diag[i + 1] = u - factor * upper[i];
            upper[i + 1] = u2 - factor * upper2[i];
            rhs[i + 1] = r - factor * rhs[i];
        } else {
            let factor = below / diag[i];
            diag[i + 1] -= factor * upper[i];
            if i + 2 < n {
                upper[i + 1] -= factor * upper2[i];
            }
            rhs[i + 1] = rhs[i + 1] - factor * rhs[i];
        }
        lower[i + 1] = 0.0;
    }
    let mut out = vec![DVec3::ZERO; n];
    for i in (0..n).rev() {
        let mut value = rhs[i];
        if i + 1 < n {
            value -= upper[i] * out[i + 1];
        }
        if i + 2 < n {
            value -= upper2[i] * out[i + 2];
        }
        out[i] = value / diag[i];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_knots_is_a_line() {
        let s = CubicSpline::new(
            &[0.0, 4.0],
            &[DVec3::new(0.0, 1.0, 2.0), DVec3::new(4.0, -3.0, 2.0)],
        )
        .expect("valid");
        let v = s.evaluate(1.0);
        assert!((v - DVec3::new(1.0, 0.0, 2.0)).length() < 1e-15);
    }

    #[test]
    fn tridiagonal_with_pivoting() {
        // [[1, 2, 0], [3, 1, 1], [0, 1, 4]] x = [5, 8, 14] -> x = (1, 2, 3).
        let x = solve_tridiagonal(
            vec![0.0, 3.0, 1.0],
            vec![1.0, 1.0, 4.0],
            vec![2.0, 1.0, 0.0],
            vec![DVec3::splat(5.0), DVec3::splat(8.0), DVec3::splat(14.0)],
        );
        assert!((x[0] - DVec3::splat(1.0)).length() < 1e-12);
        assert!((x[1] - DVec3::splat(2.0)).length() < 1e-12);
        assert!((x[2] - DVec3::splat(3.0)).length() < 1e-12);
    }
}
