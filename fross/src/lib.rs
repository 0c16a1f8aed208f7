//! FROSS: online 3D semantic scene graphs from 2D scene graphs, and their evaluation.
//!
//! The crate is pure (in-memory inputs, no file IO, no GPU) and follows
//! `docs/fross-spec.md` exactly, including the published implementation's order of operations
//! and tie rules:
//!
//! - [`lift`]: a frame's 2D scene graph (integer boxes, relationships), its depth image, pose and
//!   intrinsics become 3D Gaussians with sample points (paper eqs. 1-7);
//! - [`hellinger`]: the Hellinger distance between two Gaussians (eqs. 8-9);
//! - [`gaussian`]: the Gaussian type and the weighted merge (eqs. 10-11);
//! - [`graph`]: the online global graph: [`graph::SceneGraph::update`] per frame, readable after
//!   any frame; memory grows with nodes plus edges, candidates are indexed by class and by a
//!   provable spatial bound on the Hellinger distance (`docs/fross-performance.md`);
//! - [`keyframe`]: which frames are merged (docs/fross-variants.md section 1);
//! - [`predicted`]: predicted 2D scene graphs filtered as the published `sg_prediction.py`
//!   (docs/fross-variants.md section 2);
//! - [`kim`]: the Kim et al. 2019 baseline merger (docs/fross-variants.md section 3);
//! - [`output`]: a graph as the predictions file's scene (`schema::predictions`);
//! - [`eval`]: one-to-one matching of predicted nodes to ground-truth objects, the recalls, and
//!   why a relationship was missed.
#![warn(missing_docs)]

mod candidates;
pub mod eval;
pub mod gaussian;
pub mod graph;
pub mod hashing;
pub mod hellinger;
pub mod keyframe;
pub mod kim;
pub mod lift;
pub mod output;
pub mod predicted;
#[cfg(test)]
mod test_rng;

pub use gaussian::Gaussian;
pub use graph::{
    Edge, EdgeVotes, FrossOptions, GlobalGraph, LoneSlotZero, NodeView, SceneGraph, UpdateStats,
    WeightMode,
};
pub use lift::{
    DepthImage, Frame, FrameObject, FrameRelationship, JacobianMode, LiftedFrame, LiftedObject,
    SampleCountMode,
};
