//! SLAM trajectories without IO (docs/slam.md): the arithmetic of the published conversion
//! scripts ([`published`]), Umeyama alignment ([`align`]), trajectory error ([`metrics`]: ATE
//! and RPE) and a simulated SLAM estimate ([`simulate`]). The `replica-ssg slam` commands
//! (`commands::slam`) read and write the files through `schema::slam` and call these.
//!
//! This lives in `replica_ssg` rather than `renderer::trajectory`: the renderer's trajectories
//! make camera paths to render along, while this evaluates and converts estimated paths for the
//! command line, and needs neither meshes nor a GPU.

pub mod align;
pub mod metrics;
pub mod published;
pub mod simulate;
