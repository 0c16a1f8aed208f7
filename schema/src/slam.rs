//! The files that connect a sequence to ORB-SLAM3 and back (docs/slam.md): the TUM association
//! file `association.txt`, TUM trajectory lines (`trajectory_gt.txt` and ORB-SLAM3's
//! `CameraTrajectory.txt`), the converted per-frame poses `frame-XXXXXX.slam.pose.txt`, the
//! ORB-SLAM3 camera settings YAML, and the record `slam_import.json` that `replica-ssg slam
//! import` leaves so that `fross --slam-poses` knows which frames were lost.
//!
//! Number formats follow the published scripts (docs/slam.md section 2): association timestamps
//! `%.6f`; `trajectory_gt.txt` Python `repr` floats, lines joined by `\n` with no final newline;
//! `CameraTrajectory.txt` `%.6f` timestamps and `%.9f` values, each line ending in `\n` (ORB-SLAM3's
//! `SaveTrajectoryTUM`); `slam.pose.txt` numpy `savetxt(fmt='%.10f')`. `slam.pose.txt` is read
//! by [`crate::sequence::read_pose_txt`] (the same 4 x 4 layout as `pose.txt`).

use std::fmt::Write as _;
use std::path::Path;

use glam::{DQuat, DVec3};
use serde_json::{Map, Value};

use crate::camera::Pose;
use crate::error::{Result, SchemaError};
use crate::io::{self, JsonNode, JsonStyle};

fn parse_number(word: &str, line: usize, what: &str, path: &Path) -> Result<f64> {
    match word.parse::<f64>() {
        Ok(value) if value.is_finite() => Ok(value),
        _ => Err(SchemaError::text_line(
            line,
            &format!("a finite number ({what})"),
            word,
            path,
        )),
    }
}

/// Lines that carry data: not blank, not a `#` comment (the TUM convention), with their 1-based
/// line numbers.
fn data_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines().enumerate().filter_map(|(index, line)| {
        let trimmed = line.trim();
        (!trimmed.is_empty() && !trimmed.starts_with('#')).then_some((index + 1, line))
    })
}

/// One line of `association.txt`: `t_rgb rgb_path t_depth depth_path`.
#[derive(Clone, Debug, PartialEq)]
pub struct AssociationLine {
    /// Timestamp of the colour image, seconds.
    pub rgb_time: f64,
    /// Colour image path relative to the scene folder (`sequence/frame-000000.color.jpg`).
    pub rgb: String,
    /// Timestamp of the depth image, seconds.
    pub depth_time: f64,
    /// Depth image path relative to the scene folder (`sequence/frame-000000.depth.pgm`).
    pub depth: String,
}

impl AssociationLine {
    /// The frame index of the colour image, when its file name is `frame-XXXXXX.<suffix>`.
    #[must_use]
    pub fn frame_index(&self) -> Option<usize> {
        let name = self.rgb.rsplit('/').next()?;
        let digits = name.strip_prefix("frame-")?.split('.').next()?;
        if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        digits.parse().ok()
    }
}

/// `data/<scene>/association.txt`, the input list of ORB-SLAM3's `rgbd_tum` example.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Association {
    /// The lines in file order.
    pub lines: Vec<AssociationLine>,
}

impl Association {
    /// File name inside the scene folder.
    pub const FILE_NAME: &'static str = "association.txt";

    /// Parses the text; `path` is used in messages. Blank lines and `#` comments are skipped.
    ///
    /// # Errors
    /// [`SchemaError::TextLine`] for a line without four fields or with a bad timestamp.
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let mut lines = Vec::new();
        for (line, raw) in data_lines(text) {
            let words: Vec<&str> = raw.split_ascii_whitespace().collect();
            let [t_rgb, rgb, t_depth, depth] = words[..] else {
                return Err(SchemaError::text_line(
                    line,
                    "4 fields `t_rgb rgb_path t_depth depth_path`",
                    raw,
                    path,
                ));
            };
            lines.push(AssociationLine {
                rgb_time: parse_number(t_rgb, line, "the colour timestamp", path)?,
                rgb: rgb.to_owned(),
                depth_time: parse_number(t_depth, line, "the depth timestamp", path)?,
                depth: depth.to_owned(),
            });
        }
        Ok(Self { lines })
    }

    /// Reads the file.
    ///
    /// # Errors
    /// Read or parse errors naming the file and the line.
    pub fn read(path: &Path) -> Result<Self> {
        Self::parse(&io::read_text(path)?, path)
    }

    /// The text as the published `generate_association.py` writes it: `%.6f` timestamps, lines
    /// joined by `\n`, no newline after the last line.
    #[must_use]
    pub fn to_text(&self) -> String {
        let mut out = String::with_capacity(self.lines.len() * 80);
        for (index, l) in self.lines.iter().enumerate() {
            if index > 0 {
                out.push('\n');
            }
            let _ = write!(
                out,
                "{:.6} {} {:.6} {}",
                l.rgb_time, l.rgb, l.depth_time, l.depth
            );
        }
        out
    }

    /// Writes the file atomically.
    ///
    /// # Errors
    /// [`SchemaError::Write`].
    pub fn write(&self, path: &Path) -> Result<()> {
        io::write_atomic(path, self.to_text().as_bytes())
    }
}

