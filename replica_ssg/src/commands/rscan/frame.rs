//! What `rio_renderer_render_all <data> <scan> sequence 0` computes for one frame, from the
//! GPU's landscape renders (docs/3rscan.md section 4, docs/rio-renderer-notes.md):
//!
//! - every image is rendered at the colour size of `_info.txt` (960 x 540, landscape) with the
//!   colour intrinsics, the principal point's y mirrored (`H - cy`: rio's projection matrix
//!   meets OpenGL's bottom-up rows), near 0.1 m, far 10 m, and saved turned 90 degrees
//!   clockwise (saved row `i`, column `j` = landscape row `H - 1 - j`, column `i`);
//! - `rendered.depth.png`: 16-bit millimetres `trunc(1000 z)` of `mesh.refined.v2.obj`, 9999
//!   where nothing is hit; `rendered.color.jpg`: its colours (JPEG quality 95), grey 13 around;
//! - `rendered.labels.png`: `labels.instances.annotated.v2.ply`'s vertex colours, every
//!   triangle flat in the colour of its last vertex, (13, 13, 13) around;
//!   `rendered.instances.png`: 16-bit `objects.json` id of that colour (`ply_color`), 0 for none;
//! - `bb.txt`: `id xmin ymin xmax ymax` (inclusive, landscape pixels) per `objects.json` id seen;
//! - `visibility.txt`: truncation from a render with half the focal lengths (twice the field
//!   of view) and its centre crop, occlusion from a render of each object's faces alone.

use std::collections::HashMap;
use std::path::Path;

use image::ImageEncoder as _;
use renderer::CpuMesh;
use schema::Intrinsics;
use schema::objects::InstanceId;
use schema::rscan::visibility::visibility_text;
use schema::rscan::{SsgScanObjects, VisibilityRow};
use schema::sequence::{InstanceBox, boxes_text};

use crate::commands::render::RenderCommandError;
use crate::commands::render::encode::{
    encode_gray16_png, encode_jpeg_with_quality, frame_file_name, write_atomic,
};
use renderer::boxes::instance_boxes;

/// Near clip plane of rio_renderer, metres (`kNearPlane`).
pub const NEAR_M: f32 = 0.1;
/// Far clip plane of rio_renderer, metres (`kFarPlane`).
pub const FAR_M: f32 = 10.0;
/// Grey of the cleared framebuffer (`glClearColor(0.05, ...)` read back as 13).
pub const BACKGROUND_GREY: u8 = 13;
/// Units of `rendered.depth.png` per metre: rio writes `trunc(1000 z)`, millimetres
/// (docs/3rscan.md section 4; the `m_depthShift = 1000` of 3RScan's `_info.txt`).
pub const RENDERED_DEPTH_UNITS_PER_M: f32 = 1000.0;
/// `rendered.depth.png` where nothing is hit (the far plane in float32, truncated).
pub const BACKGROUND_DEPTH_MM: u16 = 9999;
/// The field-of-view scale of the truncation render (mode 0).
pub const FOV_SCALE: f64 = 2.0;
/// JPEG quality of `rendered.color.jpg` (OpenCV's default).
pub const JPEG_QUALITY: u8 = 95;
/// The six files of a frame, in the order they are written (`visibility.txt` last).
pub const SUFFIXES: [&str; 6] = [
    "rendered.color.jpg",
    "rendered.depth.png",
    "rendered.labels.png",
    "rendered.instances.png",
    "bb.txt",
    "visibility.txt",
];

/// The intrinsics every landscape render uses: `_info.txt`'s colour camera with `cy` mirrored.
#[must_use]
pub fn render_intrinsics(color: &Intrinsics) -> Intrinsics {
    Intrinsics {
        cy: f64::from(color.height) - color.cy,
        ..*color
    }
}

/// The truncation render's intrinsics: [`render_intrinsics`] with the focal lengths divided by
/// [`FOV_SCALE`] (rio divides `fx`, `fy` and keeps `cx`, `cy`).
#[must_use]
pub fn truncation_intrinsics(color: &Intrinsics) -> Intrinsics {
    let k = render_intrinsics(color);
    Intrinsics {
        fx: k.fx / FOV_SCALE,
        fy: k.fy / FOV_SCALE,
        ..k
    }
}

/// The distinct vertex colours of the label mesh. Index 0 is "nothing hit"; a triangle's
/// palette index is that of its last vertex's colour.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Palette {
    /// RGB of every index (index 0: the background grey).
    pub colors: Vec<[u8; 3]>,
    /// `objects.json` id of every index (0: no object has this `ply_color`).
    pub instance_ids: Vec<u16>,
}

