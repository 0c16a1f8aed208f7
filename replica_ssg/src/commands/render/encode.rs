//! Encoding and writing one rendered frame: `color.jpg` (RGB, quality 75), `depth.pgm` (16-bit
//! big-endian millimetres, truncated), `depth.jpg` (min-max normalised 8-bit, 3 channels),
//! `instance.png` (16-bit greyscale ids), `bb.txt`, and `pose.txt` written last.
//!
//! Every file goes to a temporary name in the sequence folder (`.frame-XXXXXX.<suffix>.*.partial`)
//! and is renamed into place, so no file is ever seen truncated. A frame is **complete** when all
//! six files exist with the sizes its record in the frame log `_frames.jsonl` gives (appended
//! after `pose.txt`, the last file) and its `pose.txt` holds the pose this run would write: a
//! frame interrupted midway lacks a file or its record and is rendered again.

use std::cell::RefCell;
use std::path::{Path, PathBuf};

use image::ImageEncoder as _;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use renderer::RenderedFrame;
use schema::render_manifest::{FrameLog, FrameRecord};
use schema::sequence::{DepthImage, boxes_text};

use super::RenderCommandError;

/// JPEG quality of Pillow's default, which the published sequences used.
pub const JPEG_QUALITY: u8 = 75;
/// Chroma subsampling of the JPEGs: 4:2:0, Pillow's default at quality 75 (the published
/// sequences were written by Pillow, which encodes with libjpeg-turbo too).
pub const JPEG_SUBSAMPLING: turbojpeg::Subsamp = turbojpeg::Subsamp::Sub2x2;
/// PNG row filter of the 16-bit PNGs: `Sub` (each sample minus its left neighbour) makes the
/// flat id regions zeros at a fraction of the cost of the adaptive choice per row.
pub const PNG_FILTER: FilterType = FilterType::Sub;
/// PNG compression of the 16-bit PNGs: `Fast` (deflate's fastest level that still compresses).
pub const PNG_COMPRESSION: CompressionType = CompressionType::Fast;

/// The six files of a rendered frame, in the order they are written (`pose.txt` last).
pub const FRAME_SUFFIXES: [&str; 6] = [
    "color.jpg",
    "depth.pgm",
    "depth.jpg",
    "instance.png",
    "bb.txt",
    "pose.txt",
];

/// `frame-%06d.<suffix>`.
#[must_use]
pub fn frame_file_name(frame: usize, suffix: &str) -> String {
    format!("frame-{frame:06}.{suffix}")
}

/// Whether `frame` is complete in `dir`: every file of [`FRAME_SUFFIXES`] exists with the size
/// the frame log (`_frames.jsonl`, written as frames complete) records for it, and `pose.txt`
/// equals `pose_text`. A frame without a record (cut by a kill, or written by a toolkit without
/// the log) is not complete and is rendered again, to the same bytes.
#[must_use]
pub fn is_complete(dir: &Path, frame: usize, pose_text: &str, log: &FrameLog) -> bool {
    frame_problem(dir, frame, pose_text, log).is_none()
}

/// Why a frame is not complete ([`frame_problem`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FrameProblem {
    /// `_frames.jsonl` has no whole record of the frame (never finished, or cut by a kill).
    NoRecord,
    /// A file of the frame is missing.
    Missing(&'static str),
    /// A file has another size than its record.
    Size {
        /// The file's suffix.
        suffix: &'static str,
        /// The size in the frame log.
        recorded: u64,
        /// The size on disk.
        found: u64,
    },
    /// `pose.txt` is not the pose of the camera path for these settings.
    Pose,
    /// A file's bytes do not have the CRC-32 of its record ([`checksum_problem`]).
    Checksum(&'static str),
}

impl std::fmt::Display for FrameProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::NoRecord => write!(f, "no record in {}", FrameLog::FILE_NAME),
            Self::Missing(suffix) => write!(f, "{suffix} missing"),
            Self::Size {
                suffix,
                recorded,
                found,
            } => write!(f, "{suffix} has {found} bytes, {recorded} recorded"),
            Self::Pose => write!(f, "pose.txt is not the camera path's pose"),
            Self::Checksum(suffix) => write!(f, "{suffix} does not have its recorded CRC-32"),
        }
    }
}

