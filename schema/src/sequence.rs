//! The files of a rendered sequence (`data/<scene>/sequence/`, 3RScan style): `_info.txt`,
//! `frame-XXXXXX.pose.txt`, `frame-XXXXXX.bb.txt` and the 16-bit PGM depth
//! `frame-XXXXXX.depth.pgm` (docs/replica-format.md sections 5.3 to 5.5 and 6.5).

use std::fmt::Write as _;
use std::path::Path;

use glam::{DMat3, DVec3};

use crate::camera::{Intrinsics, Pose};
use crate::error::{Result, SchemaError};
use crate::io;
use crate::objects::InstanceId;

/// The keys of `_info.txt`, in the order the published script writes them.
const INFO_KEYS: [&str; 10] = [
    "m_colorWidth",
    "m_colorHeight",
    "m_depthWidth",
    "m_depthHeight",
    "m_depthShift",
    "m_calibrationColorIntrinsic",
    "m_calibrationColorExtrinsic",
    "m_calibrationDepthIntrinsic",
    "m_calibrationDepthExtrinsic",
    "m_frames.size",
];

/// The largest width or height of a sequence image (`_info.txt`, depth PGM, instance PNG) the
/// toolkit reads or renders: 16384 pixels, the largest texture side wgpu guarantees. A larger
/// size in a file is an error naming the file and this limit (so that a corrupt header never
/// drives a huge allocation).
pub const MAX_IMAGE_SIDE: u32 = 16384;

/// Identity 4 x 4, row-major.
const IDENTITY_4X4: [f64; 16] = [
    1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
];

/// The contents of `_info.txt`.
#[derive(Clone, Debug, PartialEq)]
pub struct SequenceInfo {
    /// Colour camera (`m_colorWidth`, `m_colorHeight`, `m_calibrationColorIntrinsic`).
    pub color: Intrinsics,
    /// Depth camera (`m_depthWidth`, `m_depthHeight`, `m_calibrationDepthIntrinsic`).
    pub depth: Intrinsics,
    /// `m_depthShift`: depth units per metre (1000: millimetres).
    pub depth_shift: u32,
    /// `m_calibrationColorExtrinsic`, a row-major 4 x 4 (identity).
    pub color_extrinsic: [f64; 16],
    /// `m_calibrationDepthExtrinsic`, a row-major 4 x 4 (identity).
    pub depth_extrinsic: [f64; 16],
    /// `m_frames.size`: number of frames.
    pub num_frames: usize,
}

impl SequenceInfo {
    /// File name inside `sequence/`.
    pub const FILE_NAME: &'static str = "_info.txt";

    /// What ReplicaSSG writes: the same camera for colour and depth, `m_depthShift = 1000`,
    /// identity extrinsics.
    #[must_use]
    pub fn new(intrinsics: Intrinsics, num_frames: usize) -> Self {
        Self {
            color: intrinsics,
            depth: intrinsics,
            depth_shift: 1000,
            color_extrinsic: IDENTITY_4X4,
            depth_extrinsic: IDENTITY_4X4,
            num_frames,
        }
    }