/// One TUM trajectory line: `timestamp tx ty tz qx qy qz qw`, the camera-to-world pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TumPose {
    /// Seconds.
    pub timestamp: f64,
    /// Camera centre.
    pub translation: DVec3,
    /// Camera-to-world rotation as a quaternion, stored as written (not renormalised).
    pub rotation: DQuat,
}

/// How a TUM trajectory is printed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TumStyle {
    /// The published `convert_to_SLAM_trajectory.py` (`trajectory_gt.txt`): every number as
    /// Python's `repr`, lines joined by `\n`, no newline after the last line.
    PublishedGroundTruth,
    /// ORB-SLAM3's `SaveTrajectoryTUM` (`CameraTrajectory.txt`): `%.6f` timestamp, `%.9f`
    /// values, every line ending in `\n`.
    OrbSlam3,
}

/// A TUM trajectory file (`trajectory_gt.txt`, `CameraTrajectory.txt`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TumTrajectory {
    /// The poses in file order.
    pub poses: Vec<TumPose>,
}

impl TumTrajectory {
    /// Parses the text; `path` is used in messages. Blank lines and `#` comments are skipped.
    ///
    /// # Errors
    /// [`SchemaError::TextLine`] for a line without 8 finite numbers or with a zero quaternion.
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let mut poses = Vec::new();
        for (line, raw) in data_lines(text) {
            let mut values = [0.0; 8];
            let mut count = 0;
            for word in raw.split_ascii_whitespace() {
                let value = parse_number(word, line, "a TUM field", path)?;
                if let Some(cell) = values.get_mut(count) {
                    *cell = value;
                }
                count += 1;
            }
            if count != 8 {
                return Err(SchemaError::text_line(
                    line,
                    "8 numbers `timestamp tx ty tz qx qy qz qw`",
                    raw,
                    path,
                ));
            }
            let [t, tx, ty, tz, qx, qy, qz, qw] = values;
            let rotation = DQuat::from_xyzw(qx, qy, qz, qw);
            if rotation.length_squared() == 0.0 {
                return Err(SchemaError::text_line(
                    line,
                    "a non-zero quaternion",
                    raw,
                    path,
                ));
            }
            poses.push(TumPose {
                timestamp: t,
                translation: DVec3::new(tx, ty, tz),
                rotation,
            });
        }
        Ok(Self { poses })
    }

    /// Reads the file.
    ///
    /// # Errors
    /// Read or parse errors naming the file and the line.
    pub fn read(path: &Path) -> Result<Self> {
        Self::parse(&io::read_text(path)?, path)
    }

    /// The text in `style`.
    #[must_use]
    pub fn to_text(&self, style: TumStyle) -> String {
        let mut out = String::with_capacity(self.poses.len() * 120);
        for (index, p) in self.poses.iter().enumerate() {
            let q = p.rotation;
            let values = [
                p.translation.x,
                p.translation.y,
                p.translation.z,
                q.x,
                q.y,
                q.z,
                q.w,
            ];
            match style {
                TumStyle::PublishedGroundTruth => {
                    if index > 0 {
                        out.push('\n');
                    }
                    out.push_str(&io::python_float_repr(p.timestamp));
                    for v in values {
                        out.push(' ');
                        out.push_str(&io::python_float_repr(v));
                    }
                }
                TumStyle::OrbSlam3 => {
                    let _ = write!(out, "{:.6}", p.timestamp);
                    for v in values {
                        let _ = write!(out, " {v:.9}");
                    }
                    out.push('\n');
                }
            }
        }
        out
    }

    /// Writes the file atomically in `style`.
    ///
    /// # Errors
    /// [`SchemaError::Write`].
    pub fn write(&self, path: &Path, style: TumStyle) -> Result<()> {
        io::write_atomic(path, self.to_text(style).as_bytes())
    }
}

