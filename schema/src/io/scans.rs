//! The per-scan JSON shape shared by `ReplicaSSG/objects.json`, `ReplicaSSG/relationships.json`
//! (docs/replicassg-formats.md, "Annotation files") and 3DSSG's `objects.json` (docs/3rscan.md
//! section 2): `{"scans": [{"scan": NAME, KEY: [ITEM, ...]}, ...]}`, scans in file order. Each
//! file says what `KEY` is and how one item reads and writes.

use std::path::Path;

use serde_json::{Map, Value};

use super::JsonNode;
use crate::error::Result;

/// One scan's entry of a per-scan file: the scan's name and its items, written under
/// [`Self::KEY`].
pub trait ScanItems: Sized {
    /// One item of the scan.
    type Item;
    /// The key of the items in the scan's object (`objects`, `relationships`).
    const KEY: &'static str;
    /// The entry of scan `scan` with `items`.
    fn from_parts(scan: String, items: Vec<Self::Item>) -> Self;
    /// The scan's name.
    fn scan(&self) -> &str;
    /// The scan's items, in file order.
    fn items(&self) -> &[Self::Item];
}

/// Implements [`ScanItems`] for a struct of a scan's name (`scan: String`) and its items (a `Vec`
/// in field `$field`), written under `$key`.
macro_rules! impl_scan_items {
    ($scan:ty, $item:ty, $key:literal, $field:ident) => {
        impl $crate::io::ScanItems for $scan {
            type Item = $item;
            const KEY: &'static str = $key;

            fn from_parts(scan: String, $field: Vec<$item>) -> Self {
                Self { scan, $field }
            }

            fn scan(&self) -> &str {
                &self.scan
            }

            fn items(&self) -> &[$item] {
                &self.$field
            }
        }
    };
}
pub(crate) use impl_scan_items;

/// Decodes the scans of `value`: per scan its name and its items under [`ScanItems::KEY`], each
/// decoded by `item`. Errors name `path` and the JSON path.
///
/// # Errors
/// Shape errors: no `scans` array, a scan without `scan` or the items' key, or an item `item`
/// refuses.
pub fn decode_scans<S: ScanItems>(
    value: &Value,
    path: &Path,
    item: impl Fn(&JsonNode<'_>) -> Result<S::Item>,
) -> Result<Vec<S>> {
    JsonNode::root(value, path)
        .field("scans")?
        .elements()?
        .iter()
        .map(|scan| {
            let items = scan
                .field(S::KEY)?
                .elements()?
                .iter()
                .map(&item)
                .collect::<Result<Vec<_>>>()?;
            Ok(S::from_parts(scan.field("scan")?.str()?.to_owned(), items))
        })
        .collect()
}

/// The document of `scans`, each item written by `item` under [`ScanItems::KEY`], in the
/// published key order (`scan` first).
pub fn encode_scans<S: ScanItems>(scans: &[S], item: impl Fn(&S::Item) -> Value) -> Value {
    let scans = scans
        .iter()
        .map(|scan| {
            let mut entry = Map::new();
            entry.insert("scan".to_owned(), Value::String(scan.scan().to_owned()));
            entry.insert(S::KEY.to_owned(), scan.items().iter().map(&item).collect());
            Value::Object(entry)
        })
        .collect();
    let mut root = Map::new();
    root.insert("scans".to_owned(), Value::Array(scans));
    Value::Object(root)
}
