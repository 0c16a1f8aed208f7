//! `ReplicaSSG/relationships.json`: the annotated `(subject, object, predicate)` triplets.

use std::path::Path;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::error::{Result, SchemaError};
use crate::io::{self, JsonNode, JsonStyle};
use crate::mapping::{ClassMapping, PredicateIndex};
use crate::objects::InstanceId;

/// The inverse rules of the published labeller (`labeler.py`): adding `s near o` also adds
/// `o near s`, and adding `s above o` also adds `o under s`. Every published scan follows them
/// (`validate` reports the exceptions), and the annotator and `synth` apply them.
pub const INVERSE_RULES: [(&str, &str); 2] = [("near", "near"), ("above", "under")];

/// The predicate the published labeller adds for the swapped pair when `predicate` is added
/// ([`INVERSE_RULES`]): `near` for `near`, `under` for `above`, else `None`.
#[must_use]
pub fn inverse_of(predicate: &str) -> Option<&'static str> {
    INVERSE_RULES
        .iter()
        .find(|(from, _)| *from == predicate)
        .map(|(_, inverse)| *inverse)
}

/// `(subject, predicate, object)` followed by the triplet the published inverse rules derive from
/// it, if any ([`inverse_of`]; a self relation derives nothing).
pub fn with_inverses<'a, T: Copy + PartialEq + 'a>(
    subject: T,
    predicate: &'a str,
    object: T,
) -> impl Iterator<Item = (T, &'a str, T)> + 'a {
    let inverse = inverse_of(predicate)
        .filter(|_| subject != object)
        .map(|inverse| (object, inverse, subject));
    std::iter::once((subject, predicate, object)).chain(inverse)
}

/// One relationship `[subject_id, object_id, predicate_index, "predicate"]` (serialised with
/// serde the same way, as a 4-element array).
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(
    from = "(InstanceId, InstanceId, PredicateIndex, String)",
    into = "(InstanceId, InstanceId, PredicateIndex, String)"
)]
pub struct Relationship {
    /// Instance id of the subject.
    pub subject: InstanceId,
    /// Instance id of the object.
    pub object: InstanceId,
    /// Index into `VisualGenome_rel`.
    pub predicate_index: PredicateIndex,
    /// The predicate name, which should equal `VisualGenome_rel[predicate_index]`.
    pub predicate: String,
}

impl From<(InstanceId, InstanceId, PredicateIndex, String)> for Relationship {
    fn from(
        (subject, object, predicate_index, predicate): (
            InstanceId,
            InstanceId,
            PredicateIndex,
            String,
        ),
    ) -> Self {
        Self {
            subject,
            object,
            predicate_index,
            predicate,
        }
    }
}

impl From<Relationship> for (InstanceId, InstanceId, PredicateIndex, String) {
    fn from(r: Relationship) -> Self {
        (r.subject, r.object, r.predicate_index, r.predicate)
    }
}

impl Relationship {
    /// `subject predicate object`, as the published labeller reads them (`12 on 7`).
    #[must_use]
    pub fn text(&self) -> String {
        format!("{} {} {}", self.subject, self.predicate, self.object)
    }

    /// The same subject, object and predicate name (the index is not compared: it follows from
    /// the name through the mapping).
    #[must_use]
    pub fn same(&self, other: &Self) -> bool {
        self.subject == other.subject
            && self.object == other.object
            && self.predicate == other.predicate
    }
}

/// The relationships of one scene.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct ScanRelationships {
    /// Scene name.
    pub scan: String,
    /// Relationships in file (annotation) order.
    pub relationships: Vec<Relationship>,
}

io::impl_scan_items!(
    ScanRelationships { relationships: Relationship },
    key: "relationships",
    file: "relationships.json",
    style: JsonStyle::Indent(4),
    decode: decode_relationship,
    encode: encode_relationship,
);

/// The contents of `relationships.json` (file name [`RelationshipsFile::FILE_NAME`] inside
/// `ReplicaSSG/`; printed with indent 4 and no trailing newline, as published). Reading checks
/// the structure only; [`RelationshipsFile::read_checked`] also checks every predicate.
pub type RelationshipsFile = io::ScansFile<ScanRelationships>;

/// One relationship of a scan: `[subject, object, predicate index, predicate]`.
fn decode_relationship(entry: &JsonNode<'_>) -> Result<Relationship> {
    let [subject, object, index, predicate] = entry.elements_exact::<4>()?;
    Ok(Relationship {
        subject: InstanceId(subject.u32()?),
        object: InstanceId(object.u32()?),
        predicate_index: PredicateIndex(index.usize()?),
        predicate: predicate.str()?.to_owned(),
    })
}

