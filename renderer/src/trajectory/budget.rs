//! The frame budget of `extract_path.py`: frames per keyframe segment in proportion to the
//! segment's length (translation plus half the turn angle).

use glam::DVec3;

use super::Keyframe;
use super::error::TrajectoryError;

/// numpy's pairwise summation of a float64 array (`np.sum`), so that the sum of the segment
/// lengths rounds exactly as in the published script.
pub(crate) fn numpy_sum(values: &[f64]) -> f64 {
    const BLOCK: usize = 128;
    let n = values.len();
    if n < 8 {
        let mut sum = 0.0;
        for &v in values {
            sum += v;
        }
        sum
    } else if n <= BLOCK {
        let mut r = [0.0; 8];
        r.copy_from_slice(&values[..8]);
        let full = n - n % 8;
        let mut i = 8;
        while i < full {
            for (j, acc) in r.iter_mut().enumerate() {
                *acc += values[i + j];
            }
            i += 8;
        }
        let mut sum = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        for &v in &values[full..] {
            sum += v;
        }
        sum
    } else {
        let mut half = n / 2;
        half -= half % 8;
        numpy_sum(&values[..half]) + numpy_sum(&values[half..])
    }
}

/// numpy's `norm` of a 3-vector: `sqrt` of the squares summed left to right.
fn norm3(v: DVec3) -> f64 {
    (v.x * v.x + v.y * v.y + v.z * v.z).sqrt()
}

/// The length of segment `i` as the budget weighs it: `|t_{i+1} - t_i| + 0.5 * theta_i`, with
/// `theta_i = 2 acos(clip(|q_i . q_{i+1}|, -1, 1))` from the stored (w, x, y, z) quaternions.
#[must_use]
pub fn segment_length(a: &Keyframe, b: &Keyframe) -> f64 {
    let translation = norm3(b.translation - a.translation);
    let [w0, x0, y0, z0] = a.rotation_wxyz();
    let [w1, x1, y1, z1] = b.rotation_wxyz();
    let dot = w0 * w1 + x0 * x1 + y0 * y1 + z0 * z1;
    let angle = 2.0 * dot.abs().clamp(-1.0, 1.0).acos();
    1.0 * translation + 0.5 * angle
}

/// Frames per keyframe segment: `round_half_even(total_frames * L_i / sum L)`, with 0 raised to
/// 1, exactly as `extract_path.py` computes them (`(L_i / sum) * total`, numpy rounding).
///
/// # Errors
/// [`TrajectoryError::TooFewKeyframes`] with fewer than 2 keyframes,
/// [`TrajectoryError::NonFinite`] for a non-finite keyframe, and
/// [`TrajectoryError::ZeroLengthPath`] when all keyframes are the same pose, and
/// [`TrajectoryError::PathLengthNotFinite`] when the summed length overflows.
pub fn frame_budget(
    keyframes: &[Keyframe],
    total_frames: usize,
) -> Result<Vec<usize>, TrajectoryError> {
    if keyframes.len() < 2 {
        return Err(TrajectoryError::TooFewKeyframes {
            count: keyframes.len(),
        });
    }
    for (index, k) in keyframes.iter().enumerate() {
        if !k.translation.is_finite() || k.rotation_wxyz().iter().any(|v| !v.is_finite()) {
            return Err(TrajectoryError::NonFinite { index });
        }
    }
    let lengths: Vec<f64> = keyframes
        .windows(2)
        .map(|pair| segment_length(&pair[0], &pair[1]))
        .collect();
    let sum = numpy_sum(&lengths);
    if !sum.is_finite() {
        return Err(TrajectoryError::PathLengthNotFinite);
    }
    if sum <= 0.0 {
        return Err(TrajectoryError::ZeroLengthPath);
    }
    let total = total_frames as f64;
    Ok(lengths
        .iter()
        .map(|&length| {
            let frames = (length / sum * total).round_ties_even();
            // frames is finite and in [0, total]: the cast is exact.
            (frames as usize).max(1)
        })
        .collect())
}

/// The knot times in frames: `0` and the running sums of the budget. The last one is the
/// number of rendered frames (the last keyframe itself is not rendered).
#[must_use]
pub fn knot_times(frames_per_keyframe: &[usize]) -> Vec<usize> {
    let mut times = Vec::with_capacity(frames_per_keyframe.len() + 1);
    let mut t = 0;
    times.push(t);
    for &n in frames_per_keyframe {
        t += n;
        times.push(t);
    }
    times
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairwise_sum_matches_sequential_for_exact_values() {
        let values: Vec<f64> = (1..=300).map(f64::from).collect();
        assert_eq!(numpy_sum(&values), 45150.0);
        assert_eq!(numpy_sum(&values[..5]), 15.0);
        assert_eq!(numpy_sum(&values[..20]), 210.0);
    }

    #[test]
    fn budget_rounds_half_to_even_and_raises_zero() {
        let k = |x: f64| Keyframe::from_arrays([x, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]);
        // Lengths 1, 1, 2 of 4 with 10 frames: 2.5 -> 2, 2.5 -> 2, 5 -> 5.
        let frames = frame_budget(&[k(0.0), k(1.0), k(2.0), k(4.0)], 10).expect("valid");
        assert_eq!(frames, vec![2, 2, 5]);
        // A segment of length 0.001 of 1000 with 100 frames rounds to 0 and is raised to 1.
        let frames = frame_budget(&[k(0.0), k(0.001), k(1000.0)], 100).expect("valid");
        assert_eq!(frames, vec![1, 100]);
        assert_eq!(knot_times(&[1, 100]), vec![0, 1, 101]);
    }

    #[test]
    fn zero_and_overflowing_paths_are_told_apart() {
        let k = |x: f64| Keyframe::from_arrays([x, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]);
        assert!(matches!(
            frame_budget(&[k(2.0), k(2.0), k(2.0)], 10),
            Err(TrajectoryError::ZeroLengthPath)
        ));
        // Finite coordinates whose distances (1e308 each, 2e308 summed) overflow f64 (max ~1.8e308).
        assert!(matches!(
            frame_budget(&[k(0.0), k(1e308), k(0.0)], 10),
            Err(TrajectoryError::PathLengthNotFinite)
        ));
    }
}
