//! A simulated SLAM estimate of a ground-truth camera path, for tests and demos (docs/slam.md
//! section 7): odometry drift that compounds along the path, white noise on every output pose, a
//! scale error, and lost-tracking gaps. Deterministic for a seed (ChaCha8).

use std::ops::Range;

use glam::{DMat3, DQuat, DVec3};
use rand::Rng as _;
use rand::SeedableRng as _;
use rand_chacha::ChaCha8Rng;
use schema::Pose;

/// Default `--drift`: position drift, metres per metre travelled (1 sigma per axis).
pub const DEFAULT_DRIFT: f64 = 0.01;
/// Default `--rot-drift`: rotation drift, degrees per metre travelled (1 sigma per axis).
pub const DEFAULT_ROT_DRIFT_DEG: f64 = 0.5;
/// Default `--noise`: white position noise per pose, metres (1 sigma per axis).
pub const DEFAULT_NOISE: f64 = 0.002;
/// Default `--rot-noise`: white rotation noise per pose, degrees (1 sigma per axis).
pub const DEFAULT_ROT_NOISE_DEG: f64 = 0.1;
/// Default `--scale`: the estimate's scale relative to the truth (ORB-SLAM3 RGB-D is metric).
pub const DEFAULT_SCALE: f64 = 1.0;

/// The parameters of a simulated estimate.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulateOptions {
    /// Seed of the random generator.
    pub seed: u64,
    /// Position drift, metres per metre travelled.
    pub drift: f64,
    /// Rotation drift, degrees per metre travelled.
    pub rot_drift_deg: f64,
    /// White position noise, metres.
    pub noise: f64,
    /// White rotation noise, degrees.
    pub rot_noise_deg: f64,
    /// Scale factor of the estimated positions.
    pub scale: f64,
    /// Frame ranges where tracking is lost (no pose is written).
    pub lost: Vec<Range<usize>>,
}

/// Standard normal samples by Box-Muller.
fn gaussian3(rng: &mut ChaCha8Rng) -> DVec3 {
    let mut normal = || {
        let u1 = 1.0 - rng.random::<f64>(); // (0, 1]
        let u2 = rng.random::<f64>();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    };
    DVec3::new(normal(), normal(), normal())
}

fn small_rotation(rotation_vector: DVec3) -> DMat3 {
    DMat3::from_quat(DQuat::from_scaled_axis(rotation_vector))
}

/// `a^-1 b` of rigid poses.
fn relative(a: &Pose, b: &Pose) -> Pose {
    let rt = a.rotation.transpose();
    Pose {
        rotation: rt * b.rotation,
        translation: rt * (b.translation - a.translation),
    }
}

fn then(a: &Pose, b: &Pose) -> Pose {
    Pose {
        rotation: a.rotation * b.rotation,
        translation: a.transform_point(b.translation),
    }
}

/// The simulated estimate of every frame of `ground_truth` (camera-to-world poses), in the frame
/// of the first tracked camera as ORB-SLAM3 writes it; `None` for a lost frame. Between frames `i
/// - 1` and `i` the true relative motion is perturbed by a rotation of `N(0, rot_drift * step)`
/// per axis and a translation of `N(0, drift * step)` per axis (`step`: the distance travelled),
/// and the perturbed motions are chained; each output pose then gets white noise, and its
/// position is multiplied by `scale`. The random draws do not depend on the lost ranges.
#[must_use]
pub fn simulate(ground_truth: &[Pose], options: &SimulateOptions) -> Vec<Option<Pose>> {
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    let tracked = |i: usize| !options.lost.iter().any(|r| r.contains(&i));
    let Some(anchor) = (0..ground_truth.len()).find(|&i| tracked(i)) else {
        return vec![None; ground_truth.len()];
    };
    let mut out = Vec::with_capacity(ground_truth.len());
    let mut chained = Pose::IDENTITY;
    for (i, truth) in ground_truth.iter().enumerate() {
        let drift_r = gaussian3(&mut rng);
        let drift_t = gaussian3(&mut rng);
        let noise_r = gaussian3(&mut rng);
        let noise_t = gaussian3(&mut rng);
        if i > anchor {
            let previous = &ground_truth[i - 1];
            let motion = relative(previous, truth);
            let step = motion.translation.length();
            let error = Pose {
                rotation: small_rotation(drift_r * (options.rot_drift_deg.to_radians() * step)),
                translation: drift_t * (options.drift * step),
            };
            chained = then(&chained, &then(&motion, &error));
        }
        if i < anchor || !tracked(i) {
            out.push(None);
            continue;
        }
        let noise = Pose {
            rotation: small_rotation(noise_r * options.rot_noise_deg.to_radians()),
            translation: noise_t * options.noise,
        };
        let mut pose = then(&chained, &noise);
        pose.translation *= options.scale;
        out.push(Some(pose));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn path(n: usize) -> Vec<Pose> {
        (0..n)
            .map(|i| {
                let a = i as f64 * 0.05;
                Pose {
                    rotation: DMat3::from_rotation_z(a),
                    translation: DVec3::new(2.0 * a.cos(), 2.0 * a.sin(), 1.5),
                }
            })
            .collect()
    }

    #[test]
    fn noiseless_simulation_is_the_truth_in_the_first_camera_frame() {
        let gt = path(20);
        let options = SimulateOptions {
            seed: 1,
            drift: 0.0,
            rot_drift_deg: 0.0,
            noise: 0.0,
            rot_noise_deg: 0.0,
            scale: 1.0,
            lost: vec![0..2, 10..12],
        };
        let est = simulate(&gt, &options);
        assert!(est[0].is_none() && est[1].is_none() && est[10].is_none() && est[11].is_none());
        let first = est[2].unwrap();
        assert!(first.translation.length() < 1e-12);
        for i in [5, 15, 19] {
            let expected = relative(&gt[2], &gt[i]);
            let got = est[i].unwrap();
            assert!(got.translation.abs_diff_eq(expected.translation, 1e-12));
            assert!(got.rotation.abs_diff_eq(expected.rotation, 1e-12));
        }
    }

    #[test]
    fn seeded_and_drifting() {
        let gt = path(50);
        let options = SimulateOptions {
            seed: 7,
            drift: DEFAULT_DRIFT,
            rot_drift_deg: DEFAULT_ROT_DRIFT_DEG,
            noise: DEFAULT_NOISE,
            rot_noise_deg: DEFAULT_ROT_NOISE_DEG,
            scale: 1.0,
            lost: vec![],
        };
        let a = simulate(&gt, &options);
        assert_eq!(a, simulate(&gt, &options));
        let b = simulate(&gt, &SimulateOptions { seed: 8, ..options });
        assert_ne!(a, b);
        let expected = relative(&gt[0], &gt[49]);
        let error = (a[49].unwrap().translation - expected.translation).length();
        assert!(error > 1e-4 && error < 0.5, "{error}");
    }
}