/// The label mesh prepared for the GPU: every triangle's instance id is its palette index.
#[derive(Clone, Debug)]
pub struct LabelScene {
    /// The label mesh with `triangle_instance_ids` = palette index.
    pub mesh: CpuMesh,
    /// The palette.
    pub palette: Palette,
    /// `(objects.json id, palette index)` of every object, ascending ids; index 0 when its
    /// colour is on no vertex. rio's `std::map` order.
    pub objects: Vec<(u16, u32)>,
    /// Palette index of every vertex.
    vertex_index: Vec<u32>,
}

/// A problem with the objects of a scan.
#[derive(Debug, thiserror::Error)]
pub enum LabelSceneError {
    /// An id does not fit rio's 16-bit instance image.
    #[error(
        "object id {id} of objects.json does not fit the 16-bit rendered.instances.png (at most 65535)"
    )]
    IdTooLarge {
        /// The id.
        id: u32,
    },
}

impl LabelScene {
    /// Builds the palette and the per-triangle indices. Objects sharing a `ply_color`: the one
    /// later in the file wins, as in rio's colour map.
    ///
    /// # Errors
    /// [`LabelSceneError::IdTooLarge`].
    pub fn new(label_mesh: &CpuMesh, objects: &SsgScanObjects) -> Result<Self, LabelSceneError> {
        let mut id_of_color: HashMap<[u8; 3], u16> = HashMap::new();
        let mut by_id: std::collections::BTreeMap<u16, [u8; 3]> = std::collections::BTreeMap::new();
        for object in &objects.objects {
            let id = u16::try_from(object.id.0)
                .map_err(|_| LabelSceneError::IdTooLarge { id: object.id.0 })?;
            id_of_color.insert(object.ply_color, id);
            by_id.insert(id, object.ply_color);
        }
        let mut palette = Palette {
            colors: vec![[BACKGROUND_GREY; 3]],
            instance_ids: vec![0],
        };
        let mut index_of_color: HashMap<[u8; 3], u32> = HashMap::new();
        let vertex_index: Vec<u32> = label_mesh
            .colors
            .iter()
            .map(|&color| {
                *index_of_color.entry(color).or_insert_with(|| {
                    palette.colors.push(color);
                    palette
                        .instance_ids
                        .push(id_of_color.get(&color).copied().unwrap_or(0));
                    (palette.colors.len() - 1) as u32
                })
            })
            .collect();
        let mut mesh = label_mesh.clone();
        mesh.triangle_instance_ids = mesh
            .triangles
            .iter()
            .map(|t| vertex_index[t[2] as usize])
            .collect();
        let objects = by_id
            .into_iter()
            .map(|(id, color)| (id, index_of_color.get(&color).copied().unwrap_or(0)))
            .collect();
        Ok(Self {
            mesh,
            palette,
            objects,
            vertex_index,
        })
    }

    /// The faces with at least one vertex of palette index `index` (each keeping its
    /// last-vertex index): what rio renders to measure one object's occlusion.
    #[must_use]
    pub fn faces_touching(&self, index: u32) -> CpuMesh {
        let keep: Vec<usize> = self
            .mesh
            .triangles
            .iter()
            .enumerate()
            .filter(|(_, t)| t.iter().any(|&v| self.vertex_index[v as usize] == index))
            .map(|(i, _)| i)
            .collect();
        CpuMesh {
            positions: self.mesh.positions.clone(),
            normals: self.mesh.normals.clone(),
            colors: self.mesh.colors.clone(),
            triangles: keep.iter().map(|&i| self.mesh.triangles[i]).collect(),
            triangle_instance_ids: keep
                .iter()
                .map(|&i| self.mesh.triangle_instance_ids[i])
                .collect(),
            triangle_source_faces: keep
                .iter()
                .map(|&i| self.mesh.triangle_source_faces[i])
                .collect(),
            num_source_faces: self.mesh.num_source_faces,
        }
    }
}

/// Turns a landscape image of `width x height` pixels of `channels` values 90 degrees
/// clockwise (`cv::ROTATE_90_CLOCKWISE`): the result is `height` wide and `width` tall.
#[must_use]
pub fn rotate_clockwise<T: Copy>(pixels: &[T], width: u32, height: u32, channels: usize) -> Vec<T> {
    let (w, h) = (width as usize, height as usize);
    let mut out = Vec::with_capacity(pixels.len());
    for i in 0..w {
        for j in 0..h {
            let src = ((h - 1 - j) * w + i) * channels;
            out.extend_from_slice(&pixels[src..src + channels]);
        }
    }
    out
}

