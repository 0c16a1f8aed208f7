//! What can be wrong with a trajectory's keyframes and options.

/// Errors of trajectory construction.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum TrajectoryError {
    /// Fewer than two keyframes.
    #[error("a trajectory needs at least 2 keyframes, found {count}")]
    TooFewKeyframes {
        /// How many there are.
        count: usize,
    },
    /// Knots and values differ in number.
    #[error("{knots} knot times but {values} values")]
    LengthMismatch {
        /// Number of knots.
        knots: usize,
        /// Number of values.
        values: usize,
    },
    /// Knot times not strictly increasing (or not finite).
    #[error("knot time {index} is not finite or not greater than the previous one")]
    KnotsNotIncreasing {
        /// Index of the offending knot.
        index: usize,
    },
    /// A keyframe has a non-finite number.
    #[error("keyframe {index}: translation and rotation must be finite numbers")]
    NonFinite {
        /// Index of the keyframe.
        index: usize,
    },
    /// A keyframe's rotation quaternion is zero.
    #[error("keyframe {index}: rotation quaternion has zero norm, expected a unit [w, x, y, z]")]
    BadRotation {
        /// Index of the keyframe.
        index: usize,
    },
    /// All keyframes are the same pose, so there is nothing to share frames between.
    #[error("all keyframes are the same pose: the path has zero length")]
    ZeroLengthPath,
    /// The path length overflows `f64` (keyframe coordinates of about 1e308).
    #[error("the path length is not finite: keyframe coordinates are too large")]
    PathLengthNotFinite,
    /// The options give no frames, or more than 10^12.
    #[error("fps {fps} x seconds {seconds} must give between 1 and 10^12 frames")]
    NoFrames {
        /// Frames per second.
        fps: f64,
        /// Seconds.
        seconds: f64,
    },
}
