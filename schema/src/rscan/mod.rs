//! The files of a 3RScan + 3DSSG dataset root (docs/3rscan.md): 3DSSG's `objects.json`
//! ([`objects`]), FROSS's `3dssg_to_scannet.json` and the ScanNet label set ([`scannet`]),
//! a scan's `labels.instances.annotated.v2.ply` ([`label_ply`]) and `semseg.v2.json`
//! ([`semseg`]), the renderer's `frame-XXXXXX.visibility.txt` ([`visibility`]) and where they
//! all live ([`layout`]).
//!
//! 3DSSG's `relationships.json` and FROSS's `relationships20.json` have the layout of
//! ReplicaSSG's file (`[subject, object, predicate_index, "predicate"]` per scan) and are read
//! and written by [`crate::relationships::RelationshipsFile`]; the split files by
//! [`crate::splits::SceneList`]; `_info.txt`, `pose.txt` and `bb.txt` by [`crate::sequence`].

pub mod label_ply;
pub mod layout;
pub mod objects;
pub mod scannet;
pub mod semseg;
pub mod visibility;

pub use label_ply::{LabelMesh, LabelVertex};
pub use layout::RscanLayout;
pub use objects::{SsgObject, SsgObjectsFile, SsgScanObjects};
pub use scannet::{SCANNET_PREDICATES, SCANNET20_CLASSES, ScanNetMapping};
pub use semseg::{SemsegFile, SemsegGroup};
pub use visibility::VisibilityRow;