/// Pixel counts per palette index of a landscape palette image.
fn counts(indices: &[u32], palette_len: usize) -> Vec<u32> {
    let mut out = vec![0_u32; palette_len];
    for &i in indices {
        if let Some(c) = out.get_mut(i as usize) {
            *c += 1;
        }
    }
    out
}

/// The landscape renders of one frame.
#[derive(Clone, Debug)]
pub struct FrameRenders {
    /// Landscape width (`m_colorWidth`).
    pub width: u32,
    /// Landscape height (`m_colorHeight`).
    pub height: u32,
    /// Colour of the OBJ, RGB8.
    pub rgb: Vec<u8>,
    /// z-depth of the OBJ, metres, 0 where nothing is hit.
    pub depth_meters: Vec<f32>,
    /// Palette index of the label mesh.
    pub labels: Vec<u32>,
    /// Palette index of the label mesh at twice the field of view.
    pub truncation: Vec<u32>,
    /// `(palette index, pixels of that index)` in the render of each visible object's faces.
    pub alone: Vec<(u32, u32)>,
}

/// The encoded-ready outputs of one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameOutputs {
    /// Saved (portrait) width: the landscape height.
    pub width: u32,
    /// Saved height: the landscape width.
    pub height: u32,
    /// `rendered.color.jpg` pixels.
    pub color: Vec<u8>,
    /// `rendered.depth.png` samples.
    pub depth_mm: Vec<u16>,
    /// `rendered.labels.png` pixels.
    pub labels: Vec<u8>,
    /// `rendered.instances.png` samples.
    pub instances: Vec<u16>,
    /// `bb.txt` lines.
    pub boxes: Vec<InstanceBox>,
    /// `visibility.txt` lines.
    pub visibility: Vec<VisibilityRow>,
}

/// The palette indices of objects visible in `labels` (the objects whose faces rio renders
/// alone: an object not in the normal render gets no occlusion entry anyway).
#[must_use]
pub fn visible_objects(scene: &LabelScene, labels: &[u32]) -> Vec<u32> {
    let seen = counts(labels, scene.palette.colors.len());
    let mut out: Vec<u32> = scene
        .objects
        .iter()
        .filter(|&&(_, index)| index != 0 && seen[index as usize] > 0)
        .map(|&(_, index)| index)
        .collect();
    out.dedup();
    out
}

/// Everything rio writes for a frame, from its renders.
#[must_use]
pub fn frame_outputs(scene: &LabelScene, renders: &FrameRenders) -> FrameOutputs {
    let (w, h) = (renders.width, renders.height);
    let palette = &scene.palette;
    let mut rgb = renders.rgb.clone();
    for (pixel, &d) in rgb.chunks_exact_mut(3).zip(&renders.depth_meters) {
        if d <= 0.0 {
            pixel.copy_from_slice(&[BACKGROUND_GREY; 3]);
        }
    }
    let depth_mm: Vec<u16> = renders
        .depth_meters
        .iter()
        .map(|&d| {
            if d <= 0.0 {
                BACKGROUND_DEPTH_MM
            } else {
                // Truncation toward zero, as rio's `unsigned short = 1000 * ze`.
                (d * RENDERED_DEPTH_UNITS_PER_M).clamp(0.0, 65535.0) as u16
            }
        })
        .collect();
    let labels_rgb: Vec<u8> = renders
        .labels
        .iter()
        .flat_map(|&i| palette.colors[i as usize])
        .collect();
    let instance_ids: Vec<u32> = renders
        .labels
        .iter()
        .map(|&i| u32::from(palette.instance_ids[i as usize]))
        .collect();
    let boxes = instance_boxes(&instance_ids, w)
        .into_iter()
        .filter(|b| b.id.0 != 0)
        .collect();

    let visible = counts(&renders.labels, palette.colors.len());
    let truncation_all = counts(&renders.truncation, palette.colors.len());
    // Centre crop of the doubled field of view, as rio computes it on the rotated image.
    let (x0, x1) = (w / 4, w / 4 + w / 2);
    let (y0, y1) = (h - h / 4 - h / 2, h - h / 4);
    let mut truncation_inside = vec![0_u32; palette.colors.len()];
    for y in y0..y1 {
        for x in x0..x1 {
            let i = renders.truncation[(y * w + x) as usize] as usize;
            truncation_inside[i] += 1;
        }
    }
    let alone: HashMap<u32, u32> = renders.alone.iter().copied().collect();
    let mut visibility = Vec::new();
    for &(id, index) in &scene.objects {
        if index == 0 {
            continue;
        }
        let i = index as usize;
        let (t_in, t_all) = (truncation_inside[i], truncation_all[i]);
        let (o_vis, o_all) = (visible[i], alone.get(&index).copied().unwrap_or(0));
        let truncation = (t_in > 0 && t_all > 0).then_some((t_in as f32, t_all as f32));
        let occlusion = (o_vis > 0 && o_all > 0).then_some((o_vis as f32, o_all as f32));
        if truncation.is_none() && occlusion.is_none() {
            continue;
        }
        let (t_in, t_all) = truncation.unwrap_or((0.0, 0.0));
        let (o_vis, o_all) = occlusion.unwrap_or((0.0, 0.0));
        visibility.push(VisibilityRow {
            id: InstanceId(u32::from(id)),
            truncation_inside: t_in,
            truncation_all: t_all,
            truncation_ratio: VisibilityRow::ratio(t_in, t_all),
            occlusion_visible: o_vis,
            occlusion_all: o_all,
            occlusion_ratio: VisibilityRow::ratio(o_vis, o_all),
        });
    }
    let instances16: Vec<u16> = instance_ids.iter().map(|&id| id as u16).collect();
    FrameOutputs {
        width: h,
        height: w,
        color: rotate_clockwise(&rgb, w, h, 3),
        depth_mm: rotate_clockwise(&depth_mm, w, h, 1),
        labels: rotate_clockwise(&labels_rgb, w, h, 3),
        instances: rotate_clockwise(&instances16, w, h, 1),
        boxes,
        visibility,
    }
}

