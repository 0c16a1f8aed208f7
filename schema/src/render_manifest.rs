//! The render manifest of a sequence folder (`data/<scene>/sequence/`), beside `_info.txt`:
//! `_render.json`, every setting that changes the rendered bytes, and `_frames.jsonl`, one line
//! per completed frame with the size of each of its files. Neither file is part of the published
//! layout; readers of the published files ignore them. Documented in docs/replicassg-formats.md
//! section "Render manifest".
//!
//! `_render.json` (compact JSON, one object, fields in this order):
//!
//! ```text
//! {"format": "replica-ssg-render-manifest", "version": 1, "toolkit_version": "0.1.0",
//!  "width": 960, "height": 540, "hfov": 90.0, "fps": 60.0, "seconds": 60.0,
//!  "num_frames": 3599, "color": "ptex", "jitter": true,
//!  "trajectory_hash": "fnv1a64:0123456789abcdef", "renderer": "cpu"}
//! ```
//!
//! `renderer` ([`RENDERER_CPU`] or [`RENDERER_GPU`]) names who drew the frames: the two differ on
//! a few silhouette pixels, so it is a byte-changing setting like the others. It is absent in
//! manifests written before it was recorded and in those of `--poses-only` runs (no image drawn):
//! [`RenderSettings::renderer`] is then `None`, "unknown".
//!
//! `_frames.jsonl`: lines `{"frame": 12, "files": {"color.jpg": 81234, ...}, "crc32":
//! {"color.jpg": 3735928559, ...}}` (sizes in bytes, CRC-32 checksums) appended as frames
//! complete (one `write` of a whole line under the file's advisory lock, so concurrent shards
//! of one sequence never interleave inside a line, also on NFS, where `O_APPEND` alone is not
//! atomic across hosts); a later line for the same frame replaces an earlier one, and a last
//! line cut short by a kill is ignored.

use std::collections::BTreeMap;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Result, SchemaError};
use crate::io;

/// The value of the `format` field.
pub const FORMAT: &str = "replica-ssg-render-manifest";

/// The version written and read.
pub const VERSION: u32 = 1;

/// Every setting of a render that changes its output bytes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RenderSettings {
    /// Always [`FORMAT`].
    pub format: String,
    /// [`VERSION`].
    pub version: u32,
    /// The toolkit version that rendered (`CARGO_PKG_VERSION`).
    pub toolkit_version: String,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Horizontal field of view, degrees.
    pub hfov: f64,
    /// Frames per second of the frame budget.
    pub fps: f64,
    /// Sequence length, seconds.
    pub seconds: f64,
    /// Frames of the sequence.
    pub num_frames: usize,
    /// The colour source actually used: `"ptex"` or `"vertex"`.
    pub color: String,
    /// Whether the Perlin jitter is on.
    pub jitter: bool,
    /// A hash of the keyframes the path was built from ([`trajectory_hash`]).
    pub trajectory_hash: String,
    /// Who drew the frames: [`RENDERER_CPU`] or [`RENDERER_GPU`]; `None` when unknown (a
    /// manifest of an older toolkit, or of a `--poses-only` run, which draws nothing).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub renderer: Option<String>,
}

/// [`RenderSettings::renderer`] of frames drawn by the CPU rasteriser (`renderer::raster`).
pub const RENDERER_CPU: &str = "cpu";
/// [`RenderSettings::renderer`] of frames drawn by the GPU path (wgpu).
pub const RENDERER_GPU: &str = "gpu";

impl RenderSettings {
    /// File name inside `sequence/`.
    pub const FILE_NAME: &'static str = "_render.json";

