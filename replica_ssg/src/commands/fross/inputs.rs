//! The dataset files `fross` and `eval` read, through the `schema` readers (whose errors name
//! the file and the place): split lists, the `2DSG/` COCO file and `rel.json`, `_info.txt`,
//! 16-bit PGM depth, `pose.txt`, the class mapping, `objects.json`, `relationships.json` and the
//! instance cloud.

use std::collections::HashMap;
use std::path::Path;

use anyhow::{Result, anyhow, bail};
use schema::coco::{CocoFile, RelFile};
use schema::instance_cloud::InstanceCloud;
use schema::sequence::{self, SequenceInfo};
use schema::{
    ClassMapping, DatasetLayout, FrameFile, ObjectsFile, Pose, RelationshipsFile, SceneList, Split,
};

/// The scenes of a split, in file order.
pub fn read_split(layout: &DatasetLayout, split: Split) -> Result<Vec<String>> {
    Ok(SceneList::read(&layout.split_file(split))?.scenes)
}

/// One image of a 2DSG file: its frame index, boxes and relationships.
#[derive(Clone, Debug, Default)]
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

/// Reads `2DSG/<split>.json` and `2DSG/rel.json`: per scene, its frames sorted by index.
pub fn read_gt_2dsg(layout: &DatasetLayout, split: Split) -> Result<HashMap<String, Vec<GtFrame>>> {
    read_gt_2dsg_files(&layout.coco_json(split), &layout.rel_json(), split)
}

/// As [`read_gt_2dsg`], from the COCO file and `rel.json` given (`2DSG20/` of a 3RScan root).
pub fn read_gt_2dsg_files(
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
            anyhow!(
                "{}: images[{index}].file_name: expected \"<scene>-<frame:06>.jpg\", found {:?}",
                coco_path.display(),
                image.file_name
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
            bail!(
                "{}: annotations[{index}].image_id: expected the id of an image, found {}",
                coco_path.display(),
                a.image_id
            );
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
            bail!(
                "{}: {}: relationship {r:?} of {scene} frame {}: expected indices below {box_count} (its annotations)",
                rel_path.display(),
                split.short_name(),
                frame.frame
            );
        }
        scenes.entry(scene).or_default().push(frame);
    }
    for frames in scenes.values_mut() {
        frames.sort_by_key(|f| f.frame);
    }
    Ok(scenes)
}

/// Reads a scene's `_info.txt`.
pub fn read_info(layout: &DatasetLayout, scene: &str) -> Result<SequenceInfo> {
    Ok(SequenceInfo::read(&layout.info_txt(scene))?)
}

/// Reads a frame's colour image (`frame-XXXXXX.color.jpg`): width, height, RGB bytes.
pub fn read_color(layout: &DatasetLayout, scene: &str, frame: u32) -> Result<(u32, u32, Vec<u8>)> {
    let path = layout.frame_file(scene, frame as usize, FrameFile::Color);
    crate::commands::render::encode::decode_jpeg(&path)
}

/// Reads a frame's 16-bit depth into metres (`value / m_depthShift` of the scene's `info`),
/// checking that its size is the `m_depthWidth` x `m_depthHeight` of `_info.txt`.
pub fn read_depth(
    layout: &DatasetLayout,
    scene: &str,
    frame: u32,
    info: &SequenceInfo,
    out: &mut Vec<f64>,
) -> Result<()> {
    let path = layout.frame_file(scene, frame as usize, FrameFile::DepthPgm);
    let image = sequence::DepthImage::read_pgm(&path)?;
    let expected = (info.depth.width, info.depth.height);
    if (image.width, image.height) != expected {
        bail!(
            "{}: the depth image is {} x {} pixels, expected {} x {} (m_depthWidth x \
             m_depthHeight of {})",
            path.display(),
            image.width,
            image.height,
            expected.0,
            expected.1,
            layout.info_txt(scene).display()
        );
    }
    image.meters_into(info.depth_shift, out);
    Ok(())
}

/// Reads a frame's pose (`pose.txt`, or `slam.pose.txt` with `slam`).
pub fn read_pose(layout: &DatasetLayout, scene: &str, frame: u32, slam: bool) -> Result<Pose> {
    let kind = if slam {
        FrameFile::SlamPose
    } else {
        FrameFile::Pose
    };
    Ok(sequence::read_pose_txt(&layout.frame_file(
        scene,
        frame as usize,
        kind,
    ))?)
}

/// Reads `ReplicaSSG/replica_to_visual_genome.json`.
pub fn read_mapping(layout: &DatasetLayout) -> Result<ClassMapping> {
    Ok(ClassMapping::read(&layout.mapping_json())?)
}

/// Reads `ReplicaSSG/objects.json`.
pub fn read_objects(layout: &DatasetLayout) -> Result<ObjectsFile> {
    Ok(ObjectsFile::read(&layout.objects_json())?)
}

/// Reads `ReplicaSSG/relationships.json`.
pub fn read_relationships(layout: &DatasetLayout) -> Result<RelationshipsFile> {
    Ok(RelationshipsFile::read(&layout.relationships_json())?)
}

/// Reads a scene's instance cloud: positions (float32 widened to f64) and `objectId`s.
pub fn read_instance_cloud(
    layout: &DatasetLayout,
    scene: &str,
) -> Result<(Vec<[f64; 3]>, Vec<u32>)> {
    let path: &Path = &layout.instance_cloud_ply(scene);
    let cloud = InstanceCloud::read(path)?;
    let points = cloud
        .points
        .iter()
        .map(|p| p.position.as_dvec3().to_array())
        .collect();
    let ids = cloud
        .points
        .iter()
        .map(|p| u32::from(p.object_id))
        .collect();
    Ok((points, ids))
}
