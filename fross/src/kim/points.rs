//! Kim et al.'s node model: 3D points of a centre window of each box, the noise and outlier
//! filters (docs/fross-variants.md section 3.1).

use glam::DVec3;
use kiddo::{ImmutableKdTree, SquaredEuclidean};

use crate::lift::{DepthImage, FrameObject};
use schema::{Intrinsics, Pose};

/// A point is kept when every world coordinate is strictly inside `(-10, 10)` metres
/// (`resampling_boundingbox_size.range = 10.0`).
pub const NOISE_RANGE: f64 = 10.0;
/// Neighbours of the statistical outlier filter (`mean_k = 10`, open3d `nb_neighbors`).
pub const OUTLIER_NEIGHBOURS: usize = 10;
/// Standard deviation ratio of the outlier filter (`thres = 1.0`, open3d `std_ratio`).
pub const OUTLIER_STD_RATIO: f64 = 1.0;
/// A box needs more than this many points after the noise filter (`len(window_3d_pts) <= 10`).
pub const MIN_WINDOW_POINTS: usize = 10;

/// The centre window of a box, `[x_min, x_max) x [y_min, y_max)` in pixels
/// (`make_window_size`): under 30 pixels the middle 3/10..7/10, under 60 the middle
/// 8/20..12/20, else 12/30..18/30 of the size, offset from `int(centre - size / 2)`.
#[must_use]
pub fn window(object: &FrameObject) -> (i64, i64, i64, i64) {
    let range = |centre: i64, size: i64| -> (i64, i64) {
        // x1 = centre - size / 2 (true division), truncated toward zero by int().
        let start = (centre as f64 - size as f64 / 2.0) as i64;
        let s = size as f64;
        let (a, b) = if size < 30 {
            (s * 3.0 / 10.0, s * 7.0 / 10.0)
        } else if size < 60 {
            (s * 8.0 / 20.0, s * 12.0 / 20.0)
        } else {
            (s * 12.0 / 30.0, s * 18.0 / 30.0)
        };
        (start + a as i64, start + b as i64)
    };
    let (x0, x1) = range(object.center_u, object.width);
    let (y0, y1) = range(object.center_v, object.height);
    (x0, x1, y0, y1)
}

/// numpy's index rule on one axis: a negative index counts from the end; `None` outside (where
/// the published code would raise `IndexError`).
fn wrap(index: i64, size: u32) -> Option<i64> {
    let size = i64::from(size);
    let i = if index < 0 { index + size } else { index };
    (0..size).contains(&i).then_some(i)
}

/// The world points of a box's centre window, columns outer and rows inner (the published loop
/// order), each `R (((u - cx) / fx, (v - cy) / fy, 1) * depth) + t`, kept when inside the noise
/// range. Pixels with depth 0 are not skipped (they land on the camera centre), as published.
#[must_use]
pub fn window_points(
    object: &FrameObject,
    depth: &DepthImage<'_>,
    pose: &Pose,
    intrinsics: &Intrinsics,
) -> Vec<DVec3> {
    let (x0, x1, y0, y1) = window(object);
    let mut points = Vec::new();
    for u in x0..x1 {
        let Some(uu) = wrap(u, depth.width) else {
            continue;
        };
        for v in y0..y1 {
            let Some(vv) = wrap(v, depth.height) else {
                continue;
            };
            let d = depth.at(uu, vv);
            let x = (u as f64 - intrinsics.cx) / intrinsics.fx;
            let y = (v as f64 - intrinsics.cy) / intrinsics.fy;
            let camera = DVec3::new(x * d, y * d, d);
            let world = pose.rotation * camera + pose.translation;
            if world.abs().max_element() < NOISE_RANGE {
                points.push(world);
            }
        }
    }
    points
}

