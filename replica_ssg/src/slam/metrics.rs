//! Trajectory error (docs/slam.md section 6): the absolute trajectory error (ATE) of the camera
//! centres after an Umeyama alignment, and the relative pose error (RPE) over a fixed frame step,
//! with the definitions of the `evo` package (`evo_ape`, `evo_rpe --all_pairs`).

use glam::{DMat3, DVec3};
use schema::Pose;

use super::align::{AlignError, Similarity, umeyama};

/// How the estimate is aligned to the ground truth before the errors are measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Alignment {
    /// Rotation and translation (`evo_ape --align`).
    Se3,
    /// Rotation, translation and scale (`evo_ape --align --correct_scale`; what ORB-SLAM3's
    /// `evaluate_ate_scale.py` does).
    Sim3,
    /// None: the estimate is compared in the ground truth's world frame as it is.
    None,
}

/// Summary statistics of a list of errors, as `evo` reports them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stats {
    /// Number of errors.
    pub count: usize,
    /// Root mean square.
    pub rmse: f64,
    /// Mean.
    pub mean: f64,
    /// Median (mean of the two middle values for an even count).
    pub median: f64,
    /// Population standard deviation.
    pub std: f64,
    /// Smallest.
    pub min: f64,
    /// Largest.
    pub max: f64,
}

impl Stats {
    /// The statistics of `errors` (all zeros for none).
    #[must_use]
    pub fn of(errors: &[f64]) -> Self {
        let count = errors.len();
        if count == 0 {
            return Self::default();
        }
        let n = count as f64;
        let mean = errors.iter().sum::<f64>() / n;
        let sse = errors.iter().map(|e| e * e).sum::<f64>();
        let var = errors.iter().map(|e| (e - mean) * (e - mean)).sum::<f64>() / n;
        let mut sorted = errors.to_vec();
        sorted.sort_by(f64::total_cmp);
        let median = if count % 2 == 1 {
            sorted[count / 2]
        } else {
            0.5 * (sorted[count / 2 - 1] + sorted[count / 2])
        };
        Self {
            count,
            rmse: (sse / n).sqrt(),
            mean,
            median,
            std: var.sqrt(),
            min: sorted[0],
            max: sorted[count - 1],
        }
    }
}

/// The absolute trajectory error of an estimate.
#[derive(Clone, Debug, PartialEq)]
pub struct Ate {
    /// The alignment applied to the estimate.
    pub alignment: Similarity,
    /// Per pose: the distance between the ground-truth and the aligned estimated camera centre.
    pub errors: Vec<f64>,
    /// Their statistics (metres).
    pub stats: Stats,
}

/// Aligns `estimate` to `ground_truth` (pairs in the same order) and measures the distances of
/// the camera centres.
///
/// # Errors
/// [`AlignError`] when an alignment is asked for and the positions do not determine it.
pub fn ate(
    ground_truth: &[Pose],
    estimate: &[Pose],
    alignment: Alignment,
) -> Result<Ate, AlignError> {
    let y: Vec<DVec3> = ground_truth.iter().map(|p| p.translation).collect();
    let x: Vec<DVec3> = estimate.iter().map(|p| p.translation).collect();
    let similarity = match alignment {
        Alignment::None => Similarity::IDENTITY,
        Alignment::Se3 => umeyama(&x, &y, false)?,
        Alignment::Sim3 => umeyama(&x, &y, true)?,
    };
    let errors: Vec<f64> = x
        .iter()
        .zip(&y)
        .map(|(p, q)| (similarity.apply(*p) - *q).length())
        .collect();
    let stats = Stats::of(&errors);
    Ok(Ate {
        alignment: similarity,
        errors,
        stats,
    })
}

/// The estimate under an alignment: positions mapped, rotations turned (`evo`'s `scale` then
/// `transform`).
#[must_use]
pub fn aligned(pose: &Pose, similarity: &Similarity) -> Pose {
    Pose {
        rotation: similarity.rotation * pose.rotation,
        translation: similarity.apply(pose.translation),
    }
}

/// `a^-1 b` of rigid poses.
fn relative(a: &Pose, b: &Pose) -> Pose {
    let rt = a.rotation.transpose();
    Pose {
        rotation: rt * b.rotation,
        translation: rt * (b.translation - a.translation),
    }
}

