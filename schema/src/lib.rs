//! Data types, readers and writers of every ReplicaSSG dataset file.
//!
//! One module per file kind: the annotations in `ReplicaSSG/` ([`mapping`], [`objects`],
//! [`relationships`], [`trajectories`], [`splits`]), Replica's [`info_semantic`], the rendered
//! [`sequence`] files (`_info.txt`, `pose.txt`, `bb.txt`, 16-bit PGM depth) and the colour JPEG
//! ([`color_image`]), the 2D scene graphs
//! ([`coco`]), the evaluation point cloud ([`instance_cloud`]), FROSS outputs ([`predictions`],
//! [`predicted_2dsg`]) and where they all live ([`layout`]). [`io`] holds the shared pieces: JSON
//! errors located by file, JSON path, line and column; a printer byte-compatible with Python's
//! `json.dump` (the published files were written by Python); atomic writes.
//!
//! Readers return [`SchemaError`]s whose messages name the file, the place and what was
//! expected. Writers reproduce the published files byte for byte (`objects.json`,
//! `relationships.json`, the mapping, `trajectories.json`, the split files, `pose.txt`,
//! `_info.txt`, the 2DSG files, the instance cloud) and are deterministic.
//!
//! ```
//! use std::path::Path;
//!
//! use schema::{ClassMapping, RelationshipsFile};
//!
//! let mapping = ClassMapping::from_json_str(
//!     r#"{"Replica2VisualGenome": {"chair": "chair"}, "VisualGenome_list": ["chair"],
//!         "VisualGenome_rel": ["near"]}"#,
//!     Path::new("replica_to_visual_genome.json"),
//! )?;
//! let path = Path::new("relationships.json");
//! let text = r#"{"scans": [{"scan": "room_0", "relationships": [[1, 2, 0, "near"]]}]}"#;
//! let relationships = RelationshipsFile::from_json_str(text, path)?;
//! relationships.check_predicates(&mapping, path)?;
//! assert!(relationships.to_json_string().starts_with("{\n    \"scans\": [\n        {"));
//!
//! // A wrong type: the message names the file, the JSON path, the line and column.
//! let error = RelationshipsFile::from_json_str(r#"{"scans": [{"scan": 7, "relationships": []}]}"#, path)
//!     .unwrap_err();
//! assert_eq!(
//!     error.to_string(),
//!     r#"at $.scans[0].scan (line 1 column 21): expected a string, found number 7 in "relationships.json""#
//! );
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

pub mod camera;
pub mod coco;
pub mod color_image;
pub mod dataset_stats;
pub mod error;
pub mod frames;
pub mod graph_export;
pub mod info_semantic;
pub mod instance_cloud;
pub mod io;
pub mod layout;
pub mod mapping;
pub mod objects;
pub mod predicted_2dsg;
pub mod predictions;
pub mod relationships;
pub mod render_manifest;
pub mod rscan;
pub mod scene_name;
pub mod sequence;
pub mod slam;
pub mod splits;
pub mod trajectories;

pub use camera::{Intrinsics, Pose};
pub use error::{JsonError, Result, SchemaError};
pub use layout::{DatasetLayout, FrameFile, LabelCategories};
pub use mapping::{ClassIndex, ClassMapping, PredicateIndex};
pub use objects::{InstanceId, ObjectsFile};
pub use relationships::{Relationship, RelationshipsFile};
pub use splits::{SceneList, Split};
pub use trajectories::{Keyframe, Trajectories};
