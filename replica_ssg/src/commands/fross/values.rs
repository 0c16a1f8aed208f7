//! The values of `replica-ssg fross`'s options (`--jacobian`, `--weights`, ...): each a clap
//! value enum with explicit names, converted into the `fross` crate's own setting.

use fross::keyframe::KeyframeMode;
use fross::kim::similarity::ClassTopMode;
use fross::predicted::PredictedFilter;
use fross::{JacobianMode, LoneSlotZero, SampleCountMode, WeightMode};

/// `--jacobian`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum JacobianArg {
    /// The published implementation's `-x fx / z^2` with normalised `x`.
    #[value(name = "published")]
    Published,
    /// The exact derivative `-x fx / z`.
    #[value(name = "exact")]
    Exact,
}

impl From<JacobianArg> for JacobianMode {
    fn from(arg: JacobianArg) -> Self {
        match arg {
            JacobianArg::Published => Self::Published,
            JacobianArg::Exact => Self::Exact,
        }
    }
}

/// `--weights`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum WeightsArg {
    /// Number of sample points (the published code).
    #[value(name = "points")]
    Points,
    /// Number of detections (the paper).
    #[value(name = "detections")]
    Detections,
}

impl From<WeightsArg> for WeightMode {
    fn from(arg: WeightsArg) -> Self {
        match arg {
            WeightsArg::Points => Self::Points,
            WeightsArg::Detections => Self::Detections,
        }
    }
}

/// `--sample-count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum SampleCountArg {
    /// The points each object actually produced.
    #[value(name = "real")]
    Real,
    /// The published code's predicted counts (reproduces its known bug; matches its outputs).
    #[value(name = "published")]
    Published,
}

impl From<SampleCountArg> for SampleCountMode {
    fn from(arg: SampleCountArg) -> Self {
        match arg {
            SampleCountArg::Real => Self::Real,
            SampleCountArg::Published => Self::Published,
        }
    }
}

/// `--lone-slot-zero`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum LoneSlotZeroArg {
    /// A node whose only candidate is in slot 0 does not merge (the published code's quirk).
    #[value(name = "published")]
    Published,
    /// That candidate is compared like any other.
    #[value(name = "fixed")]
    Fixed,
}

impl From<LoneSlotZeroArg> for LoneSlotZero {
    fn from(arg: LoneSlotZeroArg) -> Self {
        match arg {
            LoneSlotZeroArg::Published => Self::Published,
            LoneSlotZeroArg::Fixed => Self::Fixed,
        }
    }
}

/// `--kf-strategy`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum KfStrategyArg {
    /// Every frame.
    #[value(name = "none")]
    None,
    /// Frames 0, N, 2N, ... (`--kf-interval`).
    #[value(name = "periodic")]
    Periodic,
    /// A camera move above `--kf-translation` or turn above `--kf-rotation`.
    #[value(name = "spatial")]
    Spatial,
    /// As spatial, or a class-histogram IoU below `--kf-iou-threshold`.
    #[value(name = "dynamic")]
    Dynamic,
}

/// `--kf-mode`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum KfModeArg {
    /// The published selectors' quirks (NaN angles, first histogram not recorded, empty IoU 0).
    #[value(name = "published")]
    Published,
    /// Clamped angle, first histogram recorded, two empty histograms have IoU 1.
    #[value(name = "fixed")]
    Fixed,
}

/// `--merger`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum MergerArg {
    /// FROSS: 3D Gaussians merged by Hellinger distance.
    #[value(name = "gaussian")]
    Gaussian,
    /// Kim et al. 2019: point windows merged by class, position and colour similarity.
    #[value(name = "kim")]
    Kim,
}

/// `--predicted-filter`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum PredictedFilterArg {
    /// The published `sg_prediction.py`: score > threshold, top-k pairs, arg-max predicate.
    #[value(name = "published")]
    Published,
    /// This project's earlier rule: score >= threshold, top-k positive triplets.
    #[value(name = "triplets")]
    Triplets,
}

/// `--kim-classes`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum KimClassesArg {
    /// The three largest class scores, zeros included (the published `argsort`).
    #[value(name = "published")]
    Published,
    /// Only classes with a positive score.
    #[value(name = "positive")]
    Positive,
}

/// `--split`.
impl From<KfModeArg> for KeyframeMode {
    fn from(arg: KfModeArg) -> Self {
        match arg {
            KfModeArg::Published => Self::Published,
            KfModeArg::Fixed => Self::Fixed,
        }
    }
}

impl From<PredictedFilterArg> for PredictedFilter {
    fn from(arg: PredictedFilterArg) -> Self {
        match arg {
            PredictedFilterArg::Published => Self::Published,
            PredictedFilterArg::Triplets => Self::Triplets,
        }
    }
}

impl From<KimClassesArg> for ClassTopMode {
    fn from(arg: KimClassesArg) -> Self {
        match arg {
            KimClassesArg::Published => Self::Published,
            KimClassesArg::Positive => Self::Positive,
        }
    }
}
