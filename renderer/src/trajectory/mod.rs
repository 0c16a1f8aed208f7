//! Camera trajectories of the published ReplicaSSG sequences (`extract_path.py`): the keyframes
//! of `trajectories.json` become one camera pose per frame.
//!
//! 1. [`frame_budget`]: frames per keyframe segment, proportional to the segment's translation
//!    plus half its turn angle, for `fps * seconds` frames in all.
//! 2. Positions: a not-a-knot [`CubicSpline`] through the keyframe positions at the knot times.
//! 3. Rotations: a [`RotationSpline`] (scipy's `RotationSpline`).
//! 4. Jitter: [`pnoise1`] Perlin noise, 0.01 m on the habitat position axes and 0.003 rad as a
//!    world-frame rotation vector (left-multiplied), frequency 0.025 per frame.
//! 5. The habitat-to-Replica/OpenCV chain gives `pose.txt`: [`pose_from_habitat`] in float64,
//!    [`published_pose`] bit for bit as the published float32 chain; [`pose_from_keyframe`] and
//!    [`keyframe_from_pose`] are the one habitat/Replica conversion of keyframes (the annotator
//!    records keyframes with it; `synth` places them with [`habitat_from_replica`]).

mod budget;
mod chain;
mod cubic_spline;
mod error;
mod perlin;
mod rotation_spline;

use glam::{DQuat, DVec3};
use schema::Pose;

pub use budget::{frame_budget, knot_times, segment_length};
pub use chain::{
    GL_FROM_CV_CAMERA, HABITAT_FROM_REPLICA, HabitatPose, habitat_from_pose, habitat_from_replica,
    keyframe_from_pose, pose_from_habitat, pose_from_keyframe, published_pose,
    replica_from_habitat, rotation_matrix,
};
pub use cubic_spline::CubicSpline;
pub use error::TrajectoryError;
pub use perlin::{PNOISE1_DEFAULT_REPEAT, pnoise1, pnoise1_f32};
pub use rotation_spline::{RotationSpline, quat_from_rotvec, rotvec_from_quat};

/// Perlin frequency of the jitter, per frame.
pub const NOISE_FREQUENCY: f64 = 0.025;
/// Position jitter amplitude, metres.
pub const NOISE_AMPLITUDE_POSITION_METERS: f64 = 0.01;
/// Rotation jitter amplitude, radians.
pub const NOISE_AMPLITUDE_ROTATION_RADIANS: f64 = 0.003;

/// One keyframe of `trajectories.json` (the colour camera's pose in habitat's world, y up):
/// schema's type, the one keyframe type of the workspace.
pub use schema::Keyframe;

/// How a sequence is timed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrajectoryOptions {
    /// Frames per second used for the budget (published: 60).
    pub fps: f64,
    /// Sequence length in seconds (published: 60, 150 for apartment_0).
    pub seconds: f64,
    /// Add the Perlin jitter (published: yes).
    pub jitter: bool,
}

impl TrajectoryOptions {
    /// The published settings of a scene: 60 fps, 60 s (150 s for `apartment_0`), jitter on.
    #[must_use]
    pub fn published(scene: &str) -> Self {
        Self {
            fps: 60.0,
            seconds: published_seconds(scene),
            jitter: true,
        }
    }

    /// The requested frame count `fps * seconds`, rounded to the nearest integer.
    ///
    /// # Errors
    /// [`TrajectoryError::NoFrames`] when it is not a positive finite number.
    pub fn total_frames(&self) -> Result<usize, TrajectoryError> {
        let frames = (self.fps * self.seconds).round();
        if !frames.is_finite() || !(1.0..=1e12).contains(&frames) {
            return Err(TrajectoryError::NoFrames {
                fps: self.fps,
                seconds: self.seconds,
            });
        }
        Ok(frames as usize)
    }
}