    /// The names of the settings that differ between `self` and `other` (empty when equal).
    #[must_use]
    pub fn differences(&self, other: &Self) -> Vec<&'static str> {
        let mut out = Vec::new();
        let mut check = |name: &'static str, same: bool| {
            if !same {
                out.push(name);
            }
        };
        check(
            "toolkit_version",
            self.toolkit_version == other.toolkit_version,
        );
        check("width", self.width == other.width);
        check("height", self.height == other.height);
        check("hfov", self.hfov.to_bits() == other.hfov.to_bits());
        check("fps", self.fps.to_bits() == other.fps.to_bits());
        check("seconds", self.seconds.to_bits() == other.seconds.to_bits());
        check("num_frames", self.num_frames == other.num_frames);
        check("color", self.color == other.color);
        check("jitter", self.jitter == other.jitter);
        check(
            "trajectory_hash",
            self.trajectory_hash == other.trajectory_hash,
        );
        check("renderer", self.renderer == other.renderer);
        out
    }

    /// Parses the file's text; `path` is used in messages.
    ///
    /// # Errors
    /// [`SchemaError::JsonSyntax`] / [`SchemaError::JsonShape`] for text that is not a manifest,
    /// [`SchemaError::Invalid`] for another format, version or a non-finite number.
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let settings: Self = serde_json::from_str(text).map_err(|e| SchemaError::JsonSyntax {
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
            path: path.to_path_buf(),
        })?;
        settings.check(path)?;
        Ok(settings)
    }

    fn check(&self, path: &Path) -> Result<()> {
        let invalid = |place: &str, message: String| SchemaError::Invalid {
            place: place.to_owned(),
            line_column: None,
            message,
            path: path.to_path_buf(),
        };
        if self.format != FORMAT {
            return Err(invalid("$.format", format!("expected {FORMAT:?}")));
        }
        if self.version != VERSION {
            return Err(invalid(
                "$.version",
                format!("expected version {VERSION}, found {}", self.version),
            ));
        }
        if let Some(renderer) = &self.renderer
            && renderer != RENDERER_CPU
            && renderer != RENDERER_GPU
        {
            return Err(invalid(
                "$.renderer",
                format!("expected {RENDERER_CPU:?} or {RENDERER_GPU:?}, found {renderer:?}"),
            ));
        }
        for (place, value) in [
            ("$.hfov", self.hfov),
            ("$.fps", self.fps),
            ("$.seconds", self.seconds),
        ] {
            if !value.is_finite() {
                return Err(invalid(place, "expected a finite number".to_owned()));
            }
        }
        Ok(())
    }

    /// Reads the file; `Ok(None)` when it does not exist.
    ///
    /// # Errors
    /// Read or parse errors naming the file.
    pub fn read_if_exists(path: &Path) -> Result<Option<Self>> {
        if !path.exists() {
            return Ok(None);
        }
        Self::parse(&io::read_text(path)?, path).map(Some)
    }

    /// The file's text (compact JSON and a newline).
    #[must_use]
    pub fn to_text(&self) -> String {
        let mut text = serde_json::to_string(self).unwrap_or_default();
        text.push('\n');
        text
    }

    /// Writes the file atomically.
    ///
    /// # Errors
    /// [`SchemaError::Invalid`] for a non-finite number (the reader would refuse it),
    /// [`SchemaError::Write`].
    pub fn write(&self, path: &Path) -> Result<()> {
        self.check(path)?;
        io::write_atomic(path, self.to_text().as_bytes())
    }
}

/// A hash of a camera path's keyframes (translations and `[w, x, y, z]` rotations, the bits of
/// every `f64` in order): FNV-1a 64, written `fnv1a64:<16 hex digits>`. Not cryptographic; it
/// tells whether the keyframes changed between two runs.
#[must_use]
pub fn trajectory_hash(keyframes: &[([f64; 3], [f64; 4])]) -> String {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for (translation, rotation) in keyframes {
        for value in translation.iter().chain(rotation) {
            for byte in value.to_bits().to_le_bytes() {
                hash ^= u64::from(byte);
                hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
    }
    format!("fnv1a64:{hash:016x}")
}

/// One completed frame: the size in bytes of each of its files, by suffix (`color.jpg`, ...),
/// and their CRC-32 checksums.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FrameRecord {
    /// Frame index.
    pub frame: usize,
    /// File suffix (after `frame-XXXXXX.`) to size in bytes.
    pub files: BTreeMap<String, u64>,
    /// File suffix to the CRC-32 (IEEE, as zlib's `crc32`) of the file's bytes; empty in the
    /// records of toolkits that did not write it (the field is then left out of the line).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub crc32: BTreeMap<String, u32>,
}

/// The records of `_frames.jsonl`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FrameLog {
    /// The last record of each frame.
    pub frames: BTreeMap<usize, FrameRecord>,
}

impl FrameLog {
    /// File name inside `sequence/`.
    pub const FILE_NAME: &'static str = "_frames.jsonl";

    /// Parses the log. A line that does not parse is skipped (a run killed while appending
    /// leaves at most its last line cut short; a frame without a whole record is simply not
    /// complete, and is rendered again). Returns the log and the number of lines skipped.
    #[must_use]
    pub fn parse(text: &str) -> (Self, usize) {
        let mut log = Self::default();
        let mut skipped = 0;
        for line in text.lines().filter(|l| !l.trim().is_empty()) {
            match serde_json::from_str::<FrameRecord>(line) {
                Ok(record) => {
                    log.frames.insert(record.frame, record);
                }
                Err(_) => skipped += 1,
            }
        }
        (log, skipped)
    }

    /// Reads the log; an empty log when the file does not exist.
    ///
    /// # Errors
    /// [`SchemaError::Read`] for a file that exists but cannot be read.
    pub fn read(path: &Path) -> Result<(Self, usize)> {
        if !path.exists() {
            return Ok((Self::default(), 0));
        }
        // Not UTF-8 only if damaged: lossy conversion keeps the whole lines.
        let bytes = io::read_bytes(path)?;
        Ok(Self::parse(&String::from_utf8_lossy(&bytes)))
    }

    /// Appends one record as one whole line (`O_APPEND`, one `write` call), holding the file's
    /// exclusive advisory lock meanwhile: `O_APPEND` alone is atomic on a local file system but
    /// not across the hosts of an NFS mount, whose client appends at the end it last saw; taking
    /// the lock makes it revalidate the size first, and releasing it flushes the line.
    ///
    /// # Errors
    /// [`SchemaError::Write`] (also when the file system refuses the lock).
    pub fn append(path: &Path, record: &FrameRecord) -> Result<()> {
        let write_error = |source| SchemaError::Write {
            path: path.to_path_buf(),
            source,
        };
        let mut line = serde_json::to_string(record).unwrap_or_default();
        line.push('\n');
        let mut file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(write_error)?;
        file.lock().map_err(write_error)?;
        file.write_all(line.as_bytes()).map_err(write_error)?;
        file.flush().map_err(write_error)
    }

