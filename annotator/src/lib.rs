//! The ReplicaSSG annotator: label relationships of a scene in 3D, edit the Replica to Visual
//! Genome class mapping and record camera paths, without ever losing work.
//!
//! This crate is the egui/eframe UI only. Everything the annotator knows and does lives in the
//! egui-free crate [`annotator_model`] (state, rules, undo/redo, journal, saving through
//! `schema`, suggestions, camera). Here: `app` implements `eframe::App` (screens, shortcuts,
//! layout), `panels` hold the UI functions and the UI-only state they share
//! ([`panels::UiState`]), `viewport` renders the scene through `renderer` and picks objects,
//! `fross_view` draws the FROSS layer (`annotator_model::fross_layer`) over the view.
//! Imports go one way: `app` -> `panels` -> `viewport` -> `annotator_model`.
#![warn(missing_docs)]

pub mod app;
pub mod fross_view;
pub mod panels;
pub mod viewport;

pub use annotator_model as model;
pub use annotator_model::AnnotatorState;
pub use app::AnnotatorApp;
