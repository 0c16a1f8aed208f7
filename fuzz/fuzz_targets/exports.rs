//! The toolkit's export formats read back by its tests and by users' tools: the node-link
//! scene graph JSON, Graphviz DOT (the subset `export-graph` writes) and the stats CSV (the
//! first byte picks). Never a panic.
#![no_main]
use std::path::Path;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Some((&which, rest)) = data.split_first() else {
        return;
    };
    let path = Path::new("f");
    match which % 3 {
        0 => {
            let _ = schema::graph_export::NodeLinkFile::from_json_slice(rest, path);
        }
        1 => {
            if let Ok(text) = std::str::from_utf8(rest) {
                let _ = schema::graph_export::parse_dot(text, path);
            }
        }
        _ => {
            if let Ok(text) = std::str::from_utf8(rest) {
                let _ = schema::dataset_stats::parse_stats_csv(text, path);
            }
        }
    }
});
