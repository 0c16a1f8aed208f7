//! `ReplicaSSG/replica_to_visual_genome.json`: the Replica class to Visual Genome class mapping,
//! the 150 Visual Genome object classes and the 50 predicates.

use std::collections::HashMap;
use std::path::Path;

use serde_json::{Map, Value};

use crate::error::{Result, SchemaError};
use crate::io::{self, JsonNode, JsonStyle};

/// The value of `Replica2VisualGenome` for a Replica class that has no Visual Genome class.
pub const UNKNOWN_CLASS: &str = "unknown";

/// Index of a Visual Genome object class in `VisualGenome_list` (COCO `category_id` is this + 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct ClassIndex(pub usize);

/// Index of a predicate in `VisualGenome_rel`.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(transparent)]
pub struct PredicateIndex(pub usize);

/// What the mapping says about a Replica class.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ClassLookup<'a> {
    /// The class is not a key of `Replica2VisualGenome`.
    Missing,
    /// The class maps to `"unknown"`.
    Unknown,
    /// The class maps to a name that is not in `VisualGenome_list`.
    NotInVisualGenome(&'a str),
    /// The class maps to this Visual Genome class.
    Class(ClassIndex, &'a str),
}

/// The contents of `replica_to_visual_genome.json`.
#[derive(Clone, Debug, PartialEq)]
pub struct ClassMapping {
    replica_to_vg: Vec<(String, String)>,
    vg_classes: Vec<String>,
    vg_predicates: Vec<String>,
    replica_index: HashMap<String, usize>,
    class_index: HashMap<String, usize>,
    predicate_index: HashMap<String, usize>,
}

impl ClassMapping {
    /// File name inside `ReplicaSSG/`.
    pub const FILE_NAME: &'static str = "replica_to_visual_genome.json";

    /// Builds a mapping; `replica_to_vg` is kept in the given order (the file order).
    ///
    /// # Errors
    /// [`SchemaError::Invalid`] (naming `path`) when a Replica class, a Visual Genome class or a
    /// predicate appears twice.
    pub fn new(
        replica_to_vg: Vec<(String, String)>,
        vg_classes: Vec<String>,
        vg_predicates: Vec<String>,
        path: &Path,
    ) -> Result<Self> {
        let replica_index = unique_index(
            replica_to_vg.iter().map(|(replica, _)| replica.as_str()),
            "$.Replica2VisualGenome",
            "Replica class",
            path,
        )?;
        let class_index = unique_index(
            vg_classes.iter().map(String::as_str),
            "$.VisualGenome_list",
            "Visual Genome class",
            path,
        )?;
        let predicate_index = unique_index(
            vg_predicates.iter().map(String::as_str),
            "$.VisualGenome_rel",
            "predicate",
            path,
        )?;
        Ok(Self {
            replica_to_vg,
            vg_classes,
            vg_predicates,
            replica_index,
            class_index,
            predicate_index,
        })
    }

    /// Parses the JSON text of the file; `path` is used in messages.
    ///
    /// # Errors
    /// Syntax, shape or duplicate-name errors naming the file and JSON path.
    pub fn from_json_str(text: &str, path: &Path) -> Result<Self> {
        io::decode_json_str(text, path, Self::from_json)
    }

    /// Decodes a parsed document.
    ///
    /// # Errors
    /// Shape or duplicate-name errors naming the file and JSON path.
    pub fn from_json(value: &Value, path: &Path) -> Result<Self> {
        let root = JsonNode::root(value, path);
        let replica_to_vg = root
            .field("Replica2VisualGenome")?
            .entries()?
            .into_iter()
            .map(|(key, node)| Ok((key.to_owned(), node.str()?.to_owned())))
            .collect::<Result<Vec<_>>>()?;
        let vg_classes = string_list(&root.field("VisualGenome_list")?)?;
        let vg_predicates = string_list(&root.field("VisualGenome_rel")?)?;
        Self::new(replica_to_vg, vg_classes, vg_predicates, path)
    }

    /// Reads the file.
    ///
    /// # Errors
    /// Read, syntax, shape or duplicate-name errors naming the file.
    pub fn read(path: &Path) -> Result<Self> {
        Self::from_json_str(&io::read_text(path)?, path)
    }

    /// The JSON document, keys in file order.
    #[must_use]
    pub fn to_json(&self) -> Value {
        let mut mapping = Map::new();
        for (replica, vg) in &self.replica_to_vg {
            mapping.insert(replica.clone(), Value::String(vg.clone()));
        }
        let mut root = Map::new();
        root.insert("Replica2VisualGenome".to_owned(), Value::Object(mapping));
        root.insert("VisualGenome_list".to_owned(), strings(&self.vg_classes));
        root.insert("VisualGenome_rel".to_owned(), strings(&self.vg_predicates));
        Value::Object(root)
    }

    /// The file's text as published (indent 4, ending with a newline).
    #[must_use]
    pub fn to_json_string(&self) -> String {
        let mut text = io::to_python_json(&self.to_json(), JsonStyle::Indent(4));
        text.push('\n');
        text
    }

    /// Writes the file atomically.
    ///
    /// # Errors
    /// [`SchemaError::Write`].
    pub fn write(&self, path: &Path) -> Result<()> {
        io::write_atomic(path, self.to_json_string().as_bytes())
    }

    /// `Replica2VisualGenome` in file order.
    #[must_use]
    pub fn replica_to_vg(&self) -> &[(String, String)] {
        &self.replica_to_vg
    }

    /// `VisualGenome_list`: the object classes.
    #[must_use]
    pub fn vg_classes(&self) -> &[String] {
        &self.vg_classes
    }

    /// `VisualGenome_rel`: the predicates.
    #[must_use]
    pub fn vg_predicates(&self) -> &[String] {
        &self.vg_predicates
    }

    /// What the mapping says about `replica_class`.
    #[must_use]
    pub fn lookup(&self, replica_class: &str) -> ClassLookup<'_> {
        let Some(&position) = self.replica_index.get(replica_class) else {
            return ClassLookup::Missing;
        };
        let vg = self.replica_to_vg[position].1.as_str();
        if vg == UNKNOWN_CLASS {
            return ClassLookup::Unknown;
        }
        match self.class_index.get(vg) {
            Some(&index) => ClassLookup::Class(ClassIndex(index), vg),
            None => ClassLookup::NotInVisualGenome(vg),
        }
    }

    /// The Visual Genome class of a Replica class, `None` when it is missing, `unknown` or not a
    /// Visual Genome class.
    #[must_use]
    pub fn vg_class_of(&self, replica_class: &str) -> Option<(ClassIndex, &str)> {
        match self.lookup(replica_class) {
            ClassLookup::Class(index, name) => Some((index, name)),
            _ => None,
        }
    }

    /// The value `Replica2VisualGenome` holds for `replica_class` (`"unknown"` included), `None`
    /// when the class is not a key.
    #[must_use]
    pub fn vg_value(&self, replica_class: &str) -> Option<&str> {
        self.replica_index
            .get(replica_class)
            .map(|&position| self.replica_to_vg[position].1.as_str())
    }

    /// Whether `replica_class` is a key of `Replica2VisualGenome`.
    #[must_use]
    pub fn contains_replica_class(&self, replica_class: &str) -> bool {
        self.replica_index.contains_key(replica_class)
    }

    /// Index of a Visual Genome class name in `VisualGenome_list`.
    #[must_use]
    pub fn class_index(&self, vg_class: &str) -> Option<ClassIndex> {
        self.class_index.get(vg_class).copied().map(ClassIndex)
    }

    /// Name of a Visual Genome class.
    #[must_use]
    pub fn class_name(&self, index: ClassIndex) -> Option<&str> {
        self.vg_classes.get(index.0).map(String::as_str)
    }

    /// Index of a predicate name in `VisualGenome_rel`.
    #[must_use]
    pub fn predicate_index(&self, predicate: &str) -> Option<PredicateIndex> {
        self.predicate_index
            .get(predicate)
            .copied()
            .map(PredicateIndex)
    }

    /// Name of a predicate.
    #[must_use]
    pub fn predicate_name(&self, index: PredicateIndex) -> Option<&str> {
        self.vg_predicates.get(index.0).map(String::as_str)
    }

    /// Sets the Visual Genome class (or `"unknown"`) of a Replica class; a new class is appended.
    pub fn set_vg_class(&mut self, replica_class: &str, vg_class: &str) {
        if let Some(&position) = self.replica_index.get(replica_class) {
            vg_class.clone_into(&mut self.replica_to_vg[position].1);
        } else {
            self.replica_index
                .insert(replica_class.to_owned(), self.replica_to_vg.len());
            self.replica_to_vg
                .push((replica_class.to_owned(), vg_class.to_owned()));
        }
    }

    /// Removes a Replica class from `Replica2VisualGenome` (the others keep their order).
    /// Returns whether it was there.
    pub fn remove_replica_class(&mut self, replica_class: &str) -> bool {
        let Some(position) = self.replica_index.remove(replica_class) else {
            return false;
        };
        self.replica_to_vg.remove(position);
        for index in self.replica_index.values_mut() {
            if *index > position {
                *index -= 1;
            }
        }
        true
    }
}

