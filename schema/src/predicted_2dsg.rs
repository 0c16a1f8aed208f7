//! Predicted 2D scene graphs: a JSON Lines file, one line per frame, that an external 2D scene
//! graph model (e.g. RT-DETR + EGTR, as in the paper) writes and `replica-ssg fross
//! --predictions FILE` reads. Two line formats may be mixed in one file; a line's `version`
//! field says which (absent: version 1). docs/fross-variants.md section 2 gives the filtering
//! rules; the README shows how to write the file from EGTR.
//!
//! **Version 2** (EGTR's raw outputs, filtered by FROSS exactly as the published
//! `sg_prediction.py` does):
//!
//! ```text
//! {"version": 2, "scene": "room_0", "frame": 12,
//!  "objects": [{"box": [cx, cy, w, h], "probs": [p_0, ..., p_149]}, ...],
//!  "pairs": [{"subject": 0, "object": 2, "predicates": [r_0, ..., r_49],
//!             "connectivity": 0.93}, ...]}
//! ```
//!
//! - `objects`: the model's queries in query order (a writer may leave out queries whose best
//!   probability is below every threshold it will use: the order of the others is what counts).
//!   `box` is the model's normalised `(cx, cy, w, h)` (fractions of the colour image's width and
//!   height); `probs` the class probabilities (softmax of the logits, `VisualGenome_list` order).
//!   Values are read as float32, the model's precision.
//! - `pairs` (sparse): the per-pair predicate scores `pred_rel[s, o, :]` and, when the model has
//!   a connectivity head, `pred_connectivity[s, o]`; a pair not listed has all scores 0; a pair
//!   without `connectivity` is not multiplied by one. `subject`/`object` index `objects`.
//!
//! **Version 1** (our own earlier form):
//!
//! ```text
//! {"scene": "room_0", "frame": 12,
//!  "boxes": [{"box": [x1, y1, x2, y2], "scores": [s_0, ..., s_149]}, ...],
//!  "relationships": [{"subject": 0, "object": 2, "scores": [p_0, ..., p_49]}, ...]}
//! ```
//!
//! - `box` is in pixels (x right, y down), corners `x1 <= x2`, `y1 <= y2`; FROSS takes the
//!   integer box `x = trunc(x1)`, `y = trunc(y1)`, `w = trunc(x2 - x1)`, `h = trunc(y2 - y1)`
//!   and its centre `x + w / 2`, `y + h / 2` (integer division), as for a COCO box.
//! - `scores` of a box: one score per object class; of a relationship: one per predicate
//!   (`subject`/`object` index `boxes`; a relationship is a pair's predicate scores).
//!
//! In both versions `scene` names a folder `data/<scene>/sequence/` and `frame` the frame index
//! `XXXXXX` of its files; lines may come in any order; a frame may have no line (nothing
//! detected), but not two.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// Errors reading a predicted 2D scene graph file.
#[derive(Debug, thiserror::Error)]
pub enum Predicted2dsgError {
    /// The file could not be read.
    #[error("{path}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A line is not valid JSON of this format.
    #[error(transparent)]
    Json(#[from] crate::error::JsonError),
    /// A line is well formed but inconsistent.
    #[error("{path}: line {line}: {place}: expected {expected}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// JSON path within the line.
        place: String,
        /// What was expected.
        expected: String,
    },
}

/// One detected box.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PredictedBox {
    /// `[x1, y1, x2, y2]` in pixels.
    #[serde(rename = "box")]
    pub corners: [f64; 4],
    /// One score per object class.
    pub scores: Vec<f64>,
}

impl PredictedBox {
    /// The best class and its score (the lowest index on ties); `None` without scores.
    #[must_use]
    pub fn best_class(&self) -> Option<(u32, f64)> {
        first_max(&self.scores)
    }
}

/// The index and value of the largest of `values`, the lowest index on ties (a NaN in first place
/// stays best, later NaNs never win); `None` when empty or the index does not fit `u32`.
fn first_max<T: PartialOrd + Copy>(values: &[T]) -> Option<(u32, T)> {
    let mut best: Option<(usize, T)> = None;
    for (index, &value) in values.iter().enumerate() {
        if best.is_none_or(|(_, b)| value > b) {
            best = Some((index, value));
        }
    }
    best.and_then(|(i, v)| Some((u32::try_from(i).ok()?, v)))
}

