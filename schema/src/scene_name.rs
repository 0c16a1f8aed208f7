//! The scene name rule, shared by the dataset layout (`data/<scene>/`) and the split lists.

/// The longest scene name the toolkit writes or reads, in bytes.
pub const MAX_SCENE_NAME_BYTES: usize = 128;

/// The one rule for a valid scene name, checked by every writer of a file that names scenes
/// (`synth`, `render`, the split lists) and accepted by every reader: 1 to
/// [`MAX_SCENE_NAME_BYTES`] ASCII letters, digits, `_`, `-` and `.`, not starting with `.` or
/// `-`. Every published ReplicaSSG scene (`room_0`, `frl_apartment_0`, ...) passes. Such a name
/// is one folder `data/<scene>/`, one line of a split file and the `<scene>` of a 2DSG file name
/// `<scene>-<frame:06>.jpg`.
///
/// # Errors
/// What is wrong with the name, for a message that also names the file or argument.
pub fn check_scene_name(name: &str) -> std::result::Result<(), String> {
    if name.is_empty() {
        return Err("a scene name must not be empty".to_owned());
    }
    if name.len() > MAX_SCENE_NAME_BYTES {
        return Err(format!(
            "a scene name has at most {MAX_SCENE_NAME_BYTES} bytes, found {}",
            name.len()
        ));
    }
    if name.starts_with(['.', '-']) {
        return Err(format!(
            "a scene name must not start with `.` or `-`: {name:?}"
        ));
    }
    if let Some(bad) = name
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.')))
    {
        return Err(format!(
            "a scene name holds only ASCII letters, digits, `_`, `-` and `.`, found {bad:?} in {name:?}"
        ));
    }
    Ok(())
}