/// The text of `frame-XXXXXX.slam.pose.txt` as the published `convert_SLAM_trajectory.py`
/// writes it with numpy's `savetxt(fmt='%.10f')`: four rows of four `%.10f` numbers separated by
/// spaces, each row ending in `\n`; the last row is `0 0 0 1` (what the published 4 x 4 product
/// gives exactly).
#[must_use]
pub fn slam_pose_txt(pose: &Pose) -> String {
    let mut out = String::with_capacity(200);
    let r = pose.rotation;
    for (row, t) in pose.translation.to_array().into_iter().enumerate() {
        let _ = writeln!(
            out,
            "{:.10} {:.10} {:.10} {t:.10}",
            r.x_axis[row], r.y_axis[row], r.z_axis[row]
        );
    }
    let _ = writeln!(out, "{:.10} {:.10} {:.10} {:.10}", 0.0, 0.0, 0.0, 1.0);
    out
}

/// Writes `frame-XXXXXX.slam.pose.txt` atomically (see [`slam_pose_txt`]).
///
/// # Errors
/// [`SchemaError::Write`].
pub fn write_slam_pose_txt(path: &Path, pose: &Pose) -> Result<()> {
    io::write_atomic(path, slam_pose_txt(pose).as_bytes())
}

/// The scene-specific values of an ORB-SLAM3 RGB-D camera settings file (`File.version: "1.0"`
/// layout); every other entry is fixed (docs/slam.md section 2.3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbSlamSettings {
    /// `Camera1.fx`.
    pub fx: f64,
    /// `Camera1.fy`.
    pub fy: f64,
    /// `Camera1.cx`.
    pub cx: f64,
    /// `Camera1.cy`.
    pub cy: f64,
    /// `Camera.width`.
    pub width: u32,
    /// `Camera.height`.
    pub height: u32,
    /// `Camera.fps` (ORB-SLAM3 reads an integer).
    pub fps: u32,
    /// `RGBD.DepthMapFactor`: depth image units per metre.
    pub depth_map_factor: f64,
}

/// The fixed entries, with the values of the published `ORBSLAM3_parameters.yaml`.
const ORBSLAM_FIXED: [(&str, &str); 17] = [
    ("Camera1.k1", "0.0"),
    ("Camera1.k2", "0.0"),
    ("Camera1.p1", "0.0"),
    ("Camera1.p2", "0.0"),
    ("Camera1.k3", "0.0"),
    ("Camera.RGB", "1"),
    ("Stereo.ThDepth", "40.0"),
    ("Stereo.b", "0.1"),
    ("ORBextractor.nFeatures", "1000"),
    ("ORBextractor.scaleFactor", "1.2"),
    ("ORBextractor.nLevels", "8"),
    ("ORBextractor.iniThFAST", "20"),
    ("ORBextractor.minThFAST", "7"),
    ("Viewer.KeyFrameSize", "0.05"),
    ("Viewer.CameraSize", "0.08"),
    ("Viewer.ViewpointY", "-0.7"),
    ("Viewer.ViewpointZ", "-1.8"),
];

/// Viewer entries ORB-SLAM3 reads when its viewer is on.
const ORBSLAM_VIEWER: [(&str, &str); 5] = [
    ("Viewer.KeyFrameLineWidth", "1.0"),
    ("Viewer.GraphLineWidth", "0.9"),
    ("Viewer.PointSize", "2.0"),
    ("Viewer.CameraLineWidth", "3.0"),
    ("Viewer.ViewpointX", "0.0"),
];

impl OrbSlamSettings {
    /// File name inside the scene folder.
    pub const FILE_NAME: &'static str = "orbslam3_settings.yaml";

