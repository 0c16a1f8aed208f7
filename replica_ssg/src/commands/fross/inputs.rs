//! The dataset files `fross` and `eval` read, through the `schema` readers (whose errors name
//! the file and the place): split lists, the `2DSG/` COCO file and `rel.json`, `_info.txt`,
//! 16-bit PGM depth, `pose.txt`, the class mapping, `objects.json`, `relationships.json` and the
//! instance cloud.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use anyhow::Result;
use schema::instance_cloud::InstanceCloud;
use schema::sequence::{self, SequenceInfo};
use schema::{
    ClassMapping, DatasetLayout, FrameFile, ObjectsFile, Pose, RelationshipsFile, SceneList, Split,
};

/// The scenes of a split, in file order.
pub fn read_split(layout: &DatasetLayout, split: Split) -> Result<Vec<String>> {
    Ok(SceneList::read(&layout.split_file(split))?.scenes)
}

pub use schema::frames::GtFrame;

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
    Ok(schema::frames::read_gt_frames(coco_path, rel_path, split)?)
}

/// Reads a scene's `_info.txt`.
pub fn read_info(layout: &DatasetLayout, scene: &str) -> Result<SequenceInfo> {
    Ok(SequenceInfo::read(&layout.info_txt(scene))?)
}

/// Reads a frame's colour image (`frame-XXXXXX.color.jpg`): width, height, RGB bytes.
pub fn read_color(layout: &DatasetLayout, scene: &str, frame: u32) -> Result<(u32, u32, Vec<u8>)> {
    let path = layout.frame_file(scene, frame as usize, FrameFile::Color);
    let image = schema::color_image::ColorImage::read_jpg(&path)?;
    Ok((image.width, image.height, image.rgb))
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
    Ok(schema::frames::read_depth_meters(
        &path,
        info,
        &layout.info_txt(scene),
        out,
    )?)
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

/// Counts the input frames of scenes that are not in the split (`scenes`), which the run leaves
/// out, and warns with the count and the first few scenes. `input` names the input kind
/// (`predictions`, `gt-2dsg`) for the message.
pub fn warn_frames_outside_split<T>(
    by_scene: &HashMap<String, BTreeMap<u32, T>>,
    scenes: &[String],
    input: &str,
    split: &str,
) -> usize {
    let mut outside: Vec<(&str, usize)> = by_scene
        .iter()
        .filter(|(scene, _)| !scenes.contains(scene))
        .map(|(scene, frames)| (scene.as_str(), frames.len()))
        .collect();
    if outside.is_empty() {
        return 0;
    }
    outside.sort_unstable();
    let count = outside.iter().map(|(_, n)| n).sum();
    let names: Vec<&str> = outside.iter().take(5).map(|(scene, _)| *scene).collect();
    let more = if outside.len() > names.len() {
        ", ..."
    } else {
        ""
    };
    tracing::warn!(
        "{input}: {count} frames of {} scenes outside the {split} split are left out ({}{more})",
        outside.len(),
        names.join(", ")
    );
    count
}
