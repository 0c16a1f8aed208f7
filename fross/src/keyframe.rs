//! Keyframe selection: which frames of a sequence FROSS merges (docs/fross-variants.md section 1).
//!
//! The decision is made per frame from the camera pose and the classes of the frame's detected
//! objects, before the relationships are extracted (as the published `main.py` does). Four
//! strategies: every frame, every N-th frame, a pose change, or a pose change or a change of the
//! detected classes. The published selectors have three quirks, reproduced by
//! [`KeyframeMode::Published`] (the default) and corrected by [`KeyframeMode::Fixed`]:
//!
//! 1. the rotation angle `arccos((trace(R_lastᵀ R) - 1) / 2)` is NaN when rounding puts the
//!    argument outside `[-1, 1]`, and a NaN angle never exceeds the threshold (fixed: the
//!    argument is clamped);
//! 2. the dynamic selector does not record the class histogram of the first frame, so the second
//!    frame compares with an empty histogram (IoU 0) and is always a keyframe (fixed: the first
//!    keyframe's histogram is recorded);
//! 3. the IoU of two empty histograms is 0, so consecutive frames without detections are all
//!    keyframes (fixed: two empty histograms have IoU 1).

use glam::{DMat3, DVec3};
use schema::Pose;

/// Published default of `--kf-interval` (`main.py`: `--kf_interval`, default 1).
pub const DEFAULT_KF_INTERVAL: usize = 1;
/// Published default of `--kf-translation` in metres (`main.py`: `--kf_translation`, 0.01).
pub const DEFAULT_KF_TRANSLATION: f64 = 0.01;
/// Published default of `--kf-rotation` in radians (`main.py`: `--kf_rotation`, 0.017).
pub const DEFAULT_KF_ROTATION: f64 = 0.017;
/// Published default of `--kf-iou-threshold` (`main.py`: `--kf_iou_thresh`, 0.2).
pub const DEFAULT_KF_IOU_THRESHOLD: f64 = 0.2;

/// Which frames are keyframes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum KeyframeStrategy {
    /// Every frame (the published `none`, a periodic selector of interval 1).
    None,
    /// Frames 0, N, 2N, ... of the sequence (counted over every frame given to the selector).
    Periodic {
        /// N, at least 1.
        interval: usize,
    },
    /// The first frame, then every frame whose camera moved more than `translation` metres or
    /// turned more than `rotation` radians since the last keyframe (both strict).
    Spatial {
        /// Metres.
        translation: f64,
        /// Radians.
        rotation: f64,
    },
    /// As [`Self::Spatial`], or when the IoU of the per-class detection counts of this frame and
    /// the last keyframe is below `iou_threshold` (strict).
    Dynamic {
        /// Metres.
        translation: f64,
        /// Radians.
        rotation: f64,
        /// IoU threshold.
        iou_threshold: f64,
    },
}

impl KeyframeStrategy {
    /// The strategy's name as on the command line (`none`, `periodic`, `spatial`, `dynamic`).
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Periodic { .. } => "periodic",
            Self::Spatial { .. } => "spatial",
            Self::Dynamic { .. } => "dynamic",
        }
    }
}

/// Published quirks or corrected behaviour (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum KeyframeMode {
    /// The published selectors, quirks included (the default).
    #[default]
    Published,
    /// Clamped rotation argument, first histogram recorded, empty-vs-empty IoU of 1.
    Fixed,
}

/// The rotation angle between two camera-to-world rotations, in radians:
/// `arccos((trace(aᵀ b) - 1) / 2)`. `Published` leaves the argument unclamped (NaN outside
/// `[-1, 1]`, as numpy's `arccos` gives), `Fixed` clamps it.
#[must_use]
pub fn rotation_angle(a: &DMat3, b: &DMat3, mode: KeyframeMode) -> f64 {
    // trace(aᵀ b) = sum over columns of a and b of their dot products.
    let trace = a.x_axis.dot(b.x_axis) + a.y_axis.dot(b.y_axis) + a.z_axis.dot(b.z_axis);
    let argument = (trace - 1.0) / 2.0;
    match mode {
        KeyframeMode::Published => argument.acos(),
        KeyframeMode::Fixed => argument.clamp(-1.0, 1.0).acos(),
    }
}