/// The JSON of one relationship, as [`decode_relationship`] reads it.
fn encode_relationship(relationship: &Relationship) -> Value {
    Value::Array(vec![
        Value::from(relationship.subject.0),
        Value::from(relationship.object.0),
        Value::from(relationship.predicate_index.0),
        Value::String(relationship.predicate.clone()),
    ])
}

impl RelationshipsFile {
    /// The relationships of `scan`, empty when the file has no such scan.
    #[must_use]
    pub fn relationships_of(&self, scan: &str) -> &[Relationship] {
        self.scan(scan)
            .map_or(&[], |entry| entry.relationships.as_slice())
    }

    /// The relationships of `scan` to change, appending an empty scan entry when there is none.
    pub fn scan_mut(&mut self, scan: &str) -> &mut Vec<Relationship> {
        let index = if let Some(index) = self.scans.iter().position(|entry| entry.scan == scan) {
            index
        } else {
            self.scans.push(ScanRelationships {
                scan: scan.to_owned(),
                relationships: Vec::new(),
            });
            self.scans.len() - 1
        };
        &mut self.scans[index].relationships
    }

    /// Number of relationships over all scans.
    #[must_use]
    pub fn num_relationships(&self) -> usize {
        self.scans.iter().map(|scan| scan.relationships.len()).sum()
    }

    /// Reads the file and checks every predicate against the mapping.
    ///
    /// # Errors
    /// As [`Self::read`] and [`Self::check_predicates`].
    pub fn read_checked(path: &Path, mapping: &ClassMapping) -> Result<Self> {
        let text = io::read_text(path)?;
        let file = Self::from_json_str(&text, path)?;
        file.check_predicates(mapping, path)
            .map_err(|error| io::locate_error(error, &text))?;
        Ok(file)
    }

    /// Checks that every predicate name is in `VisualGenome_rel` at its index.
    ///
    /// # Errors
    /// [`SchemaError::Invalid`] naming `path` and the JSON path of the first bad relationship.
    pub fn check_predicates(&self, mapping: &ClassMapping, path: &Path) -> Result<()> {
        for (scan_index, scan) in self.scans.iter().enumerate() {
            for (index, relationship) in scan.relationships.iter().enumerate() {
                let place = format!("$.scans[{scan_index}].relationships[{index}]");
                let invalid = |message: String| SchemaError::Invalid {
                    line_column: None,
                    place: place.clone(),
                    message,
                    path: path.to_path_buf(),
                };
                let Some(expected) = mapping.predicate_index(&relationship.predicate) else {
                    return Err(invalid(format!(
                        "unknown predicate {:?}: expected one of the {} names of VisualGenome_rel",
                        relationship.predicate,
                        mapping.vg_predicates().len()
                    )));
                };
                if expected != relationship.predicate_index {
                    return Err(invalid(format!(
                        "predicate index {} does not match {:?}, expected {}",
                        relationship.predicate_index.0, relationship.predicate, expected.0
                    )));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn published_inverse_rules() {
        // labeler.py: near adds (o, s, near), above adds (o, s, under), nothing else does.
        assert_eq!(inverse_of("near"), Some("near"));
        assert_eq!(inverse_of("above"), Some("under"));
        assert_eq!(inverse_of("under"), None);
        assert_eq!(inverse_of("on"), None);
        let all: Vec<_> = with_inverses(2, "above", 1).collect();
        assert_eq!(all, vec![(2, "above", 1), (1, "under", 2)]);
        assert_eq!(with_inverses(2, "on", 1).count(), 1);
        assert_eq!(with_inverses(3, "near", 3).count(), 1, "no self inverse");
    }

    #[test]
    fn serde_is_the_file_entry_and_scan_access() {
        let r = Relationship {
            subject: InstanceId(5),
            object: InstanceId(33),
            predicate_index: PredicateIndex(21),
            predicate: "in".to_owned(),
        };
        let text = serde_json::to_string(&r).unwrap();
        assert_eq!(text, r#"[5,33,21,"in"]"#);
        assert_eq!(serde_json::from_str::<Relationship>(&text).unwrap(), r);
        assert_eq!(r.text(), "5 in 33");
        let mut file = RelationshipsFile::default();
        assert!(file.relationships_of("a").is_empty());
        file.scan_mut("a").push(r.clone());
        file.scan_mut("a").push(r);
        assert_eq!(file.scans.len(), 1);
        assert_eq!(file.relationships_of("a").len(), 2);
    }

    #[test]
    fn wrong_arity_names_the_path() {
        let text =
            r#"{"scans": [{"scan": "a", "relationships": [[1, 2, 28, "near"], [1, 2, 28]]}]}"#;
        let message = RelationshipsFile::from_json_str(text, Path::new("relationships.json"))
            .unwrap_err()
            .to_string();
        assert!(message.contains("$.scans[0].relationships[1]"), "{message}");
        assert!(message.contains("an array of 4 elements"), "{message}");
    }
}
