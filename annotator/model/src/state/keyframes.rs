//! The camera path of the open scene: its keyframes in `trajectories.json` (habitat frame,
//! rotation `w, x, y, z`), added from the camera, removed and reordered as undoable edits.

use schema::Keyframe;

use super::AnnotatorState;
use crate::history::Edit;

impl AnnotatorState {
    /// Keyframes of the open scene.
    #[must_use]
    pub fn keyframes(&self) -> Vec<Keyframe> {
        let Some(scan) = self.scene_name() else {
            return Vec::new();
        };
        self.docs.trajectories.keyframes_of(scan).to_vec()
    }

    /// Replaces the keyframes of the open scene (one undoable edit).
    pub fn set_keyframes(&mut self, after: Vec<Keyframe>) {
        let Some(scan) = self.scene_name().map(str::to_owned) else {
            return;
        };
        let before = self.keyframes();
        if before == after {
            return;
        }
        self.apply(Edit::Keyframes {
            scan,
            before,
            after,
        });
    }

    /// Appends the camera pose as a keyframe (habitat frame, through the renderer's
    /// trajectory chain).
    pub fn add_keyframe(&mut self, pose: &schema::Pose) {
        let mut k = self.keyframes();
        k.push(renderer::trajectory::keyframe_from_pose(pose));
        self.set_keyframes(k);
    }

    /// Deletes keyframe `index`.
    pub fn delete_keyframe(&mut self, index: usize) {
        let mut k = self.keyframes();
        if index < k.len() {
            k.remove(index);
            self.set_keyframes(k);
        }
    }

    /// Moves keyframe `index` one place up (`up`) or down.
    pub fn move_keyframe(&mut self, index: usize, up: bool) {
        let mut k = self.keyframes();
        let other = if up {
            index.checked_sub(1)
        } else {
            Some(index + 1)
        };
        if let Some(j) = other
            && index < k.len()
            && j < k.len()
        {
            k.swap(index, j);
            self.set_keyframes(k);
        }
    }
}