/// The rotation angle of a rotation matrix in radians, `atan2(|vee(R - R^T)| / 2, (tr R - 1) /
/// 2)` (accurate for small and large angles).
#[must_use]
pub fn rotation_angle(r: &DMat3) -> f64 {
    let vee = DVec3::new(
        r.y_axis.z - r.z_axis.y,
        r.z_axis.x - r.x_axis.z,
        r.x_axis.y - r.y_axis.x,
    );
    let trace = r.x_axis.x + r.y_axis.y + r.z_axis.z;
    (0.5 * vee.length()).atan2(0.5 * (trace - 1.0))
}

/// The relative pose error over a fixed step.
#[derive(Clone, Debug, PartialEq)]
pub struct Rpe {
    /// The step in frames.
    pub delta: usize,
    /// Translation part `|t(E)|` of `E = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j)`, metres.
    pub translation: Stats,
    /// Rotation angle of `E`, degrees.
    pub rotation_deg: Stats,
    /// The translation errors, one per pair.
    pub translation_errors: Vec<f64>,
    /// The rotation errors (degrees), one per pair.
    pub rotation_errors_deg: Vec<f64>,
}

/// The RPE over every pair of poses `delta` frames apart that both have an estimate (`evo_rpe
/// --delta <delta> --delta_unit f --all_pairs` on a trajectory without gaps). `frames` are the
/// frame indices of the pairs `(ground_truth[k], estimate[k])`, ascending; the estimate is taken
/// under `similarity` (its scale matters; a rigid alignment cancels).
#[must_use]
pub fn rpe(
    frames: &[usize],
    ground_truth: &[Pose],
    estimate: &[Pose],
    similarity: &Similarity,
    delta: usize,
) -> Rpe {
    let mut translation = Vec::new();
    let mut rotation = Vec::new();
    for (i, &frame) in frames.iter().enumerate() {
        let Some(target) = frame.checked_add(delta) else {
            continue;
        };
        let Ok(j) = frames[i..].binary_search(&target).map(|k| k + i) else {
            continue;
        };
        let dq = relative(&ground_truth[i], &ground_truth[j]);
        let dp = relative(
            &aligned(&estimate[i], similarity),
            &aligned(&estimate[j], similarity),
        );
        let e = relative(&dq, &dp);
        translation.push(e.translation.length());
        rotation.push(rotation_angle(&e.rotation).to_degrees());
    }
    Rpe {
        delta,
        translation: Stats::of(&translation),
        rotation_deg: Stats::of(&rotation),
        translation_errors: translation,
        rotation_errors_deg: rotation,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stats_by_hand() {
        // errors 1, 2, 3, 4: rmse sqrt(30/4), mean 2.5, median 2.5, std sqrt(1.25).
        let s = Stats::of(&[4.0, 1.0, 3.0, 2.0]);
        assert_eq!(
            (s.count, s.mean, s.median, s.min, s.max),
            (4, 2.5, 2.5, 1.0, 4.0)
        );
        assert!((s.rmse - 7.5f64.sqrt()).abs() < 1e-15);
        assert!((s.std - 1.25f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn angle_small_and_large() {
        for angle in [1e-9, 0.3, 3.0] {
            let r = DMat3::from_axis_angle(DVec3::new(1.0, 2.0, -0.5).normalize(), angle);
            assert!((rotation_angle(&r) - angle).abs() < 1e-15 * angle.max(1.0) * 10.0);
        }
    }

    #[test]
    fn rigid_offset_has_zero_error_after_alignment() {
        let gt: Vec<Pose> = (0..10)
            .map(|i| {
                let a = f64::from(i) * 0.4;
                Pose {
                    rotation: DMat3::from_rotation_z(a),
                    translation: DVec3::new(a.cos(), a.sin(), 0.1 * a),
                }
            })
            .collect();
        let offset = Pose {
            rotation: DMat3::from_rotation_x(0.5),
            translation: DVec3::new(1.0, -2.0, 0.5),
        };
        let est: Vec<Pose> = gt
            .iter()
            .map(|p| super::super::published::compose(&offset, p))
            .collect();
        let result = ate(&gt, &est, Alignment::Se3).unwrap();
        assert!(result.stats.max < 1e-12, "{:?}", result.stats);
        let none = ate(&gt, &est, Alignment::None).unwrap();
        assert!(none.stats.min > 0.1);
        let frames: Vec<usize> = (0..10).collect();
        let r = rpe(&frames, &gt, &est, &Similarity::IDENTITY, 2);
        assert_eq!(r.translation.count, 8);
        assert!(r.translation.max < 1e-12 && r.rotation_deg.max < 1e-9);
    }
}
