//! Predicted 2D scene graphs: a JSON Lines file, one line per frame, that an external 2D scene
//! graph model (e.g. RT-DETR + EGTR, as in the paper) writes and `replica-ssg fross
//! --predictions FILE` reads.
//!
//! Each line is one JSON object:
//!
//! ```text
//! {"scene": "room_0", "frame": 12,
//!  "boxes": [{"box": [x1, y1, x2, y2], "scores": [s_0, ..., s_149]}, ...],
//!  "relationships": [{"subject": 0, "object": 2, "scores": [p_0, ..., p_49]}, ...]}
//! ```
//!
//! - `scene` names a folder `data/<scene>/sequence/` and `frame` the frame index `XXXXXX` of its
//!   `frame-XXXXXX.{depth.pgm,pose.txt}`; lines may come in any order, the reader keeps them and
//!   FROSS sorts each scene's frames by index. A frame may have no line (nothing detected), but
//!   not two.
//! - `box` is in pixels of the depth image (x right, y down), corners `x1 <= x2`, `y1 <= y2`.
//!   FROSS takes the integer box `x = trunc(x1)`, `y = trunc(y1)`, `w = trunc(x2 - x1)`,
//!   `h = trunc(y2 - y1)` and then proceeds as for a ground-truth COCO box (centre
//!   `x + w / 2`, `y + h / 2` with integer division).
//! - `scores` of a box: one score per object class (`VisualGenome_list` order, 150 for
//!   ReplicaSSG), e.g. softmax / sigmoid outputs; no background entry. FROSS keeps a box when
//!   its largest score is at least `--object-threshold` (0.7), with that class (the lowest index
//!   on ties).
//! - `scores` of a relationship: one score per predicate (`VisualGenome_rel` order, 50);
//!   `subject`/`object` index `boxes`. FROSS scores each triplet `(subject, object, r)` between
//!   two kept boxes as `scores[r]` times both boxes' kept class scores, and keeps the
//!   `--top-k-relationships` (10) best triplets of the frame with a positive score (ties in line
//!   order, then predicate order).
//!
//! EGTR's outputs map directly: its detection logits (sigmoid, without the no-object class) are
//! the box scores, its `pred_boxes` (normalised `cx, cy, w, h`) times the image size converted to
//! corners are the boxes, and its relation scores per (subject, object) pair are the predicate
//! scores.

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
        source: std::io::Error,
    },
    /// A line is not valid JSON of this format.
    #[error("{path}: line {line}, column {column}: {message}")]
    Json {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column within the line.
        column: usize,
        /// What serde expected.
        message: String,
    },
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
        let mut best: Option<(usize, f64)> = None;
        for (index, &score) in self.scores.iter().enumerate() {
            if best.is_none_or(|(_, b)| score > b) {
                best = Some((index, score));
            }
        }
        best.and_then(|(i, s)| Some((u32::try_from(i).ok()?, s)))
    }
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

/// Reads a whole file (empty lines are skipped), checking every line against the class and
/// predicate counts.
///
/// # Errors
/// [`Predicted2dsgError`] naming the file, the line and the place.
pub fn read(
    path: &Path,
    num_classes: usize,
    num_predicates: usize,
) -> Result<Vec<Predicted2dsgFrame>, Predicted2dsgError> {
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
        let frame: Predicted2dsgFrame =
            serde_json::from_str(line).map_err(|e| Predicted2dsgError::Json {
                path: path.to_path_buf(),
                line: number + 1,
                column: e.column(),
                message: without_location(&e),
            })?;
        frame
            .check(num_classes, num_predicates)
            .map_err(|(place, expected)| Predicted2dsgError::Invalid {
                path: path.to_path_buf(),
                line: number + 1,
                place,
                expected,
            })?;
        if let Some(first) = line_of_frame.insert((frame.scene.clone(), frame.frame), number + 1) {
            return Err(Predicted2dsgError::Invalid {
                path: path.to_path_buf(),
                line: number + 1,
                place: "frame".into(),
                expected: format!(
                    "one line per frame (frame {} of scene {:?} is already on line {first})",
                    frame.frame, frame.scene
                ),
            });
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
        assert_eq!(frames, vec![f.clone(), g]);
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
}
