//! The ReplicaSSG annotator without its UI: everything it knows and does, compiled without egui
//! (`cargo tree -p annotator_model` lists no UI or GPU crate; `.ci/run` checks it).
//!
//! - [`state`]: the open dataset and scene ([`AnnotatorState`]) and its methods, split by
//!   responsibility (scene, edits, keyframes, review, suggestion queue);
//! - [`storage`]: saving the published files through `schema`, detecting changes by other
//!   programs, merging them;
//! - [`rules`]: the published labeller's rules; [`history`]: edits and undo/redo; [`journal`]:
//!   the write-ahead journal; [`files`]: the annotator's own sidecar files;
//! - [`fross_layer`]: FROSS's graph of the open scene (a background run or a predictions file)
//!   and its evaluation against the annotation, with why each missed relationship is missed;
//! - [`suggestions`]: proposals from the geometry and their evaluation; [`camera`]: the fly
//!   camera; [`testing`]: tiny datasets for tests and demos.
#![warn(missing_docs)]

pub mod camera;
pub mod files;
pub mod fross_layer;
pub mod history;
pub mod journal;
pub mod rules;
pub mod state;
pub mod storage;
pub mod suggestions;
pub mod testing;

pub use state::AnnotatorState;

/// An error and its causes on one line, each once: `outer: cause: root cause` (errors in this
/// workspace do not repeat their source in their own message).
#[must_use]
pub fn error_chain(error: &dyn std::error::Error) -> String {
    let mut text = error.to_string();
    let mut source = error.source();
    while let Some(cause) = source {
        text.push_str(": ");
        text.push_str(&cause.to_string());
        source = cause.source();
    }
    text
}

#[cfg(test)]
mod tests {
    #[test]
    fn chain_prints_each_cause_once() {
        let error = crate::journal::JournalError::Io {
            path: "j.jsonl".into(),
            source: std::io::Error::other("disk full"),
        };
        assert_eq!(super::error_chain(&error), "journal \"j.jsonl\": disk full");
    }
}
