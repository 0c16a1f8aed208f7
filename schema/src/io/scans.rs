//! The per-scan JSON shape shared by `ReplicaSSG/objects.json`, `ReplicaSSG/relationships.json`
//! (docs/replicassg-formats.md, "Annotation files") and 3DSSG's `objects.json` (docs/3rscan.md
//! section 2): `{"scans": [{"scan": NAME, KEY: [ITEM, ...]}, ...]}`, scans in file order. Each
//! file says what `KEY` is and how one item reads and writes.

use std::path::Path;

use serde_json::{Map, Value};

use super::JsonNode;
use crate::error::Result;

/// Decodes the scans of `value`: per scan its name and its items under `key`, each decoded by
/// `item`. Errors name `path` and the JSON path.
///
/// # Errors
/// Shape errors: no `scans` array, a scan without `scan` or `key`, or an item `item` refuses.
pub fn decode_scans<T>(
    value: &Value,
    path: &Path,
    key: &str,
    item: impl Fn(&JsonNode<'_>) -> Result<T>,
) -> Result<Vec<(String, Vec<T>)>> {
    JsonNode::root(value, path)
        .field("scans")?
        .elements()?
        .iter()
        .map(|scan| {
            let items = scan
                .field(key)?
                .elements()?
                .iter()
                .map(&item)
                .collect::<Result<Vec<_>>>()?;
            Ok((scan.field("scan")?.str()?.to_owned(), items))
        })
        .collect()
}

/// The document of `scans` (name and items), each item written by `item` under `key`, in the
/// published key order (`scan` first).
pub fn encode_scans<'a, T: 'a>(
    scans: impl IntoIterator<Item = (&'a str, &'a [T])>,
    key: &str,
    item: impl Fn(&T) -> Value,
) -> Value {
    let scans = scans
        .into_iter()
        .map(|(scan, items)| {
            let mut entry = Map::new();
            entry.insert("scan".to_owned(), Value::String(scan.to_owned()));
            entry.insert(key.to_owned(), items.iter().map(&item).collect());
            Value::Object(entry)
        })
        .collect();
    let mut root = Map::new();
    root.insert("scans".to_owned(), Value::Array(scans));
    Value::Object(root)
}
