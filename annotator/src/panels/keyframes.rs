//! Camera path keyframes: add (K), list, delete, reorder, jump to, preview the interpolated
//! path with the renderer's trajectory code; saved to `trajectories.json` (habitat frame,
//! rotation `w, x, y, z`).

use annotator_model::AnnotatorState;
use annotator_model::camera::FlyCamera;
use schema::{Keyframe, Pose};

use super::action::Action;

/// Poses of the interpolated path through `keyframes` (smooth, no jitter), as the published
/// sequences are budgeted (60 fps, 60 s, 150 s for apartment_0).
///
/// # Errors
/// The trajectory code's message (for instance fewer than two keyframes).
pub fn path_poses(
    scene: &str,
    keyframes: &[Keyframe],
    samples: usize,
) -> Result<Vec<Pose>, String> {
    let options = renderer::trajectory::TrajectoryOptions::published(scene);
    renderer::trajectory::interpolate(keyframes, &options, samples)
        .map_err(|e| annotator_model::error_chain(&e))
}

/// The keyframes panel.
pub fn keyframes_ui(ui: &mut egui::Ui, state: &mut AnnotatorState, camera: &FlyCamera) -> Action {
    let mut action = Action::None;
    let keyframes = state.keyframes();
    ui.label(format!(
        "{} keyframes, saved to trajectories.json",
        keyframes.len()
    ));
    ui.horizontal(|ui| {
        if ui.button("Add keyframe (K)").clicked() {
            state.add_keyframe(&camera.pose());
        }
        if ui
            .add_enabled(keyframes.len() >= 2, egui::Button::new("Preview path"))
            .clicked()
        {
            let scene = state.scene_name().unwrap_or_default().to_owned();
            match path_poses(&scene, &keyframes, 600) {
                Ok(poses) => action = Action::Preview(poses),
                Err(e) => state.message = Some(Err(format!("cannot preview: {e}"))),
            }
        }
    });
    let mut delete = None;
    let mut up = None;
    let mut down = None;
    egui::ScrollArea::vertical()
        .id_salt("keyframes")
        .show(ui, |ui| {
            egui::Grid::new("keyframe_table")
                .striped(true)
                .num_columns(2)
                .show(ui, |ui| {
                    for (i, k) in keyframes.iter().enumerate() {
                        let [x, y, z] = k.translation.to_array();
                        ui.label(format!("#{i}  ({x:.2}, {y:.2}, {z:.2})"));
                        ui.horizontal(|ui| {
                            if ui
                                .small_button("Go")
                                .on_hover_text("jump to this keyframe")
                                .clicked()
                            {
                                match renderer::trajectory::pose_from_keyframe(k) {
                                    Some(pose) => action = Action::JumpTo(pose),
                                    None => {
                                        state.message = Some(Err(format!(
                                            "keyframe {i} has a zero rotation quaternion"
                                        )));
                                    }
                                }
                            }
                            if ui
                                .add_enabled(i > 0, egui::Button::new("Up").small())
                                .clicked()
                            {
                                up = Some(i);
                            }
                            if ui
                                .add_enabled(
                                    i + 1 < keyframes.len(),
                                    egui::Button::new("Down").small(),
                                )
                                .clicked()
                            {
                                down = Some(i);
                            }
                            if ui.small_button("Remove").clicked() {
                                delete = Some(i);
                            }
                        });
                        ui.end_row();
                    }
                });
        });
    if let Some(i) = delete {
        state.delete_keyframe(i);
    }
    if let Some(i) = up {
        state.move_keyframe(i, true);
    }
    if let Some(i) = down {
        state.move_keyframe(i, false);
    }
    action
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn preview_path_runs_from_the_first_keyframe_to_the_last() {
        let a = Keyframe::from_arrays([0.0, 1.5, 0.0], [1.0, 0.0, 0.0, 0.0]);
        // 90 degrees about habitat y: (w, x, y, z) = (cos 45, 0, sin 45, 0).
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let b = Keyframe::from_arrays([2.0, 1.5, -1.0], [h, 0.0, h, 0.0]);
        let poses = path_poses("synth_0", &[a, b], 11).unwrap();
        assert_eq!(poses.len(), 11);
        for (pose, k) in [(poses[0], a), (poses[10], b)] {
            let expected = renderer::trajectory::pose_from_keyframe(&k).unwrap();
            assert!((pose.translation - expected.translation).length() < 1e-9);
            assert!(pose.rotation.abs_diff_eq(expected.rotation, 1e-9));
        }
        assert!(
            path_poses("synth_0", &[a], 11).is_err(),
            "one keyframe is not a path"
        );
    }
}
