//! `ReplicaSSG/trajectories.json`: camera keyframes per scene, in habitat-sim's world frame
//! (y up), as `{scene: [{"translation": [x, y, z], "rotation": [w, x, y, z]}]}`.

use std::path::Path;

use glam::{DQuat, DVec3};
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use crate::error::Result;
use crate::io::{self, JsonNode, JsonStyle};

/// One camera keyframe (colour sensor pose) in habitat world coordinates: the one keyframe type
/// of the workspace (the renderer's trajectories, `synth`'s paths and the annotator use it;
/// the conversion to a `pose.txt` pose is `renderer::trajectory`'s). With serde it is the file's
/// record, `{"translation": [x, y, z], "rotation": [w, x, y, z]}`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(from = "KeyframeRecord", into = "KeyframeRecord")]
pub struct Keyframe {
    /// Camera centre in habitat world (metres).
    pub translation: DVec3,
    /// Camera-to-world rotation (`[w, x, y, z]` in the file; not normalised on read, so values
    /// round-trip exactly).
    pub rotation: DQuat,
}

impl Keyframe {
    /// The rotation as stored in the file, `[w, x, y, z]`.
    #[must_use]
    pub fn rotation_wxyz(&self) -> [f64; 4] {
        let q = self.rotation;
        [q.w, q.x, q.y, q.z]
    }

    /// A keyframe from a translation and a `[w, x, y, z]` rotation, as the file stores them.
    #[must_use]
    pub fn from_arrays(translation: [f64; 3], rotation_wxyz: [f64; 4]) -> Self {
        let [w, x, y, z] = rotation_wxyz;
        Self {
            translation: DVec3::from_array(translation),
            rotation: DQuat::from_xyzw(x, y, z, w),
        }
    }
}

/// The serde form of a [`Keyframe`]: the file's record.
#[derive(Serialize, Deserialize)]
struct KeyframeRecord {
    translation: [f64; 3],
    rotation: [f64; 4],
}

impl From<KeyframeRecord> for Keyframe {
    fn from(record: KeyframeRecord) -> Self {
        Self::from_arrays(record.translation, record.rotation)
    }
}

impl From<Keyframe> for KeyframeRecord {
    fn from(keyframe: Keyframe) -> Self {
        Self {
            translation: keyframe.translation.to_array(),
            rotation: keyframe.rotation_wxyz(),
        }
    }
}

/// The keyframes of one scene.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct SceneTrajectory {
    /// Scene name.
    pub scene: String,
    /// Keyframes in order.
    pub keyframes: Vec<Keyframe>,
}

/// The contents of `trajectories.json`; scenes in file order.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Trajectories {
    /// One entry per scene, in file order.
    pub scenes: Vec<SceneTrajectory>,
}

impl Trajectories {
    /// File name inside `ReplicaSSG/`.
    pub const FILE_NAME: &'static str = "trajectories.json";

    /// The keyframes of `scene`.
    #[must_use]
    pub fn scene(&self, scene: &str) -> Option<&SceneTrajectory> {
        self.scenes.iter().find(|entry| entry.scene == scene)
    }

    /// The keyframes of `scene`, empty when the file has no such scene.
    #[must_use]
    pub fn keyframes_of(&self, scene: &str) -> &[Keyframe] {
        self.scene(scene)
            .map_or(&[], |entry| entry.keyframes.as_slice())
    }

    /// Removes `scene` (the others keep their order). Returns whether it was there.
    pub fn remove_scene(&mut self, scene: &str) -> bool {
        let before = self.scenes.len();
        self.scenes.retain(|entry| entry.scene != scene);
        self.scenes.len() != before
    }

    /// Sets (or appends) the keyframes of `scene`.
    pub fn set_scene(&mut self, scene: &str, keyframes: Vec<Keyframe>) {
        if let Some(entry) = self.scenes.iter_mut().find(|entry| entry.scene == scene) {
            entry.keyframes = keyframes;
        } else {
            self.scenes.push(SceneTrajectory {
                scene: scene.to_owned(),
                keyframes,
            });
        }
    }