fn unique_index<'a>(
    names: impl Iterator<Item = &'a str>,
    json_path: &str,
    what: &str,
    path: &Path,
) -> Result<HashMap<String, usize>> {
    let mut index = HashMap::new();
    for (position, name) in names.enumerate() {
        if let Some(first) = index.insert(name.to_owned(), position) {
            return Err(SchemaError::Invalid {
                line_column: None,
                place: format!("{json_path} entry {position}"),
                message: format!("{what} {name:?} appears twice (first at entry {first})"),
                path: path.to_path_buf(),
            });
        }
    }
    Ok(index)
}

fn string_list(node: &JsonNode<'_>) -> Result<Vec<String>> {
    node.elements()?
        .iter()
        .map(|element| element.str().map(str::to_owned))
        .collect()
}

fn strings(items: &[String]) -> Value {
    Value::Array(items.iter().cloned().map(Value::String).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> ClassMapping {
        let text = r#"{"Replica2VisualGenome": {"chair": "chair", "bin": "unknown", "odd": "zzz"},
            "VisualGenome_list": ["table", "chair"], "VisualGenome_rel": ["above", "near"]}"#;
        ClassMapping::from_json_str(text, Path::new("m.json")).unwrap()
    }

    #[test]
    fn lookups() {
        let mapping = small();
        assert_eq!(
            mapping.lookup("chair"),
            ClassLookup::Class(ClassIndex(1), "chair")
        );
        assert_eq!(mapping.lookup("bin"), ClassLookup::Unknown);
        assert_eq!(mapping.lookup("odd"), ClassLookup::NotInVisualGenome("zzz"));
        assert_eq!(mapping.lookup("sofa"), ClassLookup::Missing);
        assert_eq!(mapping.predicate_index("near"), Some(PredicateIndex(1)));
        assert_eq!(mapping.predicate_name(PredicateIndex(0)), Some("above"));
        assert_eq!(mapping.predicate_name(PredicateIndex(2)), None);
    }

    #[test]
    fn duplicate_predicate_is_rejected() {
        let text = r#"{"Replica2VisualGenome": {}, "VisualGenome_list": [],
            "VisualGenome_rel": ["near", "near"]}"#;
        let message = ClassMapping::from_json_str(text, Path::new("m.json"))
            .unwrap_err()
            .to_string();
        assert!(message.contains("$.VisualGenome_rel entry 1"), "{message}");
        assert!(message.contains("m.json"), "{message}");
    }

    #[test]
    fn set_keeps_order() {
        let mut mapping = small();
        mapping.set_vg_class("bin", "table");
        mapping.set_vg_class("sofa", "chair");
        assert_eq!(mapping.vg_class_of("bin"), Some((ClassIndex(0), "table")));
        assert_eq!(mapping.replica_to_vg().last().unwrap().0, "sofa");
        assert_eq!(mapping.vg_value("bin"), Some("table"));
        assert!(mapping.remove_replica_class("chair"));
        assert!(!mapping.remove_replica_class("chair"));
        assert_eq!(mapping.vg_value("chair"), None);
        // The classes after the removed one are still found (their positions moved up).
        assert_eq!(mapping.vg_value("sofa"), Some("chair"));
        assert_eq!(mapping.vg_value("odd"), Some("zzz"));
        let order: Vec<&str> = mapping
            .replica_to_vg()
            .iter()
            .map(|(r, _)| r.as_str())
            .collect();
        assert_eq!(order, ["bin", "odd", "sofa"]);
    }
}