/// The first reason `frame` is not complete in `dir` (see [`is_complete`]), checked in the order
/// record, files (in [`FRAME_SUFFIXES`] order) and pose; `None` when complete.
#[must_use]
pub fn frame_problem(
    dir: &Path,
    frame: usize,
    pose_text: &str,
    log: &FrameLog,
) -> Option<FrameProblem> {
    let record = log.frames.get(&frame);
    let Some(record) = record.filter(|record| {
        FRAME_SUFFIXES
            .iter()
            .all(|suffix| record.files.contains_key(*suffix))
    }) else {
        return Some(FrameProblem::NoRecord);
    };
    for suffix in FRAME_SUFFIXES {
        let recorded = record.files[suffix];
        match std::fs::metadata(dir.join(frame_file_name(frame, suffix))) {
            Err(_) => return Some(FrameProblem::Missing(suffix)),
            Ok(meta) if meta.len() != recorded => {
                return Some(FrameProblem::Size {
                    suffix,
                    recorded,
                    found: meta.len(),
                });
            }
            Ok(_) => {}
        }
    }
    let pose_ok = std::fs::read(dir.join(frame_file_name(frame, "pose.txt")))
        .is_ok_and(|bytes| bytes == pose_text.as_bytes());
    (!pose_ok).then_some(FrameProblem::Pose)
}

/// The first file of `frame` in `dir` whose bytes do not have the CRC-32 its record in `log`
/// gives (files without a recorded checksum, as written by older toolkits, are not read);
/// `None` when all match. Reads every file: for `render --verify --checksums`, after
/// [`frame_problem`] found the frame complete.
#[must_use]
pub fn checksum_problem(dir: &Path, frame: usize, log: &FrameLog) -> Option<FrameProblem> {
    let record = log.frames.get(&frame)?;
    FRAME_SUFFIXES.into_iter().find_map(|suffix| {
        let recorded = *record.crc32.get(suffix)?;
        let same = std::fs::read(dir.join(frame_file_name(frame, suffix)))
            .is_ok_and(|bytes| crc32fast::hash(&bytes) == recorded);
        (!same).then_some(FrameProblem::Checksum(suffix))
    })
}

/// Writes `bytes` to `dir/name` through a temporary file in `dir`, renamed into place.
///
/// # Errors
/// [`RenderCommandError::Io`] naming the file.
pub fn write_atomic(dir: &Path, name: &str, bytes: &[u8]) -> Result<(), RenderCommandError> {
    let path = dir.join(name);
    let io_error = |source: std::io::Error| RenderCommandError::Io {
        path: path.clone(),
        source,
    };
    schema::io::write_atomic_with(&path, |out| out.write_all(bytes)).map_err(io_error)?;
    Ok(())
}

/// Removes temporary files left in `dir` by an interrupted run, for frames in `frames` only (other
/// shards of the same sequence may be writing theirs). Returns how many were removed.
pub fn remove_stale_partials(dir: &Path, frames: &std::ops::Range<usize>) -> usize {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    let mut removed = 0;
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        let Some(rest) = name.strip_prefix(".frame-") else {
            continue;
        };
        if !name.ends_with(".partial") {
            continue;
        }
        let Some(frame) = rest.get(..6).and_then(|d| d.parse::<usize>().ok()) else {
            continue;
        };
        if frames.contains(&frame) && std::fs::remove_file(entry.path()).is_ok() {
            removed += 1;
        }
    }
    removed
}

/// The `depth.jpg` pixels: `((depth - min) / (max - min) * 255).astype(uint8)` in float32 over the
/// whole image (zeros included), copied to 3 channels; all zero when the image is flat.
#[must_use]
pub fn depth_visualisation(depth_meters: &[f32]) -> Vec<u8> {
    let (min, max) = depth_meters
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &d| {
            (lo.min(d), hi.max(d))
        });
    let range = max - min;
    let mut out = vec![0u8; depth_meters.len() * 3];
    for (rgb, &d) in out.chunks_exact_mut(3).zip(depth_meters) {
        let value = (d - min) / range * 255.0;
        // NaN (flat image: 0 / 0) becomes 0; values are in 0..=255 otherwise.
        rgb.fill(value as u8);
    }
    out
}