    /// Whether `frame` has a record whose every file exists in `dir` with the recorded size.
    #[must_use]
    pub fn is_whole(&self, dir: &Path, frame: usize, file_name: impl Fn(&str) -> PathBuf) -> bool {
        let Some(record) = self.frames.get(&frame) else {
            return false;
        };
        record.files.iter().all(|(suffix, &size)| {
            std::fs::metadata(dir.join(file_name(suffix))).is_ok_and(|m| m.len() == size)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> RenderSettings {
        RenderSettings {
            format: FORMAT.into(),
            version: VERSION,
            toolkit_version: "0.1.0".into(),
            width: 960,
            height: 540,
            hfov: 90.0,
            fps: 60.0,
            seconds: 60.0,
            num_frames: 3599,
            color: "ptex".into(),
            jitter: true,
            trajectory_hash: trajectory_hash(&[([0.0, 1.5, 0.0], [1.0, 0.0, 0.0, 0.0])]),
            renderer: Some(RENDERER_CPU.into()),
        }
    }

    #[test]
    fn settings_round_trip_and_differences_are_named() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join(RenderSettings::FILE_NAME);
        let s = settings();
        s.write(&path).expect("write");
        assert_eq!(
            RenderSettings::read_if_exists(&path).expect("read"),
            Some(s.clone())
        );
        let mut other = s.clone();
        other.width = 480;
        other.jitter = false;
        other.renderer = Some(RENDERER_GPU.into());
        assert_eq!(s.differences(&other), ["width", "jitter", "renderer"]);
        other.hfov = f64::NAN;
        assert!(
            other.write(&path).is_err(),
            "a NaN is refused by the writer"
        );
        std::fs::write(&path, "{\"format\": 1}").expect("write");
        let message = RenderSettings::read_if_exists(&path)
            .expect_err("bad")
            .to_string();
        assert!(message.contains("_render.json"), "{message}");
    }

    #[test]
    fn a_manifest_without_the_renderer_reads_as_unknown() {
        // The text an older toolkit wrote: every field but `renderer`.
        let mut old = settings();
        old.renderer = None;
        let text = old.to_text();
        assert!(!text.contains("renderer"), "{text}");
        let path = Path::new("_render.json");
        assert_eq!(RenderSettings::parse(&text, path).expect("parses"), old);
        assert_eq!(
            RenderSettings::parse(&settings().to_text(), path).expect("parses"),
            settings()
        );
        let other = text.replace("}\n", ",\"renderer\":\"vulkan\"}\n");
        let message = RenderSettings::parse(&other, path)
            .expect_err("unknown renderer")
            .to_string();
        assert!(message.contains("renderer"), "{message}");
    }

    #[test]
    fn the_log_keeps_the_last_record_and_skips_a_cut_line() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join(FrameLog::FILE_NAME);
        let record = |frame, size| FrameRecord {
            frame,
            files: [("pose.txt".to_owned(), size)].into_iter().collect(),
            crc32: BTreeMap::new(),
        };
        FrameLog::append(&path, &record(3, 10)).expect("append");
        FrameLog::append(&path, &record(4, 11)).expect("append");
        FrameLog::append(&path, &record(3, 12)).expect("append");
        let mut text = std::fs::read_to_string(&path).expect("read");
        text.push_str("{\"frame\": 5, \"fil");
        std::fs::write(&path, text).expect("write");
        let (log, skipped) = FrameLog::read(&path).expect("read");
        assert_eq!(skipped, 1);
        assert_eq!(log.frames.len(), 2);
        assert_eq!(log.frames[&3], record(3, 12));
        std::fs::write(dir.path().join("frame-3.pose.txt"), [0; 12]).expect("write");
        let name = |frame: usize| move |s: &str| PathBuf::from(format!("frame-{frame}.{s}"));
        assert!(log.is_whole(dir.path(), 3, name(3)));
        std::fs::write(dir.path().join("frame-3.pose.txt"), [0; 5]).expect("truncate");
        assert!(
            !log.is_whole(dir.path(), 3, name(3)),
            "a short file is not whole"
        );
        assert!(
            !log.is_whole(dir.path(), 5, name(5)),
            "a cut record is no record"
        );
    }

    #[test]
    fn the_hash_changes_with_any_keyframe_value() {
        let a = trajectory_hash(&[([0.0, 1.5, 0.0], [1.0, 0.0, 0.0, 0.0])]);
        let b = trajectory_hash(&[([0.0, 1.5, 0.0], [1.0, 0.0, 0.0, 1e-12])]);
        assert_ne!(a, b);
        assert!(a.starts_with("fnv1a64:") && a.len() == 8 + 16);
    }
}
