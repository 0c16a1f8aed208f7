//! Relationship suggestions from the objects' geometry: the proposals with their reasons
//! (`propose.rs`: [`suggest`]), the mesh geometry they use (`mesh.rs`), and how well they
//! recover a scene's annotated relationships (`evaluate.rs`: [`evaluate()`]).

mod evaluate;
mod mesh;
mod propose;

pub use evaluate::{SuggestionEvaluation, evaluate};
pub use mesh::{mesh_instance_boxes, mesh_surfaces};
pub use propose::{MeshSurfaces, Suggestion, Surfaces, Thresholds, nearby_pairs, suggest};
