//! Data types, readers and writers of every ReplicaSSG dataset file.
#![warn(missing_docs)]

pub mod camera;
pub mod coco;
pub mod error;
pub mod info_semantic;
pub mod instance_cloud;
pub mod io;
pub mod layout;
pub mod mapping;
pub mod objects;
pub mod predicted_2dsg;
pub mod predictions;
pub mod relationships;
pub mod sequence;
pub mod splits;
pub mod trajectories;

pub use camera::{Intrinsics, Pose};
pub use error::{Result, SchemaError};
pub use layout::{DatasetLayout, FrameFile};
pub use mapping::{ClassIndex, ClassMapping, PredicateIndex};
pub use objects::{InstanceId, ObjectsFile};
pub use relationships::{Relationship, RelationshipsFile};
pub use splits::{SceneList, Split};
pub use trajectories::{Keyframe, Trajectories};