/// The published sequence length of a scene in seconds: 150 for `apartment_0`, else 60.
#[must_use]
pub fn published_seconds(scene: &str) -> f64 {
    if scene == "apartment_0" { 150.0 } else { 60.0 }
}

/// The interpolated camera path through a list of keyframes, with knot times in frames.
#[derive(Clone, Debug)]
pub struct Trajectory {
    frames_per_keyframe: Vec<usize>,
    knot_times: Vec<usize>,
    positions: CubicSpline,
    rotations: RotationSpline,
    jitter: bool,
}

impl Trajectory {
    /// Budgets the frames and builds the splines.
    ///
    /// # Errors
    /// Every [`TrajectoryError`] but `LengthMismatch`.
    pub fn new(
        keyframes: &[Keyframe],
        options: &TrajectoryOptions,
    ) -> Result<Self, TrajectoryError> {
        let total = options.total_frames()?;
        let frames_per_keyframe = frame_budget(keyframes, total)?;
        Self::with_budget(keyframes, frames_per_keyframe, options.jitter)
    }

    /// Builds the splines with a given budget (one entry per segment, each at least 1).
    ///
    /// # Errors
    /// [`TrajectoryError`] for too few keyframes, a budget of the wrong length or with a zero,
    /// and bad rotations.
    pub fn with_budget(
        keyframes: &[Keyframe],
        frames_per_keyframe: Vec<usize>,
        jitter: bool,
    ) -> Result<Self, TrajectoryError> {
        if keyframes.len() < 2 {
            return Err(TrajectoryError::TooFewKeyframes {
                count: keyframes.len(),
            });
        }
        if frames_per_keyframe.len() + 1 != keyframes.len() {
            return Err(TrajectoryError::LengthMismatch {
                knots: frames_per_keyframe.len() + 1,
                values: keyframes.len(),
            });
        }
        if let Some(index) = frames_per_keyframe.iter().position(|&n| n == 0) {
            return Err(TrajectoryError::KnotsNotIncreasing { index: index + 1 });
        }
        let knot_times = knot_times(&frames_per_keyframe);
        let times: Vec<f64> = knot_times.iter().map(|&t| t as f64).collect();
        let positions: Vec<DVec3> = keyframes.iter().map(|k| k.translation).collect();
        let rotations: Vec<DQuat> = keyframes.iter().map(|k| k.rotation).collect();
        Ok(Self {
            positions: CubicSpline::new(&times, &positions)?,
            rotations: RotationSpline::new(&times, &rotations)?,
            frames_per_keyframe,
            knot_times,
            jitter,
        })
    }

    /// Frames per keyframe segment.
    #[must_use]
    pub fn frames_per_keyframe(&self) -> &[usize] {
        &self.frames_per_keyframe
    }

    /// Knot times in frames (`0`, then the running sums of the budget).
    #[must_use]
    pub fn knot_times(&self) -> &[usize] {
        &self.knot_times
    }

    /// Number of rendered frames: the last knot time (the last keyframe is not rendered).
    #[must_use]
    pub fn num_frames(&self) -> usize {
        self.knot_times.last().copied().unwrap_or(0)
    }

    /// The smooth habitat pose at time `t` (frames, may be fractional), without jitter.
    #[must_use]
    pub fn smooth_at(&self, t: f64) -> HabitatPose {
        HabitatPose {
            position: self.positions.evaluate(t),
            rotation: self.rotations.evaluate(t),
        }
    }

    /// The habitat pose at time `t` (frames), with the jitter when enabled.
    #[must_use]
    pub fn habitat_at(&self, t: f64) -> HabitatPose {
        let smooth = self.smooth_at(t);
        if !self.jitter {
            return smooth;
        }
        let x = t * NOISE_FREQUENCY;
        let position = smooth.position
            + DVec3::new(
                pnoise1(x) * NOISE_AMPLITUDE_POSITION_METERS,
                pnoise1(x + 1.0) * NOISE_AMPLITUDE_POSITION_METERS,
                pnoise1(x + 2.0) * NOISE_AMPLITUDE_POSITION_METERS,
            );
        let noise = quat_from_rotvec(
            DVec3::new(pnoise1(x + 3.0), pnoise1(x + 4.0), pnoise1(x + 5.0))
                * NOISE_AMPLITUDE_ROTATION_RADIANS,
        );
        HabitatPose {
            position,
            rotation: noise * smooth.rotation,
        }
    }

