//! What a panel asks the app to do.

use schema::Pose;

/// Something a panel asks the app to do (camera and screen changes live in the app).
#[derive(Clone, Debug, Default)]
pub enum Action {
    /// Nothing.
    #[default]
    None,
    /// Open another scene.
    OpenScene(String),
    /// Show the scene picker.
    ShowPicker,
    /// Move the camera to look at an object.
    LookAt(u32),
    /// Select an object (highlighted in 3D).
    Select(u32),
    /// Put the camera at a pose.
    JumpTo(Pose),
    /// Play these poses.
    Preview(Vec<Pose>),
}