thread_local! {
    /// One libjpeg-turbo compressor per encoder thread, with [`JPEG_SUBSAMPLING`] (creating one
    /// per image costs more than a small image); the quality is set per image.
    static COMPRESSOR: RefCell<Option<turbojpeg::Compressor>> = const { RefCell::new(None) };
}

/// An RGB JPEG at [`JPEG_QUALITY`].
///
/// # Errors
/// [`RenderCommandError::Encode`] naming `path`.
pub fn encode_jpeg(
    rgb: &[u8],
    width: u32,
    height: u32,
    path: &Path,
) -> Result<Vec<u8>, RenderCommandError> {
    encode_jpeg_with_quality(rgb, width, height, JPEG_QUALITY, path)
}

/// An RGB JPEG of quality `quality` (1..=100) with [`JPEG_SUBSAMPLING`], through libjpeg-turbo
/// (the system's `libturbojpeg` 2.x: baseline, standard Huffman tables and, as TurboJPEG 2
/// compresses by default, the fast integer DCT). Deterministic: the same pixels give the same
/// bytes with the same library (docs/fross-performance.md section 3).
///
/// # Errors
/// [`RenderCommandError::Encode`] naming `path` (also for `rgb` not of `width x height x 3`, or
/// a quality outside 1..=100).
pub fn encode_jpeg_with_quality(
    rgb: &[u8],
    width: u32,
    height: u32,
    quality: u8,
    path: &Path,
) -> Result<Vec<u8>, RenderCommandError> {
    let error = |detail: String| RenderCommandError::Encode {
        path: path.to_path_buf(),
        detail,
    };
    let (w, h) = (width as usize, height as usize);
    if rgb.len() != w * h * 3 || w == 0 || h == 0 {
        return Err(error(format!(
            "{} bytes for a {width} x {height} RGB image",
            rgb.len()
        )));
    }
    if !(1..=100).contains(&quality) {
        return Err(error(format!("JPEG quality {quality}, expected 1..=100")));
    }
    let image = turbojpeg::Image {
        pixels: rgb,
        width: w,
        pitch: w * 3,
        height: h,
        format: turbojpeg::PixelFormat::RGB,
    };
    COMPRESSOR.with(|cell| {
        let mut slot = cell.borrow_mut();
        let compressor = match &mut *slot {
            Some(c) => c,
            None => {
                let mut c = turbojpeg::Compressor::new().map_err(|e| error(e.to_string()))?;
                c.set_subsamp(JPEG_SUBSAMPLING);
                slot.insert(c)
            }
        };
        compressor.set_quality(i32::from(quality));
        compressor
            .compress_to_vec(image)
            .map_err(|e| error(e.to_string()))
    })
}

/// A 16-bit greyscale PNG of instance ids.
///
/// # Errors
/// [`RenderCommandError::InstanceIdTooLarge`] for an id above 65535,
/// [`RenderCommandError::Encode`] naming `path`.
pub fn encode_instance_png(
    ids: &[u32],
    width: u32,
    height: u32,
    path: &Path,
) -> Result<Vec<u8>, RenderCommandError> {
    if let Some(&id) = ids.iter().find(|&&id| id > u32::from(u16::MAX)) {
        return Err(RenderCommandError::InstanceIdTooLarge {
            path: path.to_path_buf(),
            id,
        });
    }
    let mut samples = vec![0u8; ids.len() * 2];
    for (sample, &id) in samples.chunks_exact_mut(2).zip(ids) {
        // image's 16-bit encoders take native-endian samples; every id fits (checked above).
        sample.copy_from_slice(&(id as u16).to_ne_bytes());
    }
    encode_gray16_png_ne(&samples, width, height, path)
}

/// A 16-bit greyscale PNG.
///
/// # Errors
/// [`RenderCommandError::Encode`] naming `path`.
pub fn encode_gray16_png(
    values: &[u16],
    width: u32,
    height: u32,
    path: &Path,
) -> Result<Vec<u8>, RenderCommandError> {
    // image's 16-bit encoders take native-endian samples.
    let mut samples = vec![0u8; values.len() * 2];
    for (sample, value) in samples.chunks_exact_mut(2).zip(values) {
        sample.copy_from_slice(&value.to_ne_bytes());
    }
    encode_gray16_png_ne(&samples, width, height, path)
}