    /// The YAML text (OpenCV `FileStorage` syntax, `%YAML:1.0` header).
    #[must_use]
    pub fn to_text(&self) -> String {
        let f = io::python_float_repr;
        let mut out = String::with_capacity(2048);
        out.push_str("%YAML:1.0\n\n");
        out.push_str("# ORB-SLAM3 RGB-D settings written by `replica-ssg slam export` from the\n");
        out.push_str("# sequence's _info.txt (see docs/slam.md section 2.3).\n");
        out.push_str("File.version: \"1.0\"\n\nCamera.type: \"PinHole\"\n\n");
        out.push_str("# Pinhole intrinsics in pixels; the renderer has no distortion.\n");
        let _ = writeln!(out, "Camera1.fx: {}", f(self.fx));
        let _ = writeln!(out, "Camera1.fy: {}", f(self.fy));
        let _ = writeln!(out, "Camera1.cx: {}", f(self.cx));
        let _ = writeln!(out, "Camera1.cy: {}\n", f(self.cy));
        for (key, value) in &ORBSLAM_FIXED[..5] {
            let _ = writeln!(out, "{key}: {value}");
        }
        let _ = writeln!(out, "\nCamera.width: {}", self.width);
        let _ = writeln!(out, "Camera.height: {}\n", self.height);
        out.push_str("# Frames per second of the association file's timestamps.\n");
        let _ = writeln!(out, "Camera.fps: {}\n", self.fps);
        out.push_str("# Colour order of the images (1: RGB).\n");
        let _ = writeln!(out, "Camera.RGB: {}\n", ORBSLAM_FIXED[5].1);
        out.push_str("# Close/far depth threshold (baseline times) and virtual baseline.\n");
        for (key, value) in &ORBSLAM_FIXED[6..8] {
            let _ = writeln!(out, "{key}: {value}");
        }
        out.push_str("\n# Depth image units per metre.\n");
        let _ = writeln!(out, "RGBD.DepthMapFactor: {}\n", f(self.depth_map_factor));
        out.push_str("# ORB features: count, pyramid scale and levels, FAST thresholds.\n");
        for (key, value) in &ORBSLAM_FIXED[8..13] {
            let _ = writeln!(out, "{key}: {value}");
        }
        out.push_str("\n# Viewer.\n");
        for (key, value) in ORBSLAM_FIXED[13..].iter().chain(&ORBSLAM_VIEWER) {
            let _ = writeln!(out, "{key}: {value}");
        }
        let _ = writeln!(out, "Viewer.ViewpointF: 500.0");
        out
    }

    /// Parses the scene-specific values from a settings file (`key: value` lines; comments,
    /// blank lines, the `%YAML` header and other keys are ignored); `path` is used in messages.
    ///
    /// # Errors
    /// [`SchemaError::TextLine`] for a bad value or a repeated key, [`SchemaError::Invalid`]
    /// for a missing key.
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        const KEYS: [&str; 8] = [
            "Camera1.fx",
            "Camera1.fy",
            "Camera1.cx",
            "Camera1.cy",
            "Camera.width",
            "Camera.height",
            "Camera.fps",
            "RGBD.DepthMapFactor",
        ];
        let mut values: [Option<(usize, &str)>; 8] = [None; 8];
        for (index, raw) in text.lines().enumerate() {
            let content = raw.split('#').next().unwrap_or("").trim();
            let Some((key, value)) = content.split_once(':') else {
                continue;
            };
            if let Some(slot) = KEYS.iter().position(|k| *k == key.trim()) {
                if values[slot].is_some() {
                    return Err(SchemaError::text_line(
                        index + 1,
                        &format!("{key} only once"),
                        raw,
                        path,
                    ));
                }
                values[slot] = Some((index + 1, value.trim()));
            }
        }
        let get =
            |slot: usize| values[slot].ok_or_else(|| SchemaError::missing_key(KEYS[slot], path));
        let float = |slot: usize| -> Result<f64> {
            let (line, value) = get(slot)?;
            parse_number(value, line, KEYS[slot], path)
        };
        let integer = |slot: usize| -> Result<u32> {
            let (line, value) = get(slot)?;
            value.parse().map_err(|_| {
                SchemaError::text_line(
                    line,
                    &format!("a non-negative integer ({})", KEYS[slot]),
                    value,
                    path,
                )
            })
        };
        Ok(Self {
            fx: float(0)?,
            fy: float(1)?,
            cx: float(2)?,
            cy: float(3)?,
            width: integer(4)?,
            height: integer(5)?,
            fps: integer(6)?,
            depth_map_factor: float(7)?,
        })
    }

    /// Reads the file.
    ///
    /// # Errors
    /// Read or parse errors naming the file and the line.
    pub fn read(path: &Path) -> Result<Self> {
        Self::parse(&io::read_text(path)?, path)
    }

    /// Writes the file atomically.
    ///
    /// # Errors
    /// [`SchemaError::Write`].
    pub fn write(&self, path: &Path) -> Result<()> {
        io::write_atomic(path, self.to_text().as_bytes())
    }
}