/// The IoU of two class histograms: `sum(min) / sum(max)`; `empty` when both are empty.
#[must_use]
pub fn histogram_iou(a: &[u32], b: &[u32], empty: f64) -> f64 {
    let len = a.len().max(b.len());
    let (mut intersection, mut union) = (0u64, 0u64);
    for i in 0..len {
        let (x, y) = (
            a.get(i).copied().unwrap_or(0),
            b.get(i).copied().unwrap_or(0),
        );
        intersection += u64::from(x.min(y));
        union += u64::from(x.max(y));
    }
    if union == 0 {
        empty
    } else {
        intersection as f64 / union as f64
    }
}

/// The online keyframe decision of one sequence.
#[derive(Clone, Debug)]
pub struct KeyframeSelector {
    strategy: KeyframeStrategy,
    mode: KeyframeMode,
    /// Periodic: frames seen so far.
    seen: u64,
    last_pose: Option<(DMat3, DVec3)>,
    last_histogram: Vec<u32>,
    histogram: Vec<u32>,
    keyframes: u64,
}

impl KeyframeSelector {
    /// A selector for one sequence. A periodic interval of 0 is taken as 1.
    #[must_use]
    pub fn new(strategy: KeyframeStrategy, mode: KeyframeMode) -> Self {
        Self {
            strategy,
            mode,
            seen: 0,
            last_pose: None,
            last_histogram: Vec::new(),
            histogram: Vec::new(),
            keyframes: 0,
        }
    }

    /// Keyframes selected so far.
    #[must_use]
    pub fn keyframes(&self) -> u64 {
        self.keyframes
    }

    /// Frames seen so far.
    #[must_use]
    pub fn frames(&self) -> u64 {
        self.seen
    }

    /// Decides whether the next frame (camera `pose`, detected object `classes`) is a keyframe.
    pub fn is_keyframe(&mut self, pose: &Pose, classes: &[u32]) -> bool {
        let index = self.seen;
        self.seen += 1;
        let keep = match self.strategy {
            KeyframeStrategy::None => true,
            KeyframeStrategy::Periodic { interval } => index.is_multiple_of(interval.max(1) as u64),
            KeyframeStrategy::Spatial {
                translation,
                rotation,
            } => self.spatial(pose, translation, rotation, None),
            KeyframeStrategy::Dynamic {
                translation,
                rotation,
                iou_threshold,
            } => self.spatial(pose, translation, rotation, Some((classes, iou_threshold))),
        };
        if keep {
            self.keyframes += 1;
        }
        keep
    }

    fn spatial(
        &mut self,
        pose: &Pose,
        translation: f64,
        rotation: f64,
        classes: Option<(&[u32], f64)>,
    ) -> bool {
        let Some((last_rotation, last_translation)) = self.last_pose else {
            self.last_pose = Some((pose.rotation, pose.translation));
            if self.mode == KeyframeMode::Fixed
                && let Some((classes, _)) = classes
            {
                fill_histogram(&mut self.last_histogram, classes);
            }
            return true;
        };
        let moved = (last_translation - pose.translation).length();
        let turned = rotation_angle(&last_rotation, &pose.rotation, self.mode);
        // A NaN angle is never above the threshold (numpy: `nan > x` is false).
        let mut keep = moved > translation || turned > rotation;
        if let Some((classes, iou_threshold)) = classes {
            fill_histogram(&mut self.histogram, classes);
            let empty = match self.mode {
                KeyframeMode::Published => 0.0,
                KeyframeMode::Fixed => 1.0,
            };
            let iou = histogram_iou(&self.last_histogram, &self.histogram, empty);
            keep = keep || iou < iou_threshold;
            if keep {
                std::mem::swap(&mut self.last_histogram, &mut self.histogram);
            }
        }
        if keep {
            self.last_pose = Some((pose.rotation, pose.translation));
        }
        keep
    }
}