    /// Parses the text; `path` is used in messages. Lines are `key = value`; keys other than the
    /// ten ReplicaSSG writes are ignored, blank lines are skipped.
    ///
    /// # Errors
    /// [`SchemaError::TextLine`] naming the line for a malformed line, a bad number, a duplicate
    /// key or an intrinsic matrix not of the form `fx 0 cx 0 0 fy cy 0 0 0 1 0 0 0 0 1`;
    /// [`SchemaError::Invalid`] for a missing key.
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let mut values: [Option<(usize, &str)>; 10] = [None; 10];
        for (index, raw) in text.lines().enumerate() {
            let line = index + 1;
            let trimmed = raw.trim();
            if trimmed.is_empty() {
                continue;
            }
            let Some((key, value)) = trimmed.split_once('=') else {
                return Err(SchemaError::text_line(
                    line,
                    "a line `key = value`",
                    raw,
                    path,
                ));
            };
            let key = key.trim();
            if let Some(slot) = INFO_KEYS.iter().position(|known| *known == key) {
                if let Some((first, _)) = values[slot] {
                    return Err(SchemaError::text_line(
                        line,
                        &format!("{key} only once (first on line {first})"),
                        raw,
                        path,
                    ));
                }
                values[slot] = Some((line, value.trim()));
            }
        }
        let get = |slot: usize| -> Result<(usize, &str)> {
            values[slot].ok_or_else(|| SchemaError::missing_key(INFO_KEYS[slot], path))
        };
        let integer = |slot: usize| -> Result<u32> {
            let (line, value) = get(slot)?;
            value.parse().map_err(|_| {
                SchemaError::text_line(
                    line,
                    &format!("a non-negative integer for {}", INFO_KEYS[slot]),
                    value,
                    path,
                )
            })
        };
        let matrix = |slot: usize| -> Result<(usize, [f64; 16])> {
            let (line, value) = get(slot)?;
            let mut out = [0.0; 16];
            let mut count = 0;
            for word in value.split_ascii_whitespace() {
                let parsed: f64 = word
                    .parse()
                    .ok()
                    .filter(|v: &f64| v.is_finite())
                    .ok_or_else(|| {
                        SchemaError::text_line(
                            line,
                            &format!("a finite number in {}", INFO_KEYS[slot]),
                            word,
                            path,
                        )
                    })?;
                if let Some(cell) = out.get_mut(count) {
                    *cell = parsed;
                }
                count += 1;
            }
            if count != 16 {
                return Err(SchemaError::text_line(
                    line,
                    &format!("16 numbers (a row-major 4x4) for {}", INFO_KEYS[slot]),
                    value,
                    path,
                ));
            }
            Ok((line, out))
        };
        let intrinsics = |width: u32, height: u32, slot: usize| -> Result<Intrinsics> {
            let (line, m) = matrix(slot)?;
            let pattern_ok = [1, 3, 4, 7, 8, 9, 11, 12, 13, 14]
                .iter()
                .all(|&i| m[i] == 0.0)
                && m[10] == 1.0
                && m[15] == 1.0;
            if !pattern_ok || m[0] <= 0.0 || m[5] <= 0.0 {
                return Err(SchemaError::text_line(
                    line,
                    "an intrinsic `fx 0 cx 0 0 fy cy 0 0 0 1 0 0 0 0 1` with fx, fy > 0",
                    get(slot)?.1,
                    path,
                ));
            }
            Ok(Intrinsics {
                width,
                height,
                fx: m[0],
                fy: m[5],
                cx: m[2],
                cy: m[6],
            })
        };
        let side = |slot: usize| -> Result<u32> {
            let value = integer(slot)?;
            if value == 0 || value > MAX_IMAGE_SIDE {
                let (line, text) = get(slot)?;
                return Err(SchemaError::text_line(
                    line,
                    &format!(
                        "{} in 1..={MAX_IMAGE_SIDE} pixels (the image size limit)",
                        INFO_KEYS[slot]
                    ),
                    text,
                    path,
                ));
            }
            Ok(value)
        };
        let color = intrinsics(side(0)?, side(1)?, 5)?;
        let depth = intrinsics(side(2)?, side(3)?, 7)?;
        let (frames_line, frames_text) = get(9)?;
        let num_frames = frames_text.parse().map_err(|_| {
            SchemaError::text_line(
                frames_line,
                "a non-negative integer for m_frames.size",
                frames_text,
                path,
            )
        })?;
        Ok(Self {
            color,
            depth,
            depth_shift: integer(4)?,
            color_extrinsic: matrix(6)?.1,
            depth_extrinsic: matrix(8)?.1,
            num_frames,
        })
    }

    /// Reads the file.
    ///
    /// # Errors
    /// Read or parse errors naming the file and the line.
    pub fn read(path: &Path) -> Result<Self> {
        Self::parse(&io::read_text(path)?, path)
    }

    /// The file's text, exactly as the published `extract_path.py` writes it: the intrinsic
    /// entries `fx`, `cx`, `fy`, `cy` are Python floats (`480.0`), the fixed entries integers.
    #[must_use]
    pub fn to_text(&self) -> String {
        let mut out = String::with_capacity(512);
        let _ = writeln!(out, "m_colorWidth = {}", self.color.width);
        let _ = writeln!(out, "m_colorHeight = {}", self.color.height);
        let _ = writeln!(out, "m_depthWidth = {}", self.depth.width);
        let _ = writeln!(out, "m_depthHeight = {}", self.depth.height);
        let _ = writeln!(out, "m_depthShift = {}", self.depth_shift);
        let _ = writeln!(
            out,
            "m_calibrationColorIntrinsic = {}",
            intrinsic_text(&self.color)
        );
        let _ = writeln!(
            out,
            "m_calibrationColorExtrinsic = {}",
            matrix_text(&self.color_extrinsic)
        );
        let _ = writeln!(
            out,
            "m_calibrationDepthIntrinsic = {}",
            intrinsic_text(&self.depth)
        );
        let _ = writeln!(
            out,
            "m_calibrationDepthExtrinsic = {}",
            matrix_text(&self.depth_extrinsic)
        );
        let _ = writeln!(out, "m_frames.size = {}", self.num_frames);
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

fn intrinsic_text(intrinsics: &Intrinsics) -> String {
    format!(
        "{} 0 {} 0 0 {} {} 0 0 0 1 0 0 0 0 1",
        io::python_float_repr(intrinsics.fx),
        io::python_float_repr(intrinsics.cx),
        io::python_float_repr(intrinsics.fy),
        io::python_float_repr(intrinsics.cy)
    )
}

/// Integral entries as integers (`1 0 0 0 ...`), others as Python floats.
fn matrix_text(matrix: &[f64; 16]) -> String {
    let mut out = String::with_capacity(64);
    for (index, &value) in matrix.iter().enumerate() {
        if index > 0 {
            out.push(' ');
        }
        out.push_str(&integer_or_repr(value));
    }
    out
}

fn integer_or_repr(value: f64) -> String {
    if value.fract() == 0.0 && value.abs() < 1e15 {
        // Integral and small: exact as an i64; print like Python's int (`-0.0` becomes `0`).
        #[expect(
            clippy::cast_possible_truncation,
            reason = "value is integral and below 1e15"
        )]
        let integer = value as i64;
        integer.to_string()
    } else {
        io::python_float_repr(value)
    }
}

