//! Encoding and writing one rendered frame: `color.jpg` (RGB, quality 75), `depth.pgm` (16-bit
//! big-endian millimetres, truncated), `depth.jpg` (min-max normalised 8-bit, 3 channels),
//! `instance.png` (16-bit greyscale ids), `bb.txt`, and `pose.txt` written last.
//!
//! Every file goes to a temporary name in the sequence folder (`.frame-XXXXXX.<suffix>.*.partial`)
//! and is renamed into place, so no file is ever seen truncated. A frame is **complete** when all
//! six files exist with the sizes its record in the frame log `_frames.jsonl` gives (appended
//! after `pose.txt`, the last file) and its `pose.txt` holds the pose this run would write: a
//! frame interrupted midway lacks a file or its record and is rendered again.

use std::path::{Path, PathBuf};

use image::ImageEncoder as _;
use image::codecs::jpeg::JpegEncoder;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use renderer::RenderedFrame;
use schema::render_manifest::{FrameLog, FrameRecord};
use schema::sequence::{DepthImage, boxes_text};

use super::RenderCommandError;

/// JPEG quality of Pillow's default, which the published sequences used.
pub const JPEG_QUALITY: u8 = 75;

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
    let recorded = log.frames.get(&frame).is_some_and(|record| {
        FRAME_SUFFIXES
            .iter()
            .all(|suffix| record.files.contains_key(*suffix))
    });
    recorded
        && log.is_whole(dir, frame, |suffix| {
            PathBuf::from(frame_file_name(frame, suffix))
        })
        && std::fs::read(dir.join(frame_file_name(frame, "pose.txt")))
            .is_ok_and(|bytes| bytes == pose_text.as_bytes())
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
    let mut out = Vec::with_capacity(depth_meters.len() * 3);
    for &d in depth_meters {
        let value = (d - min) / range * 255.0;
        // NaN (flat image: 0 / 0) becomes 0; values are in 0..=255 otherwise.
        let byte = value as u8;
        out.extend_from_slice(&[byte, byte, byte]);
    }
    out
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

/// An RGB JPEG of quality `quality` (1..=100).
///
/// # Errors
/// [`RenderCommandError::Encode`] naming `path`.
pub fn encode_jpeg_with_quality(
    rgb: &[u8],
    width: u32,
    height: u32,
    quality: u8,
    path: &Path,
) -> Result<Vec<u8>, RenderCommandError> {
    let mut bytes = Vec::with_capacity(rgb.len() / 8);
    JpegEncoder::new_with_quality(&mut bytes, quality)
        .write_image(rgb, width, height, image::ExtendedColorType::Rgb8)
        .map_err(|e| RenderCommandError::Encode {
            path: path.to_path_buf(),
            detail: e.to_string(),
        })?;
    Ok(bytes)
}

/// Decodes a colour JPEG (`frame-XXXXXX.color.jpg`, the reader of what [`encode_jpeg`] writes):
/// width, height and row-major RGB bytes. Greyscale JPEGs are expanded to RGB.
///
/// # Errors
/// A message naming `path` when it cannot be read or decoded.
pub fn decode_jpeg(path: &Path) -> anyhow::Result<(u32, u32, Vec<u8>)> {
    use anyhow::Context;
    let reader = image::ImageReader::open(path)
        .with_context(|| format!("reading {}", path.display()))?
        .with_guessed_format()
        .with_context(|| format!("reading {}", path.display()))?;
    let image = reader
        .decode()
        .with_context(|| format!("{}: expected a JPEG image", path.display()))?
        .into_rgb8();
    let (w, h) = image.dimensions();
    Ok((w, h, image.into_raw()))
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
    let mut samples = Vec::with_capacity(ids.len());
    for &id in ids {
        let Ok(id16) = u16::try_from(id) else {
            return Err(RenderCommandError::InstanceIdTooLarge {
                path: path.to_path_buf(),
                id,
            });
        };
        samples.push(id16);
    }
    encode_gray16_png(&samples, width, height, path)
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
    let samples: Vec<u8> = values.iter().flat_map(|v| v.to_ne_bytes()).collect();
    let mut bytes = Vec::new();
    PngEncoder::new_with_quality(&mut bytes, CompressionType::Fast, FilterType::Adaptive)
        .write_image(&samples, width, height, image::ExtendedColorType::L16)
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
    let depth_bytes = depth_pgm.len();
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
    let boxes_len = boxes.len();
    write_atomic(dir, &frame_file_name(frame, "bb.txt"), boxes.as_bytes())?;
    write_atomic(
        dir,
        &frame_file_name(frame, "pose.txt"),
        pose_text.as_bytes(),
    )?;
    let sizes = [
        color.len(),
        depth_bytes,
        depth_jpg.len(),
        instance.len(),
        boxes_len,
        pose_text.len(),
    ];
    let record = FrameRecord {
        frame,
        files: FRAME_SUFFIXES
            .iter()
            .zip(sizes)
            .map(|(suffix, size)| ((*suffix).to_owned(), size as u64))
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
