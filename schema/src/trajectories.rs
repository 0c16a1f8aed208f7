//! `ReplicaSSG/trajectories.json`: camera keyframes per scene, in habitat-sim's world frame
//! (y up), as `{scene: [{"translation": [x, y, z], "rotation": [w, x, y, z]}]}`.

use std::path::Path;

use glam::{DQuat, DVec3};
use serde_json::{Map, Value};

use crate::error::Result;
use crate::io::{self, JsonNode, JsonStyle};

/// One camera keyframe (colour sensor pose) in habitat world coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Keyframe {
    /// Camera centre in habitat world (metres).
    pub translation: DVec3,
    /// Camera-to-world rotation (`[w, x, y, z]` in the file; not normalised on read, so values
    /// round-trip exactly).
    pub rotation: DQuat,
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
                        let [x, y, z] = keyframe.field("translation")?.f64_array::<3>()?;
                        let [w, qx, qy, qz] = keyframe.field("rotation")?.f64_array::<4>()?;
                        Ok(Keyframe {
                            translation: DVec3::new(x, y, z),
                            rotation: DQuat::from_xyzw(qx, qy, qz, w),
                        })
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
                    let t = keyframe.translation;
                    let q = keyframe.rotation;
                    let mut entry = Map::new();
                    entry.insert("translation".to_owned(), floats(&[t.x, t.y, t.z]));
                    entry.insert("rotation".to_owned(), floats(&[q.w, q.x, q.y, q.z]));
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