/// Parses exactly `N` whitespace-separated numbers of line `line`.
fn numbers<const N: usize>(text: &str, line: usize, what: &str, path: &Path) -> Result<[f64; N]> {
    let mut out = [0.0; N];
    let mut count = 0;
    for word in text.split_ascii_whitespace() {
        let value: f64 = word
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| {
                SchemaError::text_line(line, &format!("a finite number in {what}"), word, path)
            })?;
        if let Some(cell) = out.get_mut(count) {
            *cell = value;
        }
        count += 1;
    }
    if count != N {
        return Err(SchemaError::text_line(
            line,
            &format!("{N} numbers ({what})"),
            text,
            path,
        ));
    }
    Ok(out)
}

/// Parses `frame-XXXXXX.pose.txt`: 4 lines of 4 numbers, the camera-to-world matrix (Replica
/// world, OpenCV camera); `path` is used in messages.
///
/// # Errors
/// [`SchemaError::TextLine`] for a line without 4 numbers, a last row other than `0 0 0 1`,
/// or a number of lines other than 4.
pub fn parse_pose_txt(text: &str, path: &Path) -> Result<Pose> {
    let mut rows = [[0.0; 4]; 4];
    let mut count = 0;
    for (index, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        if count == 4 {
            return Err(SchemaError::text_line(
                index + 1,
                "only 4 lines",
                line,
                path,
            ));
        }
        rows[count] = numbers::<4>(line, index + 1, "a row of the 4x4 pose", path)?;
        count += 1;
        if count == 4 && rows[3] != [0.0, 0.0, 0.0, 1.0] {
            return Err(SchemaError::text_line(
                index + 1,
                "the last row `0 0 0 1`",
                line,
                path,
            ));
        }
    }
    if count != 4 {
        return Err(SchemaError::text_line(
            text.lines().count() + 1,
            "4 lines of 4 numbers",
            "end of file",
            path,
        ));
    }
    let rotation = DMat3::from_cols(
        DVec3::new(rows[0][0], rows[1][0], rows[2][0]),
        DVec3::new(rows[0][1], rows[1][1], rows[2][1]),
        DVec3::new(rows[0][2], rows[1][2], rows[2][2]),
    );
    Ok(Pose {
        rotation,
        translation: DVec3::new(rows[0][3], rows[1][3], rows[2][3]),
    })
}