    /// The `pose.txt` pose of frame `frame`, computed by the published float32 chain bit for bit
    /// ([`published_pose`]), exactly as [`sequence_poses`] gives it. Computes that frame alone:
    /// a slice of a long sequence costs only its own frames.
    #[must_use]
    pub fn published_pose_of_frame(&self, frame: usize) -> Pose {
        published_pose(&self.habitat_at(frame as f64)).unwrap_or(Pose::IDENTITY)
    }

    /// The `pose.txt` pose at time `t` (frames), float64.
    #[must_use]
    pub fn pose_at(&self, t: f64) -> Pose {
        // The spline's rotations are unit quaternions (normalised knots times exp of a rotation
        // vector), so the conversion cannot fail.
        pose_from_habitat(&self.habitat_at(t)).unwrap_or(Pose::IDENTITY)
    }
}

/// Every frame of a sequence.
#[derive(Clone, Debug)]
pub struct SequencePoses {
    /// Number of frames (`m_frames.size`).
    pub num_frames: usize,
    /// Frames per keyframe segment.
    pub frames_per_keyframe: Vec<usize>,
    /// Knot times in frames.
    pub frame_times: Vec<usize>,
    /// The habitat agent state of every frame (spline plus jitter), y-up habitat world.
    pub habitat: Vec<HabitatPose>,
    /// The `pose.txt` of every frame: camera-to-world, Replica world, OpenCV camera, computed by
    /// the published float32 chain bit for bit ([`published_pose`]; print each value with the
    /// shortest `f64` representation to get the published text).
    pub poses: Vec<Pose>,
}

/// Every frame's pose of a sequence through `keyframes`, as `extract_path.py` computes them.
///
/// # Errors
/// [`TrajectoryError`] for bad keyframes or options.
pub fn sequence_poses(
    keyframes: &[Keyframe],
    options: &TrajectoryOptions,
) -> Result<SequencePoses, TrajectoryError> {
    let trajectory = Trajectory::new(keyframes, options)?;
    let num_frames = trajectory.num_frames();
    let habitat: Vec<HabitatPose> = (0..num_frames)
        .map(|f| trajectory.habitat_at(f as f64))
        .collect();
    let poses = habitat
        .iter()
        .map(|h| published_pose(h).unwrap_or(Pose::IDENTITY))
        .collect();
    Ok(SequencePoses {
        num_frames,
        frames_per_keyframe: trajectory.frames_per_keyframe.clone(),
        frame_times: trajectory.knot_times.clone(),
        habitat,
        poses,
    })
}

/// `samples` smooth poses (no jitter) evenly spread over the whole path, first keyframe to last
/// included, for previewing a path (e.g. in the annotator). The frame budget uses `options`.
///
/// # Errors
/// [`TrajectoryError`] for bad keyframes or options.
pub fn interpolate(
    keyframes: &[Keyframe],
    options: &TrajectoryOptions,
    samples: usize,
) -> Result<Vec<Pose>, TrajectoryError> {
    let trajectory = Trajectory::new(keyframes, options)?;
    let end = trajectory.num_frames() as f64;
    Ok((0..samples)
        .map(|i| {
            let t = if samples > 1 {
                end * i as f64 / (samples - 1) as f64
            } else {
                0.0
            };
            pose_from_habitat(&trajectory.smooth_at(t)).unwrap_or(Pose::IDENTITY)
        })
        .collect())
}