    /// Parses the JSON text; `path` is used in messages.
    ///
    /// # Errors
    /// Syntax or shape errors naming the file and the JSON path.
    pub fn from_json_str(text: &str, path: &Path) -> Result<Self> {
        io::decode_json_str(text, path, Self::from_json)
    }

    /// Decodes a parsed document.
    ///
    /// # Errors
    /// Shape errors naming the file and the JSON path.
    pub fn from_json(value: &Value, path: &Path) -> Result<Self> {
        let root = JsonNode::root(value, path);
        let scenes = root
            .entries()?
            .into_iter()
            .map(|(scene, node)| {
                let keyframes = node
                    .elements()?
                    .iter()
                    .map(|keyframe| {
                        Ok(Keyframe::from_arrays(
                            keyframe.field("translation")?.f64_array::<3>()?,
                            keyframe.field("rotation")?.f64_array::<4>()?,
                        ))
                    })
                    .collect::<Result<Vec<_>>>()?;
                Ok(SceneTrajectory {
                    scene: scene.to_owned(),
                    keyframes,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self { scenes })
    }

    /// Reads the file.
    ///
    /// # Errors
    /// Read, syntax or shape errors naming the file.
    pub fn read(path: &Path) -> Result<Self> {
        Self::from_json_str(&io::read_text(path)?, path)
    }

    /// The JSON document, scenes in order.
    #[must_use]
    pub fn to_json(&self) -> Value {
        let mut root = Map::new();
        for scene in &self.scenes {
            let keyframes = scene
                .keyframes
                .iter()
                .map(|keyframe| {
                    let mut entry = Map::new();
                    entry.insert(
                        "translation".to_owned(),
                        floats(&keyframe.translation.to_array()),
                    );
                    entry.insert("rotation".to_owned(), floats(&keyframe.rotation_wxyz()));
                    Value::Object(entry)
                })
                .collect();
            root.insert(scene.scene.clone(), Value::Array(keyframes));
        }
        Value::Object(root)
    }

    /// The file's text as published (indent 4, no trailing newline).
    #[must_use]
    pub fn to_json_string(&self) -> String {
        io::to_python_json(&self.to_json(), JsonStyle::Indent(4))
    }

    /// Writes the file atomically.
    ///
    /// # Errors
    /// [`crate::error::SchemaError::Write`].
    pub fn write(&self, path: &Path) -> Result<()> {
        io::write_atomic(path, self.to_json_string().as_bytes())
    }
}

fn floats(values: &[f64]) -> Value {
    Value::Array(values.iter().map(|&v| io::float_value(v)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keyframe_serde_is_the_file_record() {
        let k = Keyframe::from_arrays([1.0, 2.5, -3.0], [0.5, -0.5, 0.5, 0.5]);
        let text = serde_json::to_string(&k).unwrap();
        assert_eq!(
            text,
            r#"{"translation":[1.0,2.5,-3.0],"rotation":[0.5,-0.5,0.5,0.5]}"#
        );
        assert_eq!(serde_json::from_str::<Keyframe>(&text).unwrap(), k);
        assert_eq!(k.rotation.w, 0.5);
        assert_eq!(k.rotation.x, -0.5);
    }

    #[test]
    fn set_and_remove_keep_the_order() {
        let k = Keyframe::from_arrays([0.0; 3], [1.0, 0.0, 0.0, 0.0]);
        let mut t = Trajectories::default();
        t.set_scene("a", vec![k]);
        t.set_scene("b", vec![k, k]);
        t.set_scene("a", vec![k, k, k]);
        assert_eq!(t.keyframes_of("a").len(), 3);
        assert!(t.keyframes_of("c").is_empty());
        assert!(t.remove_scene("a"));
        assert!(!t.remove_scene("a"));
        t.set_scene("a", vec![k]);
        let order: Vec<&str> = t.scenes.iter().map(|s| s.scene.as_str()).collect();
        assert_eq!(order, ["b", "a"]);
    }
}
