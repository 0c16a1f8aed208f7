//! A scan's `semseg.v2.json` (docs/3rscan.md section 3): per object (`segGroups`), its
//! `objectId`, `label`, the mesh segments it is made of and its oriented box (`obb`).

use std::path::Path;

use serde_json::{Map, Value};

use crate::error::Result;
use crate::io::{self, JsonNode, JsonStyle};

/// One `segGroups` entry.
#[derive(Clone, Debug, PartialEq)]
pub struct SemsegGroup {
    /// `id`.
    pub id: u32,
    /// `objectId` (the `objects.json` id).
    pub object_id: u32,
    /// `label` (3DSSG class).
    pub label: String,
    /// `segments`: segment ids of the over-segmentation.
    pub segments: Vec<u32>,
    /// `obb.centroid`, metres.
    pub centroid: [f64; 3],
    /// `obb.axesLengths`: full edge lengths along the three axes, metres.
    pub axes_lengths: [f64; 3],
    /// `obb.normalizedAxes`: the three unit axes, one after the other.
    pub normalized_axes: [f64; 9],
}

/// The contents of `semseg.v2.json`.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct SemsegFile {
    /// `sceneId` (3RScan writes `tangonet.<scan>`).
    pub scene_id: String,
    /// `segGroups` in file order.
    pub groups: Vec<SemsegGroup>,
}

impl SemsegFile {
    /// File name inside a scan folder.
    pub const FILE_NAME: &'static str = "semseg.v2.json";

    /// Parses the JSON text; `path` is used in messages. Other keys are ignored.
    ///
    /// # Errors
    /// Syntax or shape errors naming the file and the JSON path.
    pub fn from_json_str(text: &str, path: &Path) -> Result<Self> {
        io::decode_json_str(text, path, |value, path| {
            let root = JsonNode::root(value, path);
            let groups = root
                .field("segGroups")?
                .elements()?
                .iter()
                .map(|group| {
                    let obb = group.field("obb")?;
                    let segments = match group.object()?.get("segments") {
                        None => Vec::new(),
                        Some(_) => group
                            .field("segments")?
                            .elements()?
                            .iter()
                            .map(JsonNode::u32)
                            .collect::<Result<Vec<_>>>()?,
                    };
                    Ok(SemsegGroup {
                        id: group.field("id")?.u32()?,
                        object_id: group.field("objectId")?.u32()?,
                        label: group.field("label")?.str()?.to_owned(),
                        segments,
                        centroid: obb.field("centroid")?.f64_array()?,
                        axes_lengths: obb.field("axesLengths")?.f64_array()?,
                        normalized_axes: obb.field("normalizedAxes")?.f64_array()?,
                    })
                })
                .collect::<Result<Vec<_>>>()?;
            let scene_id = match root.object()?.get("sceneId") {
                Some(_) => root.field("sceneId")?.str()?.to_owned(),
                None => String::new(),
            };
            Ok(Self { scene_id, groups })
        })
    }

    /// Reads the file.
    ///
    /// # Errors
    /// Read, syntax or shape errors naming the file.
    pub fn read(path: &Path) -> Result<Self> {
        Self::from_json_str(&io::read_text(path)?, path)
    }

    /// The document.
    #[must_use]
    pub fn to_json(&self) -> Value {
        let floats =
            |values: &[f64]| Value::Array(values.iter().map(|&v| io::float_value(v)).collect());
        let groups = self
            .groups
            .iter()
            .map(|group| {
                let mut obb = Map::new();
                obb.insert("centroid".to_owned(), floats(&group.centroid));
                obb.insert("axesLengths".to_owned(), floats(&group.axes_lengths));
                obb.insert("normalizedAxes".to_owned(), floats(&group.normalized_axes));
                let mut entry = Map::new();
                entry.insert("id".to_owned(), Value::from(group.id));
                entry.insert("objectId".to_owned(), Value::from(group.object_id));
                entry.insert("label".to_owned(), Value::String(group.label.clone()));
                entry.insert(
                    "segments".to_owned(),
                    Value::Array(group.segments.iter().map(|&s| Value::from(s)).collect()),
                );
                entry.insert("obb".to_owned(), Value::Object(obb));
                Value::Object(entry)
            })
            .collect();
        let mut root = Map::new();
        root.insert("sceneId".to_owned(), Value::String(self.scene_id.clone()));
        root.insert("segGroups".to_owned(), Value::Array(groups));
        Value::Object(root)
    }

    /// Writes the file atomically (indent 4).
    ///
    /// # Errors
    /// [`crate::SchemaError::Write`].
    pub fn write(&self, path: &Path) -> Result<()> {
        io::write_python_json(path, &self.to_json(), JsonStyle::Indent(4), true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_a_missing_box() {
        let file = SemsegFile {
            scene_id: "tangonet.s1".to_owned(),
            groups: vec![SemsegGroup {
                id: 0,
                object_id: 3,
                label: "chair".to_owned(),
                segments: vec![3],
                centroid: [1.0, 2.0, 0.5],
                axes_lengths: [0.5, 0.5, 1.0],
                normalized_axes: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            }],
        };
        let path = Path::new("semseg.v2.json");
        let text = io::to_python_json(&file.to_json(), JsonStyle::Indent(4));
        assert_eq!(
            SemsegFile::from_json_str(&text, path).expect("parses"),
            file
        );
        let message = SemsegFile::from_json_str(
            r#"{"segGroups": [{"id": 0, "objectId": 1, "label": "x"}]}"#,
            path,
        )
        .expect_err("no obb")
        .to_string();
        assert!(message.contains("obb"), "{message}");
    }
}