/// One relationship between two boxes of the frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PredictedRelationship {
    /// Index of the subject box.
    pub subject: u32,
    /// Index of the object box.
    pub object: u32,
    /// One score per predicate.
    pub scores: Vec<f64>,
}

/// The predicted 2D scene graph of one frame (one line of the file).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Predicted2dsgFrame {
    /// Scene name.
    pub scene: String,
    /// Frame index.
    pub frame: u32,
    /// Detected boxes.
    pub boxes: Vec<PredictedBox>,
    /// Relationships between them.
    #[serde(default)]
    pub relationships: Vec<PredictedRelationship>,
}

impl Predicted2dsgFrame {
    /// Checks indices and score vector lengths against the class and predicate counts.
    ///
    /// # Errors
    /// `(place, expected)` of the first offending value.
    pub fn check(&self, num_classes: usize, num_predicates: usize) -> Result<(), (String, String)> {
        for (i, b) in self.boxes.iter().enumerate() {
            if b.scores.len() != num_classes {
                return Err((
                    format!("boxes[{i}].scores"),
                    format!("{num_classes} scores, one per object class"),
                ));
            }
            if let Some(k) = b.scores.iter().position(|s| !s.is_finite()) {
                return Err((format!("boxes[{i}].scores[{k}]"), "a finite score".into()));
            }
            let [x1, y1, x2, y2] = b.corners;
            if !(b.corners.iter().all(|c| c.is_finite()) && x2 >= x1 && y2 >= y1) {
                return Err((
                    format!("boxes[{i}].box"),
                    "finite corners with x1 <= x2 and y1 <= y2".into(),
                ));
            }
        }
        for (i, r) in self.relationships.iter().enumerate() {
            for (field, index) in [("subject", r.subject), ("object", r.object)] {
                if index as usize >= self.boxes.len() {
                    return Err((
                        format!("relationships[{i}].{field}"),
                        format!("an index below {} (the number of boxes)", self.boxes.len()),
                    ));
                }
            }
            if r.scores.len() != num_predicates {
                return Err((
                    format!("relationships[{i}].scores"),
                    format!("{num_predicates} scores, one per predicate"),
                ));
            }
            if let Some(k) = r.scores.iter().position(|s| !s.is_finite()) {
                return Err((
                    format!("relationships[{i}].scores[{k}]"),
                    "a finite score".into(),
                ));
            }
        }
        Ok(())
    }

    /// The line's JSON (compact, no newline).
    ///
    /// # Errors
    /// If a corner or score is not finite (JSON cannot hold it; serde would write `null`,
    /// which the reader refuses).
    pub fn to_line(&self) -> Result<String, serde_json::Error> {
        let finite = self
            .boxes
            .iter()
            .all(|b| b.corners.iter().chain(&b.scores).all(|v| v.is_finite()))
            && self
                .relationships
                .iter()
                .all(|r| r.scores.iter().all(|v| v.is_finite()));
        if !finite {
            return Err(<serde_json::Error as serde::ser::Error>::custom(format!(
                "frame {} of scene {:?}: a box corner or score is not finite",
                self.frame, self.scene
            )));
        }
        serde_json::to_string(self)
    }
}

/// Version number of the EGTR line format ([`EgtrFrame`]).
pub const EGTR_VERSION: u32 = 2;

/// One query of the detector (version 2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EgtrObject {
    /// Normalised `(cx, cy, w, h)`: fractions of the colour image's width and height.
    #[serde(rename = "box")]
    pub center_size: [f32; 4],
    /// Class probabilities, one per object class.
    pub probs: Vec<f32>,
}

impl EgtrObject {
    /// The best class and its probability (the lowest index on ties, as `torch.max`);
    /// `None` without probabilities.
    #[must_use]
    pub fn best_class(&self) -> Option<(u32, f32)> {
        first_max(&self.probs)
    }
}

/// The relation head's output for one ordered pair of queries (version 2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EgtrPair {
    /// Index of the subject query in `objects`.
    pub subject: u32,
    /// Index of the object query in `objects`.
    pub object: u32,
    /// `pred_rel[subject, object, :]`, one score per predicate.
    pub predicates: Vec<f32>,
    /// `pred_connectivity[subject, object]`, when the model has a connectivity head.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub connectivity: Option<f32>,
}

