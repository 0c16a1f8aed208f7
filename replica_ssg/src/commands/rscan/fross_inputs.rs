//! The inputs of `fross --label-categories scannet` on a 3RScan root, as FROSS's
//! `Merging/sg_loader.py` reads them (docs/3rscan.md section 7): `2DSG20/<split>.json` +
//! `2DSG20/rel.json`, the split from `3DSSG_subset/`, the 20 classes and 7 predicates of
//! `3dssg_to_scannet.json`, depth from `frame-XXXXXX.rendered.depth.png` (portrait, millimetres
//! over `m_depthShift`, rio's 9999 background kept as the script keeps it) and the colour
//! intrinsics and camera turned a quarter clockwise like the images; for Kim's merger, the raw
//! `frame-XXXXXX.color.jpg` turned the same way (`np.rot90(img, 3)`).

use std::collections::HashMap;

use anyhow::{Context as _, Result};
use glam::{DMat3, DVec3};
use schema::rscan::{RscanLayout, ScanNetMapping};
use schema::sequence::{SequenceInfo, read_pose_txt};
use schema::splits::{SceneList, Split};
use schema::{Intrinsics, Pose};

use crate::commands::fross::inputs::{GtFrame, read_gt_2dsg_files};
use crate::commands::render::encode::frame_file_name;

/// The scans of a split.
///
/// # Errors
/// A missing or malformed split file.
pub fn read_split(layout: &RscanLayout, split: Split) -> Result<Vec<String>> {
    Ok(SceneList::read(&layout.split_file(split))?.scenes)
}

/// `ScanNet_list` and `ScanNet_rel`.
///
/// # Errors
/// A missing or malformed `3dssg_to_scannet.json`.
pub fn read_labels(layout: &RscanLayout) -> Result<(Vec<String>, Vec<String>)> {
    let mapping = ScanNetMapping::read(&layout.scannet_mapping())?;
    Ok((mapping.scannet_list, mapping.scannet_rel))
}

/// `2DSG20/<split>.json` and `2DSG20/rel.json`: per scan, its frames by index.
///
/// # Errors
/// As `fross::inputs::read_gt_2dsg`.
pub fn read_gt_2dsg(layout: &RscanLayout, split: Split) -> Result<HashMap<String, Vec<GtFrame>>> {
    let dir = layout.sg2d20_dir();
    read_gt_2dsg_files(
        &dir.join(format!("{}.json", split.short_name())),
        &dir.join(schema::coco::RelFile::FILE_NAME),
        split,
    )
}

/// `sequence/_info.txt` of a scan.
///
/// # Errors
/// A missing or malformed file.
pub fn read_info(layout: &RscanLayout, scan: &str) -> Result<SequenceInfo> {
    Ok(SequenceInfo::read(
        &layout.sequence_dir(scan).join(SequenceInfo::FILE_NAME),
    )?)
}

/// The loader's quarter turn of the camera (`camera_rot @ [[0, 1, 0], [-1, 0, 0], [0, 0, 1]]`).
#[must_use]
pub fn turned_pose(pose: Pose) -> Pose {
    let turn = DMat3::from_cols(DVec3::new(0.0, -1.0, 0.0), DVec3::X, DVec3::Z);
    Pose {
        rotation: pose.rotation * turn,
        translation: pose.translation,
    }
}

/// The loader's turned colour intrinsics: `fx, fy = fy, fx`, `cx, cy = H - cy, cx`, for an
/// image `width x height` (the portrait depth image).
#[must_use]
pub fn turned_intrinsics(color: &Intrinsics, width: u32, height: u32) -> Intrinsics {
    Intrinsics {
        width,
        height,
        fx: color.fy,
        fy: color.fx,
        cx: f64::from(color.height) - color.cy,
        cy: color.cx,
    }
}

/// One frame's pose, turned as the loader does.
///
/// # Errors
/// A missing or malformed `pose.txt` (named).
pub fn read_pose(layout: &RscanLayout, scan: &str, frame: u32) -> Result<Pose> {
    let dir = layout.sequence_dir(scan);
    let pose = read_pose_txt(&dir.join(frame_file_name(frame as usize, "pose.txt")))?;
    Ok(turned_pose(pose))
}

/// One frame's depth (metres, row-major, into `out`) and its turned intrinsics.
///
/// # Errors
/// A missing or undecodable `rendered.depth.png`, or one whose size is not the colour size of
/// `_info.txt` turned a quarter (named).
pub fn read_depth(
    layout: &RscanLayout,
    scan: &str,
    frame: u32,
    info: &SequenceInfo,
    out: &mut Vec<f64>,
) -> Result<Intrinsics> {
    let dir = layout.sequence_dir(scan);
    let depth_path = dir.join(frame_file_name(frame as usize, "rendered.depth.png"));
    let image = image::open(&depth_path)
        .with_context(|| {
            format!(
                "cannot read {} (render the scan with render-3rscan)",
                depth_path.display()
            )
        })?
        .into_luma16();
    // rio's renders are the colour size turned a quarter (portrait): docs/3rscan.md section 4.
    let expected = (info.color.height, info.color.width);
    if image.dimensions() != expected {
        anyhow::bail!(
            "{}: the depth image is {} x {} pixels, expected {} x {} (m_colorHeight x \
             m_colorWidth of {}: rendered images are turned a quarter)",
            depth_path.display(),
            image.width(),
            image.height(),
            expected.0,
            expected.1,
            dir.join(SequenceInfo::FILE_NAME).display()
        );
    }
    let shift = f64::from(info.depth_shift.max(1));
    out.clear();
    out.extend(image.as_raw().iter().map(|&v| f64::from(v) / shift));
    Ok(turned_intrinsics(
        &info.color,
        image.width(),
        image.height(),
    ))
}

