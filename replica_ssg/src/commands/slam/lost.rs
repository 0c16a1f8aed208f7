//! The frames a scene's last `slam import` had no pose for, from `data/<scene>/slam_import.json`
//! (docs/slam.md section 5), for `fross --slam-poses` and `slam error`.

use anyhow::Result;
use schema::DatasetLayout;
use schema::slam::{LostPolicy, SlamImportRecord};

/// What the last import of a scene did with lost frames.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct LostFrames {
    /// The policy (`None`: no record, e.g. poses converted by the published script, so every
    /// frame must have its `slam.pose.txt`).
    pub policy: Option<LostPolicy>,
    /// The lost frames, ascending.
    pub frames: Vec<usize>,
}

impl LostFrames {
    /// Whether `frame` has no `slam.pose.txt` on purpose (lost and skipped).
    #[must_use]
    pub fn is_skipped(&self, frame: usize) -> bool {
        self.policy == Some(LostPolicy::Skip) && self.frames.binary_search(&frame).is_ok()
    }

    /// Whether `frame` was lost (skipped or held): its `slam.pose.txt`, if any, is no estimate.
    #[must_use]
    pub fn is_lost(&self, frame: usize) -> bool {
        self.frames.binary_search(&frame).is_ok()
    }
}

/// Reads the record of `scene`, if there is one.
///
/// # Errors
/// A malformed `slam_import.json` (named, with the place).
pub fn lost_frames(layout: &DatasetLayout, scene: &str) -> Result<LostFrames> {
    let path = layout.slam_import_json(scene);
    if !path.is_file() {
        return Ok(LostFrames::default());
    }
    let record = SlamImportRecord::read(&path)?;
    Ok(LostFrames {
        policy: Some(record.policy),
        frames: record.lost,
    })
}