/// Reads `frame-XXXXXX.pose.txt`.
///
/// # Errors
/// Read or parse errors naming the file and the line.
pub fn read_pose_txt(path: &Path) -> Result<Pose> {
    parse_pose_txt(&io::read_text(path)?, path)
}

/// The text of `frame-XXXXXX.pose.txt` as the published chain writes it: each value rounded to
/// `f32` (the chain runs in float32), widened back and printed as Python's `repr` of that double
/// (`-0.5351434350013733`); the last line is `0 0 0 1`.
#[must_use]
pub fn pose_txt(pose: &Pose) -> String {
    let mut out = String::with_capacity(320);
    let rotation = pose.rotation;
    for (row, translation) in pose.translation.to_array().into_iter().enumerate() {
        let values = [
            rotation.x_axis[row],
            rotation.y_axis[row],
            rotation.z_axis[row],
            translation,
        ];
        for (index, value) in values.into_iter().enumerate() {
            if index > 0 {
                out.push(' ');
            }
            #[expect(
                clippy::cast_possible_truncation,
                reason = "the published chain stores poses as float32"
            )]
            let single = value as f32;
            out.push_str(&io::python_float_repr(f64::from(single)));
        }
        out.push('\n');
    }
    out.push_str("0 0 0 1\n");
    out
}

/// Whether [`pose_txt`] writes finite numbers for `pose` (every value finite in float32, the
/// precision `pose.txt` keeps): what its reader, [`parse_pose_txt`], accepts.
#[must_use]
pub fn pose_is_writable(pose: &Pose) -> bool {
    #[expect(
        clippy::cast_possible_truncation,
        reason = "the test is exactly whether the float32 value is finite"
    )]
    pose.rotation
        .to_cols_array()
        .into_iter()
        .chain(pose.translation.to_array())
        .all(|v| (v as f32).is_finite())
}

/// Writes `frame-XXXXXX.pose.txt` atomically (see [`pose_txt`]).
///
/// # Errors
/// [`SchemaError::Invalid`] for a pose that is not [`pose_is_writable`];
/// [`SchemaError::Write`].
pub fn write_pose_txt(path: &Path, pose: &Pose) -> Result<()> {
    if !pose_is_writable(pose) {
        return Err(SchemaError::Invalid {
            place: "the pose".to_owned(),
            line_column: None,
            message: "expected finite float32 values (the reader refuses nan and inf)".to_owned(),
            path: path.to_path_buf(),
        });
    }
    io::write_atomic(path, pose_txt(pose).as_bytes())
}

/// One line of `frame-XXXXXX.bb.txt`: the inclusive pixel extremes of an instance's pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct InstanceBox {
    /// Instance id (0 included: void pixels).
    pub id: InstanceId,
    /// Minimum column.
    pub x1: u32,
    /// Minimum row.
    pub y1: u32,
    /// Maximum column (inclusive).
    pub x2: u32,
    /// Maximum row (inclusive).
    pub y2: u32,
}

