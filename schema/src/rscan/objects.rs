//! 3DSSG's `objects.json` (docs/3rscan.md section 2): per scan, every annotated object with its
//! instance `id` (a string holding an integer), its 3DSSG class `label` and its `ply_color`
//! (`"#rrggbb"`, the colour of its vertices in `labels.instances.annotated.v2.ply`).
//!
//! rio_renderer matches rendered colours to instances through `ply_color`, not through the
//! PLY's `objectId`; FROSS maps `label` through `3DSSG2NYUv2` to the ScanNet classes.

use serde_json::{Map, Value};

use crate::error::Result;
use crate::io::{self, JsonNode, JsonStyle};
use crate::objects::InstanceId;

/// One object of a scan.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SsgObject {
    /// Instance id (`"id"`, a decimal string in the file; the PLY's `objectId`).
    pub id: InstanceId,
    /// `"global_id"` (a decimal string), when present.
    pub global_id: Option<String>,
    /// 3DSSG class name (a key of `3DSSG2NYUv2`).
    pub label: String,
    /// `"ply_color"`: the object's vertex colour in the label PLY.
    pub ply_color: [u8; 3],
    /// `"nyu40"`, `"eigen13"`, `"rio27"` class ids (decimal strings), when present.
    pub nyu40: Option<String>,
    /// See [`SsgObject::nyu40`].
    pub eigen13: Option<String>,
    /// See [`SsgObject::nyu40`].
    pub rio27: Option<String>,
}

/// The objects of one scan.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct SsgScanObjects {
    /// Scan id (the folder name under `data/`).
    pub scan: String,
    /// Objects in file order.
    pub objects: Vec<SsgObject>,
}

io::impl_scan_items!(
    SsgScanObjects { objects: SsgObject },
    key: "objects",
    file: "objects.json",
    style: JsonStyle::Compact,
    decode: decode_object,
    encode: encode_object,
);

impl SsgScanObjects {
    /// The object with instance id `id`.
    #[must_use]
    pub fn object(&self, id: InstanceId) -> Option<&SsgObject> {
        self.objects.iter().find(|object| object.id == id)
    }
}

/// The contents of 3DSSG's `objects.json` (file name [`SsgObjectsFile::FILE_NAME`], in `3DSSG/`,
/// and in `data/` where rio_renderer reads it; printed as Python's `json.dump` without indent).
/// Keys other than those of [`SsgObject`] (`attributes`, `affordances`, `symmetry`, ...) are
/// ignored.
pub type SsgObjectsFile = io::ScansFile<SsgScanObjects>;

/// `"#rrggbb"` (either case) to RGB.
fn parse_hex_color(text: &str) -> Option<[u8; 3]> {
    let hex = text.strip_prefix('#')?;
    if hex.len() != 6 || !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
        return None;
    }
    let byte = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).ok();
    Some([byte(0)?, byte(2)?, byte(4)?])
}

/// RGB to `"#rrggbb"` (lower case, as 3DSSG writes it).
#[must_use]
pub fn hex_color(rgb: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", rgb[0], rgb[1], rgb[2])
}

/// A key that may be absent, holding a string when present.
fn optional(node: &JsonNode<'_>, key: &str) -> Result<Option<String>> {
    match node.object()?.get(key) {
        None => Ok(None),
        Some(_) => Ok(Some(node.field(key)?.str()?.to_owned())),
    }
}

/// One object of a scan.
///
/// # Errors
/// Shape errors naming the file and the JSON path: an `id` that is not a decimal string, a
/// `ply_color` that is not `"#rrggbb"`, a missing `label`.
fn decode_object(object: &JsonNode<'_>) -> Result<SsgObject> {
    let id_node = object.field("id")?;
    let id = id_node
        .str()?
        .parse::<u32>()
        .map_err(|_| id_node.error("a decimal instance id string"))?;
    let color_node = object.field("ply_color")?;
    let ply_color = parse_hex_color(color_node.str()?)
        .ok_or_else(|| color_node.error("a colour \"#rrggbb\""))?;
    Ok(SsgObject {
        id: InstanceId(id),
        global_id: optional(object, "global_id")?,
        label: object.field("label")?.str()?.to_owned(),
        ply_color,
        nyu40: optional(object, "nyu40")?,
        eigen13: optional(object, "eigen13")?,
        rio27: optional(object, "rio27")?,
    })
}

/// The JSON of one object: `id`, `global_id`, `label`, `ply_color`, `nyu40`, `eigen13`, `rio27`
/// (absent optional keys left out).
fn encode_object(object: &SsgObject) -> Value {
    let mut entry = Map::new();
    entry.insert("id".to_owned(), Value::String(object.id.0.to_string()));
    if let Some(global_id) = &object.global_id {
        entry.insert("global_id".to_owned(), Value::String(global_id.clone()));
    }
    entry.insert("label".to_owned(), Value::String(object.label.clone()));
    entry.insert(
        "ply_color".to_owned(),
        Value::String(hex_color(object.ply_color)),
    );
    for (key, value) in [
        ("nyu40", &object.nyu40),
        ("eigen13", &object.eigen13),
        ("rio27", &object.rio27),
    ] {
        if let Some(value) = value {
            entry.insert(key.to_owned(), Value::String(value.clone()));
        }
    }
    Value::Object(entry)
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    #[test]
    fn round_trip_and_errors() {
        let path = Path::new("objects.json");
        let text = r##"{"scans": [{"scan": "s1", "objects": [{"id": "3", "label": "chair", "ply_color": "#AEC7e8", "attributes": {}, "nyu40": "5"}]}]}"##;
        let file = SsgObjectsFile::from_json_str(text, path).expect("parses");
        let object = &file.scans[0].objects[0];
        assert_eq!(object.id, InstanceId(3));
        assert_eq!(object.ply_color, [0xae, 0xc7, 0xe8]);
        assert_eq!(object.nyu40.as_deref(), Some("5"));
        let again = SsgObjectsFile::from_json_str(
            &io::to_python_json(&file.to_json(), JsonStyle::Compact),
            path,
        )
        .expect("round trip");
        assert_eq!(again, file);
        let bad = r##"{"scans": [{"scan": "s1", "objects": [{"id": 3, "label": "chair", "ply_color": "#aec7e8"}]}]}"##;
        let message = SsgObjectsFile::from_json_str(bad, path)
            .expect_err("numeric id")
            .to_string();
        assert!(message.contains("$.scans[0].objects[0].id"), "{message}");
        let bad = r#"{"scans": [{"scan": "s1", "objects": [{"id": "3", "label": "chair", "ply_color": "aec7e8"}]}]}"#;
        let message = SsgObjectsFile::from_json_str(bad, path)
            .expect_err("colour without #")
            .to_string();
        assert!(message.contains("#rrggbb"), "{message}");
    }
}
