//! The per-scan JSON shape shared by `ReplicaSSG/objects.json`, `ReplicaSSG/relationships.json`
//! (docs/replicassg-formats.md, "Annotation files") and 3DSSG's `objects.json` (docs/3rscan.md
//! section 2): `{"scans": [{"scan": NAME, KEY: [ITEM, ...]}, ...]}`, scans in file order. Each
//! file's scan entry says what `KEY` is and how one item reads and writes ([`ScanItems`]); the
//! reading, lookup and writing of the whole document are [`ScansFile`]'s, once for the three.

use std::path::Path;

use serde_json::{Map, Value};

use super::{JsonNode, JsonStyle, decode_json_str, read_text, to_python_json, write_python_json};
use crate::error::Result;

/// One scan's entry of a per-scan file: the scan's name and its items, written under
/// [`Self::KEY`].
pub trait ScanItems: Sized {
    /// One item of the scan.
    type Item;
    /// The key of the items in the scan's object (`objects`, `relationships`).
    const KEY: &'static str;
    /// The name of the file these entries are read from and written to.
    const FILE_NAME: &'static str;
    /// How the file is printed (as the published files are).
    const STYLE: JsonStyle;
    /// The entry of scan `scan` with `items`.
    fn from_parts(scan: String, items: Vec<Self::Item>) -> Self;
    /// The scan's name.
    fn scan(&self) -> &str;
    /// The scan's items, in file order.
    fn items(&self) -> &[Self::Item];
    /// Decodes one item.
    ///
    /// # Errors
    /// Shape errors naming the file and the item's JSON path.
    fn decode_item(node: &JsonNode<'_>) -> Result<Self::Item>;
    /// The JSON value of one item, keys in the published order.
    fn encode_item(item: &Self::Item) -> Value;
}

/// Implements [`ScanItems`] for a struct of a scan's name (`scan: String`) and its items (a `Vec`
/// in field `$field`), with the items' key, the file's name and style, and the functions that
/// read and write one item.
macro_rules! impl_scan_items {
    (
        $scan:ident { $field:ident: $item:ident },
        key: $key:literal,
        file: $file:literal,
        style: $style:expr,
        decode: $decode:path,
        encode: $encode:path $(,)?
    ) => {
        impl $crate::io::ScanItems for $scan {
            type Item = $item;
            const KEY: &'static str = $key;
            const FILE_NAME: &'static str = $file;
            const STYLE: $crate::io::JsonStyle = $style;

            fn from_parts(scan: String, $field: Vec<$item>) -> Self {
                Self { scan, $field }
            }

            fn scan(&self) -> &str {
                &self.scan
            }

            fn items(&self) -> &[$item] {
                &self.$field
            }

            fn decode_item(node: &$crate::io::JsonNode<'_>) -> $crate::error::Result<$item> {
                $decode(node)
            }

            fn encode_item(item: &$item) -> serde_json::Value {
                $encode(item)
            }
        }
    };
}
pub(crate) use impl_scan_items;

/// The contents of a per-scan file: one entry per scan, in file order.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct ScansFile<S> {
    /// One entry per scan, in file order.
    pub scans: Vec<S>,
}

impl<S: ScanItems> ScansFile<S> {
    /// The file's name ([`ScanItems::FILE_NAME`]).
    pub const FILE_NAME: &'static str = S::FILE_NAME;

    /// The entry of scan `scan`.
    #[must_use]
    pub fn scan(&self, scan: &str) -> Option<&S> {
        self.scans.iter().find(|entry| entry.scan() == scan)
    }

    /// Parses the JSON text; `path` is used in messages.
    ///
    /// # Errors
    /// Syntax or shape errors naming the file and the JSON path: no `scans` array, a scan
    /// without `scan` or the items' key, or an item [`ScanItems::decode_item`] refuses.
    pub fn from_json_str(text: &str, path: &Path) -> Result<Self> {
        decode_json_str(text, path, Self::from_json)
    }

    /// Decodes a parsed document.
    ///
    /// # Errors
    /// As [`Self::from_json_str`], for the shape.
    pub fn from_json(value: &Value, path: &Path) -> Result<Self> {
        let scans = JsonNode::root(value, path)
            .field("scans")?
            .elements()?
            .iter()
            .map(|scan| {
                let items = scan
                    .field(S::KEY)?
                    .elements()?
                    .iter()
                    .map(S::decode_item)
                    .collect::<Result<Vec<_>>>()?;
                Ok(S::from_parts(scan.field("scan")?.str()?.to_owned(), items))
            })
            .collect::<Result<Vec<S>>>()?;
        Ok(Self { scans })
    }

    /// Reads the file.
    ///
    /// # Errors
    /// Read, syntax or shape errors naming the file.
    pub fn read(path: &Path) -> Result<Self> {
        Self::from_json_str(&read_text(path)?, path)
    }

    /// The JSON document, in the published key order (`scan` first).
    #[must_use]
    pub fn to_json(&self) -> Value {
        let scans = self
            .scans
            .iter()
            .map(|scan| {
                let mut entry = Map::new();
                entry.insert("scan".to_owned(), Value::String(scan.scan().to_owned()));
                let items = scan.items().iter().map(S::encode_item).collect();
                entry.insert(S::KEY.to_owned(), items);
                Value::Object(entry)
            })
            .collect();
        let mut root = Map::new();
        root.insert("scans".to_owned(), Value::Array(scans));
        Value::Object(root)
    }

    /// The file's text as published ([`ScanItems::STYLE`], no trailing newline).
    #[must_use]
    pub fn to_json_string(&self) -> String {
        to_python_json(&self.to_json(), S::STYLE)
    }

    /// Writes the file atomically and durably, as [`Self::to_json_string`] prints it.
    ///
    /// # Errors
    /// [`crate::SchemaError::Write`].
    pub fn write(&self, path: &Path) -> Result<()> {
        write_python_json(path, &self.to_json(), S::STYLE, false)
    }
}