/// An interleaved RGB image turned a quarter clockwise, as the loader's `np.rot90(img, 3)`:
/// the result is `height` wide and `width` tall, its row `i`, column `j` is the input's row
/// `height - 1 - j`, column `i`.
#[must_use]
pub fn turned_clockwise(width: u32, height: u32, rgb: &[u8]) -> (u32, u32, Vec<u8>) {
    let (w, h) = (width as usize, height as usize);
    let mut out = Vec::with_capacity(w * h * 3);
    for i in 0..w {
        for j in 0..h {
            let at = 3 * ((h - 1 - j) * w + i);
            out.extend_from_slice(&rgb[at..at + 3]);
        }
    }
    (height, width, out)
}

/// One frame's raw colour image (`frame-XXXXXX.color.jpg`, landscape), turned as the loader
/// turns it, for Kim's merger: `(width, height, rgb)` of the portrait image, which must be
/// `size` (the rendered depth's).
///
/// # Errors
/// A missing or undecodable image, or one of another size (named).
pub fn read_color(
    layout: &RscanLayout,
    scan: &str,
    frame: u32,
    size: (u32, u32),
) -> Result<(u32, u32, Vec<u8>)> {
    let path = layout
        .sequence_dir(scan)
        .join(frame_file_name(frame as usize, "color.jpg"));
    let schema::color_image::ColorImage { width, height, rgb } =
        schema::color_image::ColorImage::read_jpg(&path)?;
    anyhow::ensure!(
        (height, width) == size,
        "{}: the colour image is {width} x {height}; turned a quarter it must be the rendered \
         depth's {} x {} for Kim's merger",
        path.display(),
        size.0,
        size.1
    );
    Ok(turned_clockwise(width, height, &rgb))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colour_images_turn_like_np_rot90_three_times() {
        // A 3 x 2 image, pixel value = 10 * row + column in every channel:
        //   00 01 02
        //   10 11 12
        // np.rot90(img, 3) (clockwise) is 2 x 3:
        //   10 00
        //   11 01
        //   12 02
        let rgb: Vec<u8> = [0_u8, 1, 2, 10, 11, 12]
            .iter()
            .flat_map(|&v| [v, v, v])
            .collect();
        let (w, h, turned) = turned_clockwise(3, 2, &rgb);
        assert_eq!((w, h), (2, 3));
        let values: Vec<u8> = turned.chunks_exact(3).map(|p| p[0]).collect();
        assert_eq!(values, [10, 0, 11, 1, 12, 2]);
    }

    #[test]
    fn quarter_turn_of_the_camera_and_intrinsics() {
        // The turned camera's x axis is the original's -y, its y axis the original's x.
        let turned = turned_pose(Pose::IDENTITY);
        assert_eq!(turned.rotation * DVec3::X, DVec3::new(0.0, -1.0, 0.0));
        assert_eq!(turned.rotation * DVec3::Y, DVec3::X);
        let k = Intrinsics {
            width: 960,
            height: 540,
            fx: 877.5,
            fy: 870.0,
            cx: 479.75,
            cy: 269.75,
        };
        let t = turned_intrinsics(&k, 540, 960);
        assert_eq!((t.fx, t.fy, t.cx, t.cy), (870.0, 877.5, 270.25, 479.75));
    }

    #[test]
    fn a_depth_image_of_another_size_than_info_txt_is_an_error() {
        // Before: a 4 x 3 depth image under a 6 x 4 `_info.txt` was used as it was.
        let dir = tempfile::tempdir().expect("temp dir");
        let layout = RscanLayout::new(dir.path());
        let sequence = layout.sequence_dir("scan");
        std::fs::create_dir_all(&sequence).expect("mkdir");
        let info = SequenceInfo::new(Intrinsics::from_hfov(6, 4, 90.0), 1);
        let write = |w: u32, h: u32| {
            image::ImageBuffer::<image::Luma<u16>, _>::from_pixel(w, h, image::Luma([1000]))
                .save(sequence.join("frame-000000.rendered.depth.png"))
                .expect("png");
        };
        let mut out = Vec::new();
        // Portrait: 4 x 6 (the colour size turned a quarter).
        write(4, 6);
        let k = read_depth(&layout, "scan", 0, &info, &mut out).expect("right size");
        assert_eq!((k.width, k.height, out.len()), (4, 6, 24));
        for (w, h) in [(6, 4), (4, 5), (3, 6)] {
            write(w, h);
            let message = format!(
                "{:#}",
                read_depth(&layout, "scan", 0, &info, &mut out).expect_err("wrong size")
            );
            assert!(message.contains(&format!("{w} x {h} pixels")), "{message}");
            assert!(message.contains("expected 4 x 6"), "{message}");
            assert!(message.contains("_info.txt"), "{message}");
        }
    }
}