impl InstanceBox {
    /// The box of instance `id` from column `x1` to `x2` and row `y1` to `y2`, inclusive.
    #[must_use]
    pub const fn new(id: u32, x1: u32, y1: u32, x2: u32, y2: u32) -> Self {
        Self {
            id: InstanceId(id),
            x1,
            y1,
            x2,
            y2,
        }
    }
}

/// Parses `frame-XXXXXX.bb.txt`: lines `id x1 y1 x2 y2`; `path` is used in messages.
///
/// # Errors
/// [`SchemaError::TextLine`] naming the line for a line without 5 non-negative integers or with
/// `x1 > x2` or `y1 > y2`.
pub fn parse_boxes(text: &str, path: &Path) -> Result<Vec<InstanceBox>> {
    let mut boxes = Vec::new();
    for (index, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let mut values = [0_u32; 5];
        let mut count = 0;
        for word in line.split_ascii_whitespace() {
            let value: u32 = word.parse().map_err(|_| {
                SchemaError::text_line(
                    index + 1,
                    "a non-negative integer in `id x1 y1 x2 y2`",
                    word,
                    path,
                )
            })?;
            if let Some(cell) = values.get_mut(count) {
                *cell = value;
            }
            count += 1;
        }
        let [id, x1, y1, x2, y2] = values;
        if count != 5 {
            return Err(SchemaError::text_line(
                index + 1,
                "5 integers `id x1 y1 x2 y2`",
                line,
                path,
            ));
        }
        if x1 > x2 || y1 > y2 {
            return Err(SchemaError::text_line(
                index + 1,
                "x1 <= x2 and y1 <= y2",
                line,
                path,
            ));
        }
        boxes.push(InstanceBox::new(id, x1, y1, x2, y2));
    }
    Ok(boxes)
}

/// Reads `frame-XXXXXX.bb.txt`.
///
/// # Errors
/// Read or parse errors naming the file and the line.
pub fn read_boxes(path: &Path) -> Result<Vec<InstanceBox>> {
    parse_boxes(&io::read_text(path)?, path)
}

/// The text of `frame-XXXXXX.bb.txt`: one line `id x1 y1 x2 y2\n` per box, in the given order
/// (the published script writes ascending ids).
#[must_use]
pub fn boxes_text(boxes: &[InstanceBox]) -> String {
    let mut out = String::with_capacity(boxes.len() * 20);
    for b in boxes {
        let _ = writeln!(out, "{} {} {} {} {}", b.id, b.x1, b.y1, b.x2, b.y2);
    }
    out
}

/// Writes `frame-XXXXXX.bb.txt` atomically.
///
/// # Errors
/// [`SchemaError::Write`].
pub fn write_boxes(path: &Path, boxes: &[InstanceBox]) -> Result<()> {
    io::write_atomic(path, boxes_text(boxes).as_bytes())
}

/// Depth units to metres: `value / depth_shift` (a shift of 0 counts as 1).
fn meters_of_units(value: u16, depth_shift: u32) -> f64 {
    f64::from(value) / f64::from(depth_shift.max(1))
}

/// A 16-bit depth image, row 0 at the top, in depth units (millimetres when
/// `m_depthShift = 1000`); 0 where nothing was hit.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DepthImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height` samples, row-major.
    pub depth_mm: Vec<u16>,
}