/// What `slam import` did with the frames ORB-SLAM3 lost (docs/slam.md section 5).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LostPolicy {
    /// A lost frame is an error (the published behaviour).
    Error,
    /// A lost frame gets no `slam.pose.txt`; `fross --slam-poses` does not fuse it.
    Skip,
    /// A lost frame gets the pose of the nearest tracked frame before it (after it, for frames
    /// before the first tracked one).
    Hold,
}

impl LostPolicy {
    /// The policy's name on the command line and in `slam_import.json`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Error => "error",
            Self::Skip => "skip",
            Self::Hold => "hold",
        }
    }

    fn from_name(name: &str) -> Option<Self> {
        [Self::Error, Self::Skip, Self::Hold]
            .into_iter()
            .find(|p| p.name() == name)
    }
}

/// `data/<scene>/slam_import.json`: the record of the last `slam import` of a scene.
#[derive(Clone, Debug, PartialEq)]
pub struct SlamImportRecord {
    /// The trajectory file that was imported.
    pub trajectory: String,
    /// The policy for lost frames.
    pub policy: LostPolicy,
    /// Frames of the sequence.
    pub frames: usize,
    /// The frames the trajectory has no pose for, ascending.
    pub lost: Vec<usize>,
}

impl SlamImportRecord {
    /// File name inside the scene folder.
    pub const FILE_NAME: &'static str = "slam_import.json";

