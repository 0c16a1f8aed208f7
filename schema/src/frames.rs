//! The per-frame inputs of a rendered sequence as FROSS reads them, shared by `replica-ssg
//! fross` and the annotator's FROSS layer: the ground-truth 2D scene graphs of a split grouped
//! by scene and frame (joining `2DSG/<split>.json` with `2DSG/rel.json`), and a frame's depth in
//! metres checked against `_info.txt`.

use std::collections::HashMap;
use std::path::Path;

use crate::coco::{CocoFile, RelFile};
use crate::error::{Result, SchemaError};
use crate::sequence::{DepthImage, SequenceInfo};
use crate::splits::Split;

/// One image of a 2DSG file: its frame index, boxes and relationships.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct GtFrame {
    /// Frame index.
    pub frame: u32,
    /// `(category_id, [x, y, w, h])` in annotation order.
    pub boxes: Vec<(u32, [i64; 4])>,
    /// `[s, o, predicate]` indexing `boxes`.
    pub relationships: Vec<[u32; 3]>,
}

/// Splits `<scene>-<frame:06>.jpg`.
fn parse_file_name(name: &str) -> Option<(&str, u32)> {
    let stem = name.rsplit_once('.').map_or(name, |(s, _)| s);
    let (scene, frame) = stem.rsplit_once('-')?;
    Some((scene, frame.parse().ok()?))
}

fn invalid(path: &Path, place: String, message: String) -> SchemaError {
    SchemaError::Invalid {
        place,
        line_column: None,
        message,
        path: path.to_owned(),
    }
}

/// Reads a COCO file and `rel.json` (`split`'s part): per scene, its frames sorted by index.
///
/// # Errors
/// Unreadable or malformed files; an image name not `<scene>-<frame:06>.jpg`; an annotation of
/// an unknown image; a relationship indexing past its image's annotations.
pub fn read_gt_frames(
    coco_path: &Path,
    rel_path: &Path,
    split: Split,
) -> Result<HashMap<String, Vec<GtFrame>>> {
    let coco = CocoFile::read(coco_path)?;
    let rel = RelFile::read(rel_path)?;
    let rel_split = rel.split(split);

    let mut by_image: HashMap<u64, (String, GtFrame)> = HashMap::with_capacity(coco.images.len());
    for (index, image) in coco.images.iter().enumerate() {
        let (scene, frame) = parse_file_name(&image.file_name).ok_or_else(|| {
            invalid(
                coco_path,
                format!("images[{index}].file_name"),
                format!(
                    "expected \"<scene>-<frame:06>.jpg\", found {:?}",
                    image.file_name
                ),
            )
        })?;
        let mut relationships = Vec::new();
        for r in rel_split.get(&image.id).into_iter().flatten() {
            let index = |v: usize| u32::try_from(v).unwrap_or(u32::MAX);
            relationships.push([index(r.subject), index(r.object), index(r.predicate_index)]);
        }
        by_image.insert(
            image.id,
            (
                scene.to_owned(),
                GtFrame {
                    frame,
                    boxes: Vec::new(),
                    relationships,
                },
            ),
        );
    }
    for (index, a) in coco.annotations.iter().enumerate() {
        let Some((_, frame)) = by_image.get_mut(&a.image_id) else {
            return Err(invalid(
                coco_path,
                format!("annotations[{index}].image_id"),
                format!("expected the id of an image, found {}", a.image_id),
            ));
        };
        frame.boxes.push((a.category_id, a.bbox.map(i64::from)));
    }
    let mut scenes: HashMap<String, Vec<GtFrame>> = HashMap::new();
    for (_, (scene, frame)) in by_image {
        let box_count = frame.boxes.len();
        if let Some(r) = frame
            .relationships
            .iter()
            .find(|r| r[0] as usize >= box_count || r[1] as usize >= box_count)
        {
            return Err(invalid(
                rel_path,
                split.short_name().to_owned(),
                format!(
                    "relationship {r:?} of {scene} frame {}: expected indices below {box_count} (its annotations)",
                    frame.frame
                ),
            ));
        }
        scenes.entry(scene).or_default().push(frame);
    }
    for frames in scenes.values_mut() {
        frames.sort_by_key(|f| f.frame);
    }
    Ok(scenes)
}

/// Reads a frame's 16-bit depth (`depth_path`, PGM) into metres (`value / m_depthShift`),
/// checking that its size is the `m_depthWidth` x `m_depthHeight` of `info` (read from
/// `info_path`, named in the message).
///
/// # Errors
/// An unreadable or malformed PGM, or one of another size.
pub fn read_depth_meters(
    depth_path: &Path,
    info: &SequenceInfo,
    info_path: &Path,
    out: &mut Vec<f64>,
) -> Result<()> {
    let image = DepthImage::read_pgm(depth_path)?;
    let expected = (info.depth.width, info.depth.height);
    if (image.width, image.height) != expected {
        return Err(invalid(
            depth_path,
            "the header".to_owned(),
            format!(
                "the depth image is {} x {} pixels, expected {} x {} (m_depthWidth x m_depthHeight of {})",
                image.width,
                image.height,
                expected.0,
                expected.1,
                info_path.display()
            ),
        ));
    }
    image.meters_into(info.depth_shift, out);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_names_split_into_scene_and_frame() {
        assert_eq!(parse_file_name("room_0-000012.jpg"), Some(("room_0", 12)));
        assert_eq!(parse_file_name("a-b-000003.jpg"), Some(("a-b", 3)));
        assert_eq!(parse_file_name("nodash.jpg"), None);
    }
}
