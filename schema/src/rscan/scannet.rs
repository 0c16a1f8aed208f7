//! FROSS's `3DSSG_subset/3dssg_to_scannet.json` (docs/3rscan.md section 5): `3DSSG2NYUv2` maps
//! every 3DSSG class name to an NYUv2/ScanNet class, `ScanNet_list` holds the 20 ScanNet
//! classes FROSS evaluates and `ScanNet_rel` the 7 support predicates.

use std::path::Path;

use serde_json::{Map, Value};

use crate::error::{Result, SchemaError};
use crate::io::{self, JsonNode, JsonStyle};

/// The 20 ScanNet classes of `ScanNet_list`, in file order (class index = position).
pub const SCANNET20_CLASSES: [&str; 20] = [
    "bathtub",
    "bed",
    "bookshelf",
    "cabinet",
    "chair",
    "counter",
    "curtain",
    "desk",
    "door",
    "floor",
    "otherfurniture",
    "picture",
    "refridgerator",
    "shower curtain",
    "sink",
    "sofa",
    "table",
    "toilet",
    "wall",
    "window",
];

/// The 7 predicates of `ScanNet_rel`, in file order (predicate index = position).
pub const SCANNET_PREDICATES: [&str; 7] = [
    "attached to",
    "build in",
    "connected to",
    "hanging on",
    "part of",
    "standing on",
    "supported by",
];

/// The contents of `3dssg_to_scannet.json`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScanNetMapping {
    /// `3DSSG2NYUv2` in file order: 3DSSG class -> NYUv2 class.
    pub nyu_of_3dssg: Vec<(String, String)>,
    /// `ScanNet_list`.
    pub scannet_list: Vec<String>,
    /// `ScanNet_rel`.
    pub scannet_rel: Vec<String>,
}

/// What a 3DSSG label maps to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScanNetClass {
    /// The 0-based index into `ScanNet_list`.
    Class(usize),
    /// The label maps to an NYUv2 class outside `ScanNet_list` (FROSS's `-1`).
    Outside,
    /// The label is not a key of `3DSSG2NYUv2` (the published scripts stop with a `KeyError`).
    Unmapped,
}

impl ScanNetMapping {
    /// File name inside `3DSSG_subset/`.
    pub const FILE_NAME: &'static str = "3dssg_to_scannet.json";

    /// What `label` maps to.
    #[must_use]
    pub fn class_of(&self, label: &str) -> ScanNetClass {
        let Some((_, nyu)) = self.nyu_of_3dssg.iter().find(|(key, _)| key == label) else {
            return ScanNetClass::Unmapped;
        };
        self.scannet_list
            .iter()
            .position(|class| class == nyu)
            .map_or(ScanNetClass::Outside, ScanNetClass::Class)
    }

    /// The index of `predicate` in `ScanNet_rel`.
    #[must_use]
    pub fn predicate_index(&self, predicate: &str) -> Option<usize> {
        self.scannet_rel.iter().position(|name| name == predicate)
    }

    /// Parses the JSON text; `path` is used in messages.
    ///
    /// # Errors
    /// Syntax or shape errors naming the file and the JSON path; [`SchemaError::Invalid`] for an
    /// empty `ScanNet_list` or `ScanNet_rel`.
    pub fn from_json_str(text: &str, path: &Path) -> Result<Self> {
        io::decode_json_str(text, path, Self::from_json)
    }

    /// Decodes a parsed document.
    ///
    /// # Errors
    /// As [`Self::from_json_str`].
    pub fn from_json(value: &Value, path: &Path) -> Result<Self> {
        let root = JsonNode::root(value, path);
        let nyu_of_3dssg = root
            .field("3DSSG2NYUv2")?
            .entries()?
            .into_iter()
            .map(|(key, node)| Ok((key.to_owned(), node.str()?.to_owned())))
            .collect::<Result<Vec<_>>>()?;
        let names = |key: &str| -> Result<Vec<String>> {
            let node = root.field(key)?;
            let names = node
                .elements()?
                .iter()
                .map(|n| n.str().map(str::to_owned))
                .collect::<Result<Vec<_>>>()?;
            if names.is_empty() {
                return Err(SchemaError::Invalid {
                    place: format!("$.{key}"),
                    line_column: None,
                    message: "expected at least one name".to_owned(),
                    path: path.to_path_buf(),
                });
            }
            Ok(names)
        };
        Ok(Self {
            nyu_of_3dssg,
            scannet_list: names("ScanNet_list")?,
            scannet_rel: names("ScanNet_rel")?,
        })
    }

    /// Reads the file.
    ///
    /// # Errors
    /// Read, syntax or shape errors naming the file.
    pub fn read(path: &Path) -> Result<Self> {
        Self::from_json_str(&io::read_text(path)?, path)
    }

    /// The document, keys in the published order.
    #[must_use]
    pub fn to_json(&self) -> Value {
        let mut nyu = Map::new();
        for (key, value) in &self.nyu_of_3dssg {
            nyu.insert(key.clone(), Value::String(value.clone()));
        }
        let list =
            |names: &[String]| Value::Array(names.iter().cloned().map(Value::String).collect());
        let mut root = Map::new();
        root.insert("3DSSG2NYUv2".to_owned(), Value::Object(nyu));
        root.insert("ScanNet_list".to_owned(), list(&self.scannet_list));
        root.insert("ScanNet_rel".to_owned(), list(&self.scannet_rel));
        Value::Object(root)
    }

    /// Writes the file atomically (indent 4, as published).
    ///
    /// # Errors
    /// [`SchemaError::Write`].
    pub fn write(&self, path: &Path) -> Result<()> {
        io::write_python_json(path, &self.to_json(), JsonStyle::Indent(4), false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classes_outside_and_unmapped() {
        let text = r#"{"3DSSG2NYUv2": {"armchair": "chair", "cup": "otherprop"},
            "ScanNet_list": ["bathtub", "chair"], "ScanNet_rel": ["standing on"]}"#;
        let mapping = ScanNetMapping::from_json_str(text, Path::new("m.json")).expect("parses");
        assert_eq!(mapping.class_of("armchair"), ScanNetClass::Class(1));
        assert_eq!(mapping.class_of("cup"), ScanNetClass::Outside);
        assert_eq!(mapping.class_of("vent"), ScanNetClass::Unmapped);
        assert_eq!(mapping.predicate_index("standing on"), Some(0));
        let text = r#"{"3DSSG2NYUv2": {}, "ScanNet_list": [], "ScanNet_rel": ["x"]}"#;
        let message = ScanNetMapping::from_json_str(text, Path::new("m.json"))
            .expect_err("empty list")
            .to_string();
        assert!(message.contains("$.ScanNet_list"), "{message}");
    }
}