/// One frame of EGTR output (a version 2 line).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EgtrFrame {
    /// Always [`EGTR_VERSION`].
    pub version: u32,
    /// Scene name.
    pub scene: String,
    /// Frame index.
    pub frame: u32,
    /// The detector's queries, in query order.
    pub objects: Vec<EgtrObject>,
    /// Pairs with relation scores (sparse: a pair not listed scores 0).
    #[serde(default)]
    pub pairs: Vec<EgtrPair>,
}

impl EgtrFrame {
    /// Checks indices, vector lengths and that every value is finite.
    ///
    /// # Errors
    /// `(place, expected)` of the first offending value.
    pub fn check(&self, num_classes: usize, num_predicates: usize) -> Result<(), (String, String)> {
        for (i, o) in self.objects.iter().enumerate() {
            if o.probs.len() != num_classes {
                return Err((
                    format!("objects[{i}].probs"),
                    format!("{num_classes} probabilities, one per object class"),
                ));
            }
            if let Some(c) = o.probs.iter().position(|p| !p.is_finite()) {
                return Err((format!("objects[{i}].probs[{c}]"), "a finite number".into()));
            }
            if !o.center_size.iter().all(|v| v.is_finite())
                || o.center_size[2] < 0.0
                || o.center_size[3] < 0.0
            {
                return Err((
                    format!("objects[{i}].box"),
                    "finite normalised [cx, cy, w, h] with w, h >= 0".into(),
                ));
            }
        }
        let mut seen = std::collections::HashSet::new();
        for (i, r) in self.pairs.iter().enumerate() {
            for (field, index) in [("subject", r.subject), ("object", r.object)] {
                if index as usize >= self.objects.len() {
                    return Err((
                        format!("pairs[{i}].{field}"),
                        format!(
                            "an index below {} (the number of objects)",
                            self.objects.len()
                        ),
                    ));
                }
            }
            if r.predicates.len() != num_predicates {
                return Err((
                    format!("pairs[{i}].predicates"),
                    format!("{num_predicates} scores, one per predicate"),
                ));
            }
            if !r.predicates.iter().all(|v| v.is_finite())
                || r.connectivity.is_some_and(|c| !c.is_finite())
            {
                return Err((format!("pairs[{i}]"), "finite scores".into()));
            }
            if !seen.insert((r.subject, r.object)) {
                return Err((
                    format!("pairs[{i}]"),
                    format!(
                        "each ordered pair once ({} -> {} is listed before)",
                        r.subject, r.object
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The line's JSON (compact, no newline).
    ///
    /// # Errors
    /// Only if a float is not finite.
    pub fn to_line(&self) -> Result<String, serde_json::Error> {
        serde_json::to_string(self)
    }
}

/// One line of the file, of either version.
#[derive(Clone, Debug, PartialEq)]
pub enum PredictedFrame {
    /// A version 1 line.
    V1(Predicted2dsgFrame),
    /// A version 2 (EGTR) line.
    V2(EgtrFrame),
}

impl PredictedFrame {
    /// Scene name.
    #[must_use]
    pub fn scene(&self) -> &str {
        match self {
            Self::V1(f) => &f.scene,
            Self::V2(f) => &f.scene,
        }
    }

    /// Frame index.
    #[must_use]
    pub fn frame(&self) -> u32 {
        match self {
            Self::V1(f) => f.frame,
            Self::V2(f) => f.frame,
        }
    }
}

/// Only the `version` field of a line.
#[derive(Deserialize)]
struct VersionProbe {
    #[serde(default)]
    version: Option<serde_json::Value>,
}

/// Reads a whole file (empty lines are skipped), checking every line against the class and
/// predicate counts.
///
/// # Errors
/// [`Predicted2dsgError`] naming the file, the line and the place.
pub fn read(
    path: &Path,
    num_classes: usize,
    num_predicates: usize,
) -> Result<Vec<PredictedFrame>, Predicted2dsgError> {
    let text = std::fs::read_to_string(path).map_err(|source| Predicted2dsgError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut frames = Vec::new();
    let mut line_of_frame: std::collections::HashMap<(String, u32), usize> =
        std::collections::HashMap::new();
    for (number, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let json_error = |e: serde_json::Error| {
            Predicted2dsgError::Json(crate::error::JsonError {
                path: path.to_path_buf(),
                line: number + 1,
                column: e.column(),
                message: without_location(&e),
            })
        };
        let invalid = |place: String, expected: String| Predicted2dsgError::Invalid {
            path: path.to_path_buf(),
            line: number + 1,
            place,
            expected,
        };
        let probe: VersionProbe = serde_json::from_str(line).map_err(json_error)?;
        let frame = match probe.version {
            None => {
                let frame: Predicted2dsgFrame = serde_json::from_str(line).map_err(json_error)?;
                frame
                    .check(num_classes, num_predicates)
                    .map_err(|(place, expected)| invalid(place, expected))?;
                PredictedFrame::V1(frame)
            }
            Some(v) if v.as_u64() == Some(u64::from(EGTR_VERSION)) => {
                let frame: EgtrFrame = serde_json::from_str(line).map_err(json_error)?;
                frame
                    .check(num_classes, num_predicates)
                    .map_err(|(place, expected)| invalid(place, expected))?;
                PredictedFrame::V2(frame)
            }
            Some(v) => {
                return Err(invalid(
                    "version".into(),
                    format!("{EGTR_VERSION} (or no version field for version 1), found {v}"),
                ));
            }
        };
        let key = (frame.scene().to_owned(), frame.frame());
        if let Some(first) = line_of_frame.insert(key, number + 1) {
            return Err(invalid(
                "frame".into(),
                format!(
                    "one line per frame (frame {} of scene {:?} is already on line {first})",
                    frame.frame(),
                    frame.scene()
                ),
            ));
        }
        frames.push(frame);
    }
    Ok(frames)
}

/// serde's message without its ` at line L column C` suffix: the line of a JSON Lines file is
/// always 1 for serde, and the error already names the file's line and the column.
fn without_location(error: &serde_json::Error) -> String {
    let message = error.to_string();
    let suffix = format!(" at line {} column {}", error.line(), error.column());
    message
        .strip_suffix(&suffix)
        .map_or(message.clone(), str::to_owned)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame() -> Predicted2dsgFrame {
        Predicted2dsgFrame {
            scene: "room_0".into(),
            frame: 12,
            boxes: vec![
                PredictedBox {
                    corners: [1.0, 2.0, 30.5, 40.0],
                    scores: vec![0.1, 0.8, 0.8],
                },
                PredictedBox {
                    corners: [0.0, 0.0, 1.0, 1.0],
                    scores: vec![0.9, 0.0, 0.0],
                },
            ],
            relationships: vec![PredictedRelationship {
                subject: 0,
                object: 1,
                scores: vec![0.5, 0.25],
            }],
        }
    }

    #[test]
    fn lines_round_trip_and_best_class_ties_to_the_lowest() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("f.jsonl");
        let f = frame();
        let mut g = frame();
        g.frame = 3;
        let text = format!(
            "{}\n\n{}\n",
            f.to_line().expect("line"),
            g.to_line().expect("line")
        );
        std::fs::write(&path, text).expect("write");
        let frames = read(&path, 3, 2).expect("read");
        assert_eq!(
            frames,
            vec![PredictedFrame::V1(f.clone()), PredictedFrame::V1(g)]
        );
        assert_eq!(f.boxes[0].best_class(), Some((1, 0.8)));
    }

    #[test]
    fn non_finite_corners_and_scores_are_refused_by_check_and_by_the_writer() {
        // An infinite `x2` passed `x2 >= x1`, and serde wrote a NaN score as `null`.
        let mut f = frame();
        f.boxes[0].corners[2] = f64::INFINITY;
        assert_eq!(f.check(3, 2).expect_err("inf").0, "boxes[0].box");
        assert!(f.to_line().is_err());
        let mut f = frame();
        f.boxes[1].scores[2] = f64::NAN;
        assert_eq!(f.check(3, 2).expect_err("nan").0, "boxes[1].scores[2]");
        assert!(f.to_line().is_err());
        let mut f = frame();
        f.relationships[0].scores[1] = f64::NEG_INFINITY;
        assert_eq!(
            f.check(3, 2).expect_err("-inf").0,
            "relationships[0].scores[1]"
        );
        assert!(f.to_line().is_err());
    }

    #[test]
    fn errors_name_the_line_and_place() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("f.jsonl");
        let mut bad = frame();
        bad.relationships[0].object = 5;
        let text = format!(
            "{}\n{}\n",
            frame().to_line().expect("line"),
            bad.to_line().expect("line")
        );
        std::fs::write(&path, text).expect("write");
        let message = read(&path, 3, 2).expect_err("bad index").to_string();
        assert!(message.contains("line 2"), "{message}");
        assert!(message.contains("relationships[0].object"), "{message}");
        // Wrong number of class scores.
        let message = {
            std::fs::write(&path, frame().to_line().expect("line")).expect("write");
            read(&path, 4, 2).expect_err("scores").to_string()
        };
        assert!(message.contains("boxes[0].scores"), "{message}");
        std::fs::write(&path, "{\"scene\": 1}\n").expect("write");
        let message = read(&path, 3, 2).expect_err("json").to_string();
        assert!(message.contains("line 1"), "{message}");
        // A malformed fourth line: the file's line and column, once (not serde's "line 1").
        let good = frame().to_line().expect("line");
        let mut second = frame();
        second.scene = "room_1".into();
        let good2 = second.to_line().expect("line");
        std::fs::write(
            &path,
            format!("{good}\n\n{good2}\n{{\"scene\": \"a\", \"frame\": x}}\n"),
        )
        .expect("write");
        let message = read(&path, 3, 2).expect_err("json").to_string();
        assert!(
            message.contains("f.jsonl: line 4, column 25: expected value"),
            "{message}"
        );
        assert!(!message.contains("at line 1"), "{message}");
        // The same frame twice: the second line is named, with the first.
        let mut other = frame();
        other.frame = 13;
        let other = other.to_line().expect("line");
        std::fs::write(&path, format!("{good}\n{other}\n\n{good}\n")).expect("write");
        let message = read(&path, 3, 2).expect_err("duplicate").to_string();
        assert!(
            message.contains("line 4: frame: expected one line per frame")
                && message.contains("already on line 1"),
            "{message}"
        );
    }

    fn egtr() -> EgtrFrame {
        EgtrFrame {
            version: EGTR_VERSION,
            scene: "room_0".into(),
            frame: 4,
            objects: vec![
                EgtrObject {
                    center_size: [0.5, 0.25, 0.1, 0.2],
                    probs: vec![0.1, 0.6, 0.3],
                },
                EgtrObject {
                    center_size: [0.1, 0.1, 0.0, 0.0],
                    probs: vec![0.4, 0.2, 0.4],
                },
            ],
            pairs: vec![EgtrPair {
                subject: 1,
                object: 0,
                predicates: vec![0.5, 0.75],
                connectivity: Some(0.5),
            }],
        }
    }

    #[test]
    fn version_2_lines_round_trip_next_to_version_1() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("f.jsonl");
        let mut no_connectivity = egtr();
        no_connectivity.frame = 5;
        no_connectivity.pairs[0].connectivity = None;
        let text = format!(
            "{}\n{}\n{}\n",
            egtr().to_line().expect("line"),
            frame().to_line().expect("line"),
            no_connectivity.to_line().expect("line")
        );
        assert!(!text.contains("null"), "{text}");
        std::fs::write(&path, text).expect("write");
        let frames = read(&path, 3, 2).expect("read");
        assert_eq!(
            frames,
            vec![
                PredictedFrame::V2(egtr()),
                PredictedFrame::V1(frame()),
                PredictedFrame::V2(no_connectivity)
            ]
        );
        assert_eq!(egtr().objects[0].best_class(), Some((1, 0.6)));
        // Ties to the lowest index (torch.max).
        assert_eq!(egtr().objects[1].best_class(), Some((0, 0.4)));
    }

    #[test]
    fn version_2_errors_name_the_place() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("f.jsonl");
        let check = |f: &EgtrFrame| -> String {
            std::fs::write(&path, f.to_line().expect("line")).expect("write");
            read(&path, 3, 2).expect_err("invalid").to_string()
        };
        let mut bad = egtr();
        bad.pairs[0].object = 2;
        assert!(check(&bad).contains("line 1: pairs[0].object: expected an index below 2"));
        let mut bad = egtr();
        bad.objects[1].probs.pop();
        assert!(check(&bad).contains("objects[1].probs: expected 3 probabilities"));
        let mut bad = egtr();
        bad.pairs.push(bad.pairs[0].clone());
        assert!(check(&bad).contains("pairs[1]: expected each ordered pair once"));
        let mut bad = egtr();
        bad.objects[0].center_size[2] = -0.1;
        assert!(check(&bad).contains("objects[0].box"));
        let mut bad = egtr();
        bad.version = 3;
        assert!(check(&bad).contains("version: expected 2 (or no version field"));
    }
}