/// A 16-bit greyscale PNG of native-endian samples, with [`PNG_COMPRESSION`] and [`PNG_FILTER`].
fn encode_gray16_png_ne(
    samples: &[u8],
    width: u32,
    height: u32,
    path: &Path,
) -> Result<Vec<u8>, RenderCommandError> {
    let mut bytes = Vec::with_capacity(samples.len() / 16);
    PngEncoder::new_with_quality(&mut bytes, PNG_COMPRESSION, PNG_FILTER)
        .write_image(samples, width, height, image::ExtendedColorType::L16)
        .map_err(|e| RenderCommandError::Encode {
            path: path.to_path_buf(),
            detail: e.to_string(),
        })?;
    Ok(bytes)
}

/// Encodes one rendered frame and writes its six files into `dir`, `pose.txt` last; depth in
/// units of `depth_shift` per metre (the `m_depthShift` of the `_info.txt` written).
///
/// # Errors
/// [`RenderCommandError`] for a frame of the wrong size, an encoding failure or a failed write.
pub fn write_frame(
    dir: &Path,
    frame: usize,
    rendered: &RenderedFrame,
    pose_text: &str,
    depth_shift: u32,
) -> Result<(), RenderCommandError> {
    let (w, h) = (rendered.width, rendered.height);
    let pixels = w as usize * h as usize;
    let path_of = |suffix: &str| -> PathBuf { dir.join(frame_file_name(frame, suffix)) };
    if rendered.rgb.len() != pixels * 3
        || rendered.depth_meters.len() != pixels
        || rendered.instance_ids.len() != pixels
    {
        return Err(RenderCommandError::Encode {
            path: path_of("color.jpg"),
            detail: format!(
                "rendered frame has {} rgb bytes, {} depths and {} ids for {w} x {h}",
                rendered.rgb.len(),
                rendered.depth_meters.len(),
                rendered.instance_ids.len()
            ),
        });
    }
    let color = encode_jpeg(&rendered.rgb, w, h, &path_of("color.jpg"))?;
    write_atomic(dir, &frame_file_name(frame, "color.jpg"), &color)?;
    let depth = DepthImage::from_meters(w, h, &rendered.depth_meters, depth_shift);
    let depth_pgm = depth.to_pgm();
    write_atomic(dir, &frame_file_name(frame, "depth.pgm"), &depth_pgm)?;
    let depth_jpg = encode_jpeg(
        &depth_visualisation(&rendered.depth_meters),
        w,
        h,
        &path_of("depth.jpg"),
    )?;
    write_atomic(dir, &frame_file_name(frame, "depth.jpg"), &depth_jpg)?;
    let instance = encode_instance_png(&rendered.instance_ids, w, h, &path_of("instance.png"))?;
    write_atomic(dir, &frame_file_name(frame, "instance.png"), &instance)?;
    let boxes = boxes_text(&rendered.instance_boxes());
    write_atomic(dir, &frame_file_name(frame, "bb.txt"), boxes.as_bytes())?;
    write_atomic(
        dir,
        &frame_file_name(frame, "pose.txt"),
        pose_text.as_bytes(),
    )?;
    let contents: [&[u8]; 6] = [
        &color,
        &depth_pgm,
        &depth_jpg,
        &instance,
        boxes.as_bytes(),
        pose_text.as_bytes(),
    ];
    let record = FrameRecord {
        frame,
        files: FRAME_SUFFIXES
            .iter()
            .zip(contents)
            .map(|(suffix, bytes)| ((*suffix).to_owned(), bytes.len() as u64))
            .collect(),
        crc32: FRAME_SUFFIXES
            .iter()
            .zip(contents)
            .map(|(suffix, bytes)| ((*suffix).to_owned(), crc32fast::hash(bytes)))
            .collect(),
    };
    FrameLog::append(&dir.join(FrameLog::FILE_NAME), &record).map_err(Box::new)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_visualisation_is_min_max_normalised() {
        let v = depth_visualisation(&[0.0, 1.0, 2.0, 4.0]);
        // (d - 0) / 4 * 255: 0, 63.75 -> 63, 127.5 -> 127, 255.
        assert_eq!(v, vec![0, 0, 0, 63, 63, 63, 127, 127, 127, 255, 255, 255]);
        assert_eq!(depth_visualisation(&[2.0, 2.0]), vec![0; 6]);
    }

    /// A 64 x 48 frame with smooth colour, texture noise, depth planes and id rectangles.
    fn frame() -> RenderedFrame {
        let (w, h) = (64u32, 48u32);
        let mut frame = RenderedFrame {
            width: w,
            height: h,
            rgb: Vec::new(),
            depth_meters: Vec::new(),
            instance_ids: Vec::new(),
        };
        for y in 0..h {
            for x in 0..w {
                let id = if y < 6 { 0 } else { 1 + x / 16 + 4 * (y / 16) };
                let noise = (x.wrapping_mul(2_654_435_761) ^ y.wrapping_mul(40_503)) % 17;
                frame
                    .rgb
                    .extend([(x * 3 + noise) as u8, (y * 5) as u8, (id * 20) as u8]);
                frame.depth_meters.push(if id == 0 {
                    0.0
                } else {
                    0.5 + 0.01 * (x + y) as f32
                });
                frame.instance_ids.push(id);
            }
        }
        frame
    }

    #[test]
    fn frames_encode_to_the_same_bytes_twice() {
        // The same frame written twice (two encoder calls, fresh folders): byte-identical files.
        let frame = frame();
        let dirs = [
            tempfile::tempdir().expect("dir"),
            tempfile::tempdir().expect("dir"),
        ];
        for dir in &dirs {
            write_frame(dir.path(), 3, &frame, "pose\n", 1000).expect("write");
        }
        for suffix in FRAME_SUFFIXES {
            let name = frame_file_name(3, suffix);
            let a = std::fs::read(dirs[0].path().join(&name)).expect("first");
            let b = std::fs::read(dirs[1].path().join(&name)).expect("second");
            assert!(
                !a.is_empty() && a == b,
                "{name} differs between two encodings"
            );
        }
    }

    #[test]
    fn encoded_files_decode_to_the_frame() {
        let frame = frame();
        let path = Path::new("x");
        // instance.png is lossless.
        let png = encode_instance_png(&frame.instance_ids, 64, 48, path).expect("png");
        let decoded = image::load_from_memory(&png)
            .expect("png decodes")
            .to_luma16();
        let ids: Vec<u32> = decoded.pixels().map(|p| u32::from(p.0[0])).collect();
        assert_eq!(ids, frame.instance_ids);
        // color.jpg at quality 75, 4:2:0: within a JPEG's error of the pixels on average.
        let jpg = encode_jpeg(&frame.rgb, 64, 48, path).expect("jpg");
        let color = schema::color_image::ColorImage::parse_jpg(&jpg, path).expect("decodes");
        assert_eq!((color.width, color.height), (64, 48));
        let error: f64 = color
            .rgb
            .iter()
            .zip(&frame.rgb)
            .map(|(&a, &b)| f64::from(a.abs_diff(b)))
            .sum::<f64>()
            / frame.rgb.len() as f64;
        assert!(error < 8.0, "mean absolute error {error}");
        assert!(encode_jpeg(&frame.rgb, 64, 47, path).is_err());
        assert!(encode_jpeg_with_quality(&frame.rgb, 64, 48, 0, path).is_err());
    }

    #[test]
    fn stale_partials_of_other_frames_are_kept() {
        let dir = tempfile::tempdir().expect("temp dir");
        for name in [
            ".frame-000003.color.jpg.abc.partial",
            ".frame-000010.color.jpg.abc.partial",
            "frame-000003.color.jpg",
        ] {
            std::fs::write(dir.path().join(name), b"x").expect("write");
        }
        assert_eq!(remove_stale_partials(dir.path(), &(0..5)), 1);
        assert!(
            dir.path()
                .join(".frame-000010.color.jpg.abc.partial")
                .exists()
        );
        assert!(dir.path().join("frame-000003.color.jpg").exists());
    }
}
