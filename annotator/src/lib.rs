//! The ReplicaSSG annotator: label relationships of a scene in 3D, edit the Replica to Visual
//! Genome class mapping and record camera paths, without ever losing work.
//!
//! `state` (with `rules`, `history`, `journal`, `suggestions`, `camera`, `files`) holds no egui
//! types and is unit-tested; `app` implements `eframe::App`; `panels` hold the UI functions;
//! `viewport` renders the scene through `renderer` and picks objects.
#![warn(missing_docs)]

pub mod app;
pub mod camera;
pub mod files;
pub mod history;
pub mod journal;
pub mod panels;
pub mod rules;
pub mod state;
pub mod suggestions;
pub mod testing;
pub mod viewport;

pub use app::AnnotatorApp;
pub use state::AnnotatorState;