/// open3d's `remove_statistical_outlier(nb_neighbors, std_ratio)`: each point's mean distance
/// to its `k` nearest points (itself included, distance 0); the mean of the positive ones over
/// *all* points and their standard deviation (Bessel's correction); a point is kept when its
/// mean distance is positive and strictly below `mean + std_ratio * std`. Order is kept.
#[must_use]
pub fn statistical_outlier_filter(points: &[DVec3], k: usize, std_ratio: f64) -> Vec<DVec3> {
    let n = points.len();
    if n == 0 || k == 0 {
        return Vec::new();
    }
    let coordinates: Vec<[f64; 3]> = points.iter().map(glam::DVec3::to_array).collect();
    let tree: ImmutableKdTree<f64, 3> = ImmutableKdTree::new_from_slice(&coordinates);
    let neighbours = std::num::NonZeroUsize::new(k.min(n)).unwrap_or(std::num::NonZeroUsize::MIN);
    let mut averages = Vec::with_capacity(n);
    let mut distances = Vec::with_capacity(k);
    for p in &coordinates {
        distances.clear();
        distances.extend(
            tree.nearest_n::<SquaredEuclidean>(p, neighbours)
                .into_iter()
                .map(|nn| nn.distance),
        );
        distances.sort_by(f64::total_cmp);
        let sum: f64 = distances.iter().map(|d| d.sqrt()).sum();
        averages.push(sum / distances.len() as f64);
    }
    let valid = n as f64;
    let mean = averages.iter().filter(|&&a| a > 0.0).sum::<f64>() / valid;
    let squares: f64 = averages
        .iter()
        .filter(|&&a| a > 0.0)
        .map(|a| (a - mean) * (a - mean))
        .sum();
    let std = (squares / (valid - 1.0)).sqrt();
    let threshold = mean + std_ratio * std;
    points
        .iter()
        .zip(&averages)
        .filter(|&(_, &a)| a > 0.0 && a < threshold)
        .map(|(p, _)| *p)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_sizes_follow_the_three_bands() {
        // Width 20 (< 30) at centre 50: x1 = 40, 40 + int(6) .. 40 + int(14).
        let o = FrameObject {
            class: 0,
            center_u: 50,
            center_v: 50,
            width: 20,
            height: 45,
        };
        // Height 45 (< 60): y1 = int(27.5) = 27, 27 + int(18) .. 27 + int(27).
        assert_eq!(window(&o), (46, 54, 45, 54));
        // Size 100: x1 = 0, int(40) .. int(60).
        let o = FrameObject {
            class: 0,
            center_u: 50,
            center_v: 50,
            width: 100,
            height: 100,
        };
        assert_eq!(window(&o), (40, 60, 40, 60));
        // A box at the left edge: int(-2.5) truncates toward zero to -2.
        let o = FrameObject {
            class: 0,
            center_u: 2,
            center_v: 2,
            width: 9,
            height: 9,
        };
        assert_eq!(window(&o), (0, 4, 0, 4));
    }

    #[test]
    fn outlier_filter_drops_the_far_point_and_coincident_points() {
        // Eleven points on a line 0.1 m apart, and one far away at 5 m.
        let mut points: Vec<DVec3> = (0..11)
            .map(|i| DVec3::new(f64::from(i) * 0.1, 0.0, 0.0))
            .collect();
        points.push(DVec3::new(5.0, 0.0, 0.0));
        let kept = statistical_outlier_filter(&points, 10, 1.0);
        assert!(!kept.contains(&DVec3::new(5.0, 0.0, 0.0)));
        assert!(kept.len() >= 5 && kept.len() <= 11, "{}", kept.len());
        // Points that coincide with all their neighbours have a mean distance of 0: dropped.
        let same = vec![DVec3::ONE; 12];
        assert!(statistical_outlier_filter(&same, 10, 1.0).is_empty());
    }

    #[test]
    fn outlier_filter_hand_computed() {
        // Three points at x = 0, 1, 3 with k = 2 (self + nearest): mean distances (0 + 1) / 2,
        // (0 + 1) / 2 and (0 + 2) / 2 = 0.5, 0.5, 1; their mean 2/3, std
        // sqrt(((1/6)^2 * 2 + (1/3)^2) / 2) = sqrt(1/12) = 0.289; threshold 0.955: x = 3 (1.0) is
        // dropped.
        let points = [DVec3::ZERO, DVec3::X, DVec3::new(3.0, 0.0, 0.0)];
        assert_eq!(
            statistical_outlier_filter(&points, 2, 1.0),
            vec![DVec3::ZERO, DVec3::X]
        );
    }
}