    /// Parses the JSON text; `path` is used in messages.
    ///
    /// # Errors
    /// JSON syntax or shape errors naming the JSON path; [`SchemaError::Invalid`] for an unknown
    /// policy or a lost frame that is not below `frames` or not ascending.
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let value = io::parse_json(text, path)?;
        let parse = || -> Result<Self> {
            let root = JsonNode::root(&value, path);
            let policy_node = root.field("policy")?;
            let policy = LostPolicy::from_name(policy_node.str()?)
                .ok_or_else(|| policy_node.error("\"error\", \"skip\" or \"hold\""))?;
            let frames = root.field("frames")?.usize()?;
            let lost_node = root.field("lost")?;
            let mut lost = Vec::new();
            for element in lost_node.elements()? {
                let frame = element.usize()?;
                if frame >= frames || lost.last().is_some_and(|&last| last >= frame) {
                    return Err(element.invalid(format!(
                        "expected ascending frame indices below {frames}, found {frame}"
                    )));
                }
                lost.push(frame);
            }
            Ok(Self {
                trajectory: root.field("trajectory")?.str()?.to_owned(),
                policy,
                frames,
                lost,
            })
        };
        parse().map_err(|e| io::locate_error(e, text))
    }

    /// Reads the file.
    ///
    /// # Errors
    /// Read or parse errors naming the file and the place.
    pub fn read(path: &Path) -> Result<Self> {
        Self::parse(&io::read_text(path)?, path)
    }

    /// The JSON text (4-space indent, final newline).
    #[must_use]
    pub fn to_json_string(&self) -> String {
        let mut map = Map::new();
        map.insert("trajectory".into(), Value::from(self.trajectory.clone()));
        map.insert("policy".into(), Value::from(self.policy.name()));
        map.insert("frames".into(), Value::from(self.frames));
        map.insert(
            "lost".into(),
            Value::Array(self.lost.iter().map(|&f| Value::from(f)).collect()),
        );
        let mut text = io::to_python_json(&Value::Object(map), JsonStyle::Indent(4));
        text.push('\n');
        text
    }

    /// Writes the file atomically.
    ///
    /// # Errors
    /// [`SchemaError::Invalid`] for lost frames the reader would refuse (not ascending, or not
    /// below `frames`), [`SchemaError::Write`].
    pub fn write(&self, path: &Path) -> Result<()> {
        let text = self.to_json_string();
        // Only what the reader accepts is written.
        Self::parse(&text, path)?;
        io::write_atomic(path, text.as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn association_round_trips_and_finds_frames() {
        let path = Path::new("association.txt");
        let text = "0.000000 sequence/frame-000000.color.jpg 0.000000 sequence/frame-000000.depth.pgm\n\
                    0.033333 sequence/frame-000001.color.jpg 0.033333 sequence/frame-000001.depth.pgm";
        let a = Association::parse(text, path).unwrap();
        assert_eq!(a.lines.len(), 2);
        assert_eq!(a.lines[1].frame_index(), Some(1));
        assert_eq!(a.to_text(), text);
        let error = Association::parse("0.0 a.jpg 0.0\n", path).unwrap_err();
        assert!(
            error.to_string().contains("line 1: expected 4 fields"),
            "{error}"
        );
    }

    #[test]
    fn tum_styles() {
        let trajectory = TumTrajectory {
            poses: vec![TumPose {
                timestamp: 1.0 / 30.0,
                translation: DVec3::new(0.1, -2.0, 1e-5),
                rotation: DQuat::from_xyzw(0.0, 0.0, 0.0, 1.0),
            }],
        };
        // Python: f"{1/30} {0.1} {-2.0} {1e-05} {0.0} {0.0} {0.0} {1.0}".
        assert_eq!(
            trajectory.to_text(TumStyle::PublishedGroundTruth),
            "0.03333333333333333 0.1 -2.0 1e-05 0.0 0.0 0.0 1.0"
        );
        // C++ `fixed`, setprecision(6) then (9).
        let orb = trajectory.to_text(TumStyle::OrbSlam3);
        assert_eq!(
            orb,
            "0.033333 0.100000000 -2.000000000 0.000010000 0.000000000 0.000000000 0.000000000 1.000000000\n"
        );
        let back = TumTrajectory::parse(&orb, Path::new("t.txt")).unwrap();
        assert_eq!(back.poses[0].translation, DVec3::new(0.1, -2.0, 1e-5));
        let error = TumTrajectory::parse("# c\n0 1 2 3 4 5 6\n", Path::new("t.txt")).unwrap_err();
        assert!(
            error.to_string().starts_with("line 2: expected 8 numbers"),
            "{error}"
        );
    }

    #[test]
    fn settings_round_trip() {
        let settings = OrbSlamSettings {
            fx: 480.0,
            fy: 480.0,
            cx: 480.0,
            cy: 270.0,
            width: 960,
            height: 540,
            fps: 30,
            depth_map_factor: 1000.0,
        };
        let text = settings.to_text();
        assert!(text.contains("\nCamera1.fx: 480.0\n"));
        assert!(text.contains("\nCamera.fps: 30\n"));
        assert_eq!(
            OrbSlamSettings::parse(&text, Path::new("s.yaml")).unwrap(),
            settings
        );
        let error = OrbSlamSettings::parse("Camera1.fx: 1.0\n", Path::new("s.yaml")).unwrap_err();
        assert!(
            error.to_string().contains("missing key Camera1.fy"),
            "{error}"
        );
    }

    #[test]
    fn import_record_round_trips_and_checks_frames() {
        let record = SlamImportRecord {
            trajectory: "CameraTrajectory.txt".into(),
            policy: LostPolicy::Skip,
            frames: 10,
            lost: vec![3, 4],
        };
        let text = record.to_json_string();
        let path = Path::new("slam_import.json");
        assert_eq!(SlamImportRecord::parse(&text, path).unwrap(), record);
        let bad = text.replace("\"skip\"", "\"drop\"");
        let error = SlamImportRecord::parse(&bad, path).unwrap_err();
        assert!(error.to_string().contains("$.policy"), "{error}");
        let bad = text.replace("3,", "12,");
        assert!(SlamImportRecord::parse(&bad, path).is_err());
    }

    #[test]
    fn slam_pose_rows() {
        let text = slam_pose_txt(&Pose::IDENTITY);
        assert_eq!(
            text,
            "1.0000000000 0.0000000000 0.0000000000 0.0000000000\n\
             0.0000000000 1.0000000000 0.0000000000 0.0000000000\n\
             0.0000000000 0.0000000000 1.0000000000 0.0000000000\n\
             0.0000000000 0.0000000000 0.0000000000 1.0000000000\n"
        );
        let back = crate::sequence::parse_pose_txt(&text, Path::new("p")).unwrap();
        assert_eq!(back, Pose::IDENTITY);
    }
}