impl DepthImage {
    /// The sample at column `x`, row `y`.
    #[must_use]
    pub fn get(&self, x: u32, y: u32) -> Option<u16> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let index = usize::try_from(u64::from(y) * u64::from(self.width) + u64::from(x)).ok()?;
        self.depth_mm.get(index).copied()
    }

    /// Depth in metres at a pixel: `value / depth_shift`, 0 where nothing was hit.
    #[must_use]
    pub fn depth_meters(&self, x: u32, y: u32, depth_shift: u32) -> Option<f64> {
        self.get(x, y)
            .map(|value| meters_of_units(value, depth_shift))
    }

    /// Encodes a row-major image of depths in metres (0 where nothing was hit) as the published
    /// renderer writes `depth.pgm`: `depth * depth_shift` in float32, truncated toward zero
    /// (numpy's `astype(int32)`), clamped to `0..=65535` as Pillow does for mode `I` (NaN and
    /// negative depths become 0). `depth_shift` is the `m_depthShift` of the sequence's
    /// [`SequenceInfo`].
    #[must_use]
    pub fn from_meters(width: u32, height: u32, depth_meters: &[f32], depth_shift: u32) -> Self {
        // The published renderer multiplies in float32; shifts are small integers.
        let shift = depth_shift as f32;
        let depth_mm = depth_meters
            .iter()
            .map(|&d| {
                // `as i32` truncates toward zero and maps NaN to 0.
                let units = (d * shift) as i32;
                u16::try_from(units.clamp(0, i32::from(u16::MAX))).unwrap_or(u16::MAX)
            })
            .collect();
        Self {
            width,
            height,
            depth_mm,
        }
    }

    /// Every sample in metres (`value / depth_shift`, 0 where nothing was hit), row-major, into
    /// `out` (cleared first, so a caller can reuse it frame after frame).
    pub fn meters_into(&self, depth_shift: u32, out: &mut Vec<f64>) {
        out.clear();
        out.extend(
            self.depth_mm
                .iter()
                .map(|&value| meters_of_units(value, depth_shift)),
        );
    }

    /// Parses a binary PGM (P5) with maxval 65535 (big-endian samples), as Pillow writes mode
    /// `I` images; comments in the header are accepted; `path` is used in messages.
    ///
    /// # Errors
    /// [`SchemaError::Binary`] naming the byte offset for a wrong magic, a bad header number,
    /// a maxval other than 65535, or fewer sample bytes than `width * height * 2`.
    pub fn parse_pgm(bytes: &[u8], path: &Path) -> Result<Self> {
        let binary = |offset: usize, expected: &str, found: String| SchemaError::Binary {
            offset,
            expected: expected.to_owned(),
            found,
            path: path.to_path_buf(),
        };
        if !bytes.starts_with(b"P5") {
            let found: String = bytes.iter().take(2).map(|&b| char::from(b)).collect();
            return Err(binary(
                0,
                "the magic `P5` (binary PGM)",
                format!("{found:?}"),
            ));
        }
        let mut cursor = 2;
        let mut header = [0_u32; 3];
        for (slot, what) in header.iter_mut().zip(["width", "height", "maxval"]) {
            // Whitespace and `#` comments separate header fields.
            loop {
                match bytes.get(cursor) {
                    Some(b) if b.is_ascii_whitespace() => cursor += 1,
                    Some(b'#') => {
                        while bytes.get(cursor).is_some_and(|&b| b != b'\n') {
                            cursor += 1;
                        }
                    }
                    _ => break,
                }
            }
            let start = cursor;
            while bytes.get(cursor).is_some_and(u8::is_ascii_digit) {
                cursor += 1;
            }
            let text = std::str::from_utf8(&bytes[start..cursor]).unwrap_or("");
            *slot = text.parse().map_err(|_| {
                let found = bytes.get(start).map_or_else(
                    || "end of file".to_owned(),
                    |&b| format!("{:?}", char::from(b)),
                );
                binary(start, &format!("the PGM {what} as a decimal number"), found)
            })?;
        }
        let [width, height, maxval] = header;
        if maxval != 65535 {
            return Err(binary(
                cursor - maxval.to_string().len(),
                "maxval 65535 (16-bit depth)",
                maxval.to_string(),
            ));
        }
        // Exactly one whitespace byte ends the header.
        if !bytes.get(cursor).is_some_and(u8::is_ascii_whitespace) {
            return Err(binary(
                cursor,
                "one whitespace byte after maxval",
                "end of header".to_owned(),
            ));
        }
        cursor += 1;
        if width == 0 || height == 0 || width > MAX_IMAGE_SIDE || height > MAX_IMAGE_SIDE {
            return Err(binary(
                3,
                &format!(
                    "a width and height in 1..={MAX_IMAGE_SIDE} pixels (the image size limit)"
                ),
                format!("{width} x {height}"),
            ));
        }
        // Both sides are at most 2^14, so the sample count is at most 2^28 and the byte count
        // fits any usize.
        let num_pixels = (width as usize) * (height as usize);
        let data = &bytes[cursor..];
        if data.len() < num_pixels * 2 {
            return Err(binary(
                bytes.len(),
                &format!(
                    "{} bytes of samples for {width} x {height} at 16 bit",
                    num_pixels * 2
                ),
                format!("{} bytes", data.len()),
            ));
        }
        let depth_mm = data[..num_pixels * 2]
            .chunks_exact(2)
            .map(|pair| u16::from_be_bytes([pair[0], pair[1]]))
            .collect();
        Ok(Self {
            width,
            height,
            depth_mm,
        })
    }

    /// Reads a `frame-XXXXXX.depth.pgm`.
    ///
    /// # Errors
    /// Read or parse errors naming the file and the byte offset.
    pub fn read_pgm(path: &Path) -> Result<Self> {
        Self::parse_pgm(&io::read_bytes(path)?, path)
    }

    /// The PGM bytes as Pillow writes them: `P5\n<w> <h>\n65535\n` then big-endian samples.
    #[must_use]
    pub fn to_pgm(&self) -> Vec<u8> {
        let header = format!("P5\n{} {}\n65535\n", self.width, self.height);
        let mut out = vec![0u8; header.len() + self.depth_mm.len() * 2];
        let (head, samples) = out.split_at_mut(header.len());
        head.copy_from_slice(header.as_bytes());
        for (bytes, value) in samples.chunks_exact_mut(2).zip(&self.depth_mm) {
            bytes.copy_from_slice(&value.to_be_bytes());
        }
        out
    }

    /// Writes the PGM atomically.
    ///
    /// # Errors
    /// [`SchemaError::Write`].
    pub fn write_pgm(&self, path: &Path) -> Result<()> {
        io::write_atomic(path, &self.to_pgm())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn published_info_text() {
        // The exact text of docs/replica-format.md section 5.4 for 3599 frames.
        let expected = "m_colorWidth = 960\nm_colorHeight = 540\nm_depthWidth = 960\n\
            m_depthHeight = 540\nm_depthShift = 1000\n\
            m_calibrationColorIntrinsic = 480.0 0 480.0 0 0 480.0 270.0 0 0 0 1 0 0 0 0 1\n\
            m_calibrationColorExtrinsic = 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n\
            m_calibrationDepthIntrinsic = 480.0 0 480.0 0 0 480.0 270.0 0 0 0 1 0 0 0 0 1\n\
            m_calibrationDepthExtrinsic = 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1\n\
            m_frames.size = 3599\n";
        let intrinsics = Intrinsics::from_hfov(960, 540, 90.0);
        let info = SequenceInfo::new(intrinsics, 3599);
        assert_eq!(info.to_text(), expected);
        assert_eq!(
            SequenceInfo::parse(expected, Path::new("_info.txt")).unwrap(),
            info
        );
    }

    #[test]
    fn non_finite_pose_values_name_the_line() {
        // Rust's f64 parser accepts all of these; a pose with any of them poisoned FROSS.
        let good = "1 0 0 0.5\n0 1 0 0\n0 0 1 0\n0 0 0 1\n";
        assert!(parse_pose_txt(good, Path::new("p.txt")).is_ok());
        for word in ["nan", "NaN", "inf", "-inf", "infinity", "1e400"] {
            let text = good.replace("0.5", word);
            let message = parse_pose_txt(&text, Path::new("p.txt"))
                .expect_err(word)
                .to_string();
            assert!(message.contains("line 1"), "{word}: {message}");
            assert!(message.contains("finite number"), "{word}: {message}");
            assert!(message.contains("p.txt"), "{word}: {message}");
        }
    }

    #[test]
    fn info_rejects_non_finite_intrinsics_and_huge_sizes() {
        let info = SequenceInfo::new(
            Intrinsics {
                width: 4,
                height: 3,
                fx: 2.0,
                fy: 2.0,
                cx: 2.0,
                cy: 1.5,
            },
            5,
        );
        let text = info.to_text();
        // `fx = nan` passed `fx <= 0` (false for NaN) before; `inf` passed `> 0`.
        for bad in ["nan", "inf"] {
            let broken = text.replace(
                "m_calibrationDepthIntrinsic = 2.0",
                &format!("m_calibrationDepthIntrinsic = {bad}"),
            );
            let message = SequenceInfo::parse(&broken, Path::new("_info.txt"))
                .expect_err(bad)
                .to_string();
            assert!(message.contains("line 8"), "{bad}: {message}");
        }
        // A size of 4e9 would make every reader allocate for it.
        let broken = text.replace("m_depthWidth = 4", "m_depthWidth = 4000000000");
        let message = SequenceInfo::parse(&broken, Path::new("_info.txt"))
            .expect_err("huge")
            .to_string();
        assert!(message.contains("1..=16384"), "{message}");
        assert!(message.contains("line 3"), "{message}");
        let broken = text.replace("m_colorHeight = 3", "m_colorHeight = 0");
        assert!(SequenceInfo::parse(&broken, Path::new("_info.txt")).is_err());
    }

    #[test]
    fn pgm_sizes_beyond_the_limit_are_errors_before_any_allocation() {
        // 4294967295 x 4294967295 overflowed `num_pixels * 2` (a panic in debug builds).
        for header in [
            &b"P5\n4294967295 4294967295\n65535\n"[..],
            b"P5\n16385 1\n65535\n",
            b"P5\n0 10\n65535\n",
        ] {
            let message = DepthImage::parse_pgm(header, Path::new("d.pgm"))
                .expect_err("too large")
                .to_string();
            assert!(message.contains("1..=16384"), "{message}");
        }
    }

    #[test]
    fn boxes_round_trip() {
        let text = "0 0 0 959 539\n7 10 20 30 40\n";
        let boxes = parse_boxes(text, Path::new("bb.txt")).unwrap();
        assert_eq!(boxes.len(), 2);
        assert_eq!(boxes[1].id, InstanceId(7));
        assert_eq!(boxes_text(&boxes), text);
    }

    #[test]
    fn pgm_round_trip() {
        let image = DepthImage {
            width: 3,
            height: 2,
            depth_mm: vec![0, 1, 256, 65535, 1000, 4321],
        };
        let bytes = image.to_pgm();
        assert!(bytes.starts_with(b"P5\n3 2\n65535\n\x00\x00\x00\x01\x01\x00"));
        assert_eq!(
            DepthImage::parse_pgm(&bytes, Path::new("d.pgm")).unwrap(),
            image
        );
        assert_eq!(image.depth_meters(1, 1, 1000), Some(1.0));
        // 1.2345 m -> 1234.5 -> 1234 (truncated); 70 m -> 65535; negative and NaN -> 0.
        let encoded =
            DepthImage::from_meters(3, 2, &[0.0, 1.2345, 0.0019, 70.0, -1.0, f32::NAN], 1000);
        assert_eq!(encoded.depth_mm, vec![0, 1234, 1, 65535, 0, 0]);
        let mut meters = Vec::new();
        encoded.meters_into(1000, &mut meters);
        assert_eq!(meters, vec![0.0, 1.234, 0.001, 65.535, 0.0, 0.0]);
    }
}