/// Per-class counts of `classes` into `histogram` (resized to the largest class + 1).
fn fill_histogram(histogram: &mut Vec<u32>, classes: &[u32]) {
    histogram.clear();
    for &c in classes {
        let c = c as usize;
        if c >= histogram.len() {
            histogram.resize(c + 1, 0);
        }
        histogram[c] += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(angle_z: f64, x: f64) -> Pose {
        Pose {
            rotation: DMat3::from_rotation_z(angle_z),
            translation: DVec3::new(x, 0.0, 0.0),
        }
    }

    #[test]
    fn periodic_keeps_every_nth_frame_from_zero() {
        let mut s = KeyframeSelector::new(
            KeyframeStrategy::Periodic { interval: 3 },
            KeyframeMode::Published,
        );
        let kept: Vec<bool> = (0..7)
            .map(|_| s.is_keyframe(&Pose::IDENTITY, &[]))
            .collect();
        assert_eq!(kept, [true, false, false, true, false, false, true]);
        assert_eq!(s.keyframes(), 3);
    }

    #[test]
    fn spatial_thresholds_are_strict_and_relative_to_the_last_keyframe() {
        let strategy = KeyframeStrategy::Spatial {
            translation: 0.25,
            rotation: 0.1,
        };
        let mut s = KeyframeSelector::new(strategy, KeyframeMode::Published);
        assert!(s.is_keyframe(&pose(0.0, 0.0), &[]));
        // 0.25 m exactly is not above 0.25 (binary fractions: exact).
        assert!(!s.is_keyframe(&pose(0.0, 0.25), &[]));
        // Measured from the last keyframe (x = 0), not from the previous frame.
        assert!(s.is_keyframe(&pose(0.0, 0.5), &[]));
        assert!(!s.is_keyframe(&pose(0.05, 0.5), &[]));
        assert!(s.is_keyframe(&pose(0.15, 0.5), &[]));
    }

    #[test]
    fn a_rotation_argument_above_one_is_nan_when_published() {
        // A rotation whose trace rounds above 3: (trace - 1) / 2 > 1, arccos is NaN.
        let mut r = DMat3::IDENTITY;
        r.x_axis.x = 1.0 + 1e-12;
        assert!(rotation_angle(&DMat3::IDENTITY, &r, KeyframeMode::Published).is_nan());
        assert_eq!(
            rotation_angle(&DMat3::IDENTITY, &r, KeyframeMode::Fixed),
            0.0
        );
        // A half turn with rounding below -1: published NaN never exceeds the threshold.
        let mut half = DMat3::from_diagonal(DVec3::new(-1.0, -1.0, 1.0));
        half.z_axis.z = 1.0 - 1e-12;
        let strategy = KeyframeStrategy::Spatial {
            translation: 1.0,
            rotation: 0.1,
        };
        for (mode, expected) in [
            (KeyframeMode::Published, false),
            (KeyframeMode::Fixed, true),
        ] {
            let mut s = KeyframeSelector::new(strategy, mode);
            assert!(s.is_keyframe(&Pose::IDENTITY, &[]));
            let p = Pose {
                rotation: half,
                translation: DVec3::ZERO,
            };
            assert_eq!(s.is_keyframe(&p, &[]), expected, "{mode:?}");
        }
    }

    #[test]
    fn dynamic_iou_quirks() {
        let strategy = KeyframeStrategy::Dynamic {
            translation: 10.0,
            rotation: 10.0,
            iou_threshold: 0.5,
        };
        // Published: the first frame's classes are not recorded, so frame 1 (same classes)
        // compares with an empty histogram: IoU 0 < 0.5, a keyframe.
        let mut s = KeyframeSelector::new(strategy, KeyframeMode::Published);
        assert!(s.is_keyframe(&Pose::IDENTITY, &[1, 2]));
        assert!(s.is_keyframe(&Pose::IDENTITY, &[1, 2]));
        // Now {1, 2} is recorded: {1, 2, 2} has IoU 2 / 3 >= 0.5.
        assert!(!s.is_keyframe(&Pose::IDENTITY, &[2, 1, 2]));
        // {3}: IoU 0.
        assert!(s.is_keyframe(&Pose::IDENTITY, &[3]));
        // {3, 4}: 1 / 2 is not below 0.5.
        assert!(!s.is_keyframe(&Pose::IDENTITY, &[3, 4]));
        // Fixed: the first frame is recorded.
        let mut s = KeyframeSelector::new(strategy, KeyframeMode::Fixed);
        assert!(s.is_keyframe(&Pose::IDENTITY, &[1, 2]));
        assert!(!s.is_keyframe(&Pose::IDENTITY, &[1, 2]));
        // Two empty histograms: IoU 0 (published) or 1 (fixed).
        assert_eq!(histogram_iou(&[], &[0, 0], 0.0), 0.0);
        assert_eq!(histogram_iou(&[], &[], 1.0), 1.0);
        assert_eq!(histogram_iou(&[2, 1], &[1, 1, 1], 0.0), 2.0 / 4.0);
        for (mode, expected) in [
            (KeyframeMode::Published, true),
            (KeyframeMode::Fixed, false),
        ] {
            let mut s = KeyframeSelector::new(strategy, mode);
            assert!(s.is_keyframe(&Pose::IDENTITY, &[]));
            assert!(s.is_keyframe(&Pose::IDENTITY, &[]) || mode == KeyframeMode::Fixed);
            assert_eq!(s.is_keyframe(&Pose::IDENTITY, &[]), expected, "{mode:?}");
        }
    }
}
