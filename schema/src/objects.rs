//! `ReplicaSSG/objects.json`: the Replica class label of every instance id of every scene.

use serde_json::{Map, Value};

use crate::error::Result;
use crate::info_semantic::InfoSemantic;
use crate::io::{self, JsonNode, JsonStyle};
use crate::mapping::UNKNOWN_CLASS;

/// An instance id: the `object_id` of a `mesh_semantic.ply` face, an index of
/// `info_semantic.json`'s `id_to_label`, a pixel of the instance image. 0 is void.
#[derive(
    Clone,
    Copy,
    Debug,
    PartialEq,
    Eq,
    PartialOrd,
    Ord,
    Hash,
    Default,
    serde::Serialize,
    serde::Deserialize,
)]
#[serde(transparent)]
pub struct InstanceId(pub u32);

impl std::fmt::Display for InstanceId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

/// One entry of a scan's `objects`: `{"label": replica_class, "id": "7"}`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ObjectEntry {
    /// The instance id (a string in the file).
    pub id: InstanceId,
    /// The Replica class, `"unknown"` for ids without an object.
    pub label: String,
}

/// The objects of one scene.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct ScanObjects {
    /// Scene name, e.g. `room_0`.
    pub scan: String,
    /// One entry per instance id, in file order (by id in the published file).
    pub objects: Vec<ObjectEntry>,
}

io::impl_scan_items!(
    ScanObjects { objects: ObjectEntry },
    key: "objects",
    file: "objects.json",
    style: JsonStyle::Indent(4),
    decode: decode_object,
    encode: encode_object,
);

impl ScanObjects {
    /// The label of `id`, if the scene lists it.
    #[must_use]
    pub fn label_of(&self, id: InstanceId) -> Option<&str> {
        // Published scans list ids 0..n in order: try the direct index first.
        let direct = usize::try_from(id.0)
            .ok()
            .and_then(|index| self.objects.get(index))
            .filter(|entry| entry.id == id);
        direct
            .or_else(|| self.objects.iter().find(|entry| entry.id == id))
            .map(|entry| entry.label.as_str())
    }

    /// The objects of a scene as the published `extract_objects.py` builds them: one entry per
    /// index of `id_to_label`, labelled with the `class_name` of the object with that id, or
    /// `"unknown"` when `objects` has no such id.
    #[must_use]
    pub fn from_info_semantic(scan: &str, info: &InfoSemantic) -> Self {
        let mut labels = vec![UNKNOWN_CLASS; info.id_to_label.len()];
        for object in &info.objects {
            if let Some(slot) = usize::try_from(object.id)
                .ok()
                .and_then(|index| labels.get_mut(index))
            {
                *slot = object.class_name.as_str();
            }
        }
        Self {
            scan: scan.to_owned(),
            objects: labels
                .into_iter()
                .zip(0_u32..)
                .map(|(label, id)| ObjectEntry {
                    id: InstanceId(id),
                    label: label.to_owned(),
                })
                .collect(),
        }
    }
}

/// The contents of `objects.json` (file name [`ObjectsFile::FILE_NAME`] inside `ReplicaSSG/`;
/// printed with indent 4 and no trailing newline, as published).
pub type ObjectsFile = io::ScansFile<ScanObjects>;

/// One object of a scan: `{"label": ..., "id": "7"}`.
fn decode_object(object: &JsonNode<'_>) -> Result<ObjectEntry> {
    let label = object.field("label")?.str()?.to_owned();
    let id = parse_id_string(&object.field("id")?)?;
    Ok(ObjectEntry { id, label })
}

/// The JSON of one object, `label` first as published.
fn encode_object(object: &ObjectEntry) -> Value {
    let mut entry = Map::new();
    entry.insert("label".to_owned(), Value::String(object.label.clone()));
    entry.insert("id".to_owned(), Value::String(object.id.0.to_string()));
    Value::Object(entry)
}

/// Parses an id written as a decimal string (`"7"`), as `objects.json` does.
fn parse_id_string(node: &JsonNode<'_>) -> Result<InstanceId> {
    const EXPECTED: &str = "a decimal instance id string such as \"7\"";
    let Some(text) = node.value().as_str() else {
        return Err(node.error(EXPECTED));
    };
    let canonical = !text.is_empty()
        && text.bytes().all(|byte| byte.is_ascii_digit())
        && (text == "0" || !text.starts_with('0'));
    match text.parse::<u32>() {
        Ok(id) if canonical => Ok(InstanceId(id)),
        _ => Err(node.error(EXPECTED)),
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    #[test]
    fn id_must_be_a_decimal_string() {
        let text = r#"{"scans": [{"scan": "a", "objects": [{"label": "x", "id": "07"}]}]}"#;
        let message = ObjectsFile::from_json_str(text, Path::new("objects.json"))
            .unwrap_err()
            .to_string();
        assert!(message.contains("$.scans[0].objects[0].id"), "{message}");
        assert!(message.contains("objects.json"), "{message}");
    }

    #[test]
    fn label_lookup() {
        let text = r#"{"scans": [{"scan": "a", "objects": [{"label": "unknown", "id": "0"},
            {"label": "chair", "id": "1"}, {"label": "cup", "id": "5"}]}]}"#;
        let file = ObjectsFile::from_json_str(text, Path::new("objects.json")).unwrap();
        let scan = file.scan("a").unwrap();
        assert_eq!(scan.label_of(InstanceId(1)), Some("chair"));
        assert_eq!(scan.label_of(InstanceId(5)), Some("cup"));
        assert_eq!(scan.label_of(InstanceId(2)), None);
    }
}