/// Whether frame `frame` is complete in `dir`: all six files of [`SUFFIXES`] exist (each is
/// written under a temporary name and renamed, `visibility.txt` last).
#[must_use]
pub fn is_complete(dir: &Path, frame: usize) -> bool {
    SUFFIXES
        .iter()
        .all(|suffix| dir.join(frame_file_name(frame, suffix)).is_file())
}

/// Encodes and writes the six files of a frame, `visibility.txt` last.
///
/// # Errors
/// [`RenderCommandError`] naming the file.
pub fn write_frame(dir: &Path, frame: usize, out: &FrameOutputs) -> Result<(), RenderCommandError> {
    let name = |suffix: &str| frame_file_name(frame, suffix);
    let path = |suffix: &str| dir.join(name(suffix));
    let (w, h) = (out.width, out.height);
    let color = encode_jpeg_with_quality(&out.color, w, h, JPEG_QUALITY, &path(SUFFIXES[0]))?;
    write_atomic(dir, &name(SUFFIXES[0]), &color)?;
    let depth = encode_gray16_png(&out.depth_mm, w, h, &path(SUFFIXES[1]))?;
    write_atomic(dir, &name(SUFFIXES[1]), &depth)?;
    let mut labels = Vec::new();
    image::codecs::png::PngEncoder::new(&mut labels)
        .write_image(&out.labels, w, h, image::ExtendedColorType::Rgb8)
        .map_err(|e| RenderCommandError::Encode {
            path: path(SUFFIXES[2]),
            detail: e.to_string(),
        })?;
    write_atomic(dir, &name(SUFFIXES[2]), &labels)?;
    let instances = encode_gray16_png(&out.instances, w, h, &path(SUFFIXES[3]))?;
    write_atomic(dir, &name(SUFFIXES[3]), &instances)?;
    write_atomic(dir, &name(SUFFIXES[4]), boxes_text(&out.boxes).as_bytes())?;
    write_atomic(
        dir,
        &name(SUFFIXES[5]),
        visibility_text(&out.visibility).as_bytes(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clockwise_rotation_matches_opencv() {
        // Landscape 3 x 2:  a b c / d e f  ->  portrait 2 x 3:  d a / e b / f c.
        let rotated = rotate_clockwise(&['a', 'b', 'c', 'd', 'e', 'f'], 3, 2, 1);
        assert_eq!(rotated, vec!['d', 'a', 'e', 'b', 'f', 'c']);
    }

    #[test]
    fn mirrored_principal_point_and_doubled_field_of_view() {
        // 3RScan's colour camera: 960 x 540, f = 877.5, principal point (479.75, 269.75).
        let k = crate::commands::rscan::synth::COLOR_INTRINSICS;
        let r = render_intrinsics(&k);
        assert_eq!((r.cx, r.cy), (479.75, 270.25));
        let t = truncation_intrinsics(&k);
        assert_eq!((t.fx, t.fy, t.cx, t.cy), (438.75, 438.75, 479.75, 270.25));
    }
}
