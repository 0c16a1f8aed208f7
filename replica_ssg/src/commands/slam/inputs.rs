//! What the `slam` subcommands read alike: the scenes to run on, `_info.txt`, the ground-truth
//! poses, the association file, and a pose's inverse.

use std::path::{Path, PathBuf};

use anyhow::{Context as _, Result, bail};
use schema::sequence::{self, SequenceInfo};
use schema::slam::Association;
use schema::{DatasetLayout, FrameFile, Pose};

/// The scenes a command runs on: `scenes` when given, otherwise every scene folder under
/// `data/` that holds `sequence/_info.txt`.
pub(super) fn select_scenes(layout: &DatasetLayout, scenes: &[String]) -> Result<Vec<String>> {
    if !scenes.is_empty() {
        return Ok(scenes.to_vec());
    }
    let found: Vec<String> = layout
        .scenes_on_disk()?
        .into_iter()
        .filter(|s| layout.info_txt(s).is_file())
        .collect();
    if found.is_empty() {
        bail!(
            "{}: no scene folder holds sequence/{} (render a sequence first)",
            layout.data_dir().display(),
            SequenceInfo::FILE_NAME
        );
    }
    Ok(found)
}

/// A scene's `_info.txt`, with at least one frame.
pub(super) fn read_info(layout: &DatasetLayout, scene: &str) -> Result<SequenceInfo> {
    let path = layout.info_txt(scene);
    let info = SequenceInfo::read(&path).with_context(|| format!("scene {scene}"))?;
    if info.num_frames == 0 {
        bail!(
            "{}: m_frames.size is 0: the sequence has no frames",
            path.display()
        );
    }
    Ok(info)
}

/// An error unless `path` is a file: frame `frame` of the `total` frames of `_info.txt`.
pub(super) fn require_frame_file(path: &Path, frame: usize, total: usize) -> Result<()> {
    if !path.is_file() {
        bail!(
            "{}: missing (frame {frame} of the {total} frames listed in _info.txt)",
            path.display()
        );
    }
    Ok(())
}

/// The ground-truth `pose.txt` of each of `frames`.
pub(super) fn read_gt_poses(
    layout: &DatasetLayout,
    scene: &str,
    frames: impl IntoIterator<Item = usize>,
    total: usize,
) -> Result<Vec<Pose>> {
    frames
        .into_iter()
        .map(|frame| {
            let path = layout.frame_file(scene, frame, FrameFile::Pose);
            require_frame_file(&path, frame, total)?;
            Ok(sequence::read_pose_txt(&path)?)
        })
        .collect()
}

/// A scene's `association.txt` (written by `slam export`) with the frame index of every line,
/// each below `total`.
pub(super) fn read_association(
    layout: &DatasetLayout,
    scene: &str,
    total: usize,
) -> Result<(PathBuf, Association, Vec<usize>)> {
    let path = layout.association_txt(scene);
    if !path.is_file() {
        bail!(
            "{}: missing (write it with `replica-ssg slam export --dataset {} --scene {scene}`)",
            path.display(),
            layout.root().display()
        );
    }
    let association = Association::read(&path)?;
    let mut frames = Vec::with_capacity(association.lines.len());
    for (k, line) in association.lines.iter().enumerate() {
        match line.frame_index() {
            Some(frame) if frame < total => frames.push(frame),
            _ => bail!(
                "{}: entry {}: expected a colour image `sequence/frame-XXXXXX.color.jpg` of one of the {total} frames, found {:?}",
                path.display(),
                k + 1,
                line.rgb
            ),
        }
    }
    Ok((path, association, frames))
}

/// `a^-1`.
pub(super) fn inverse(a: &Pose) -> Pose {
    let rt = a.rotation.transpose();
    Pose {
        rotation: rt,
        translation: -(rt * a.translation),
    }
}
