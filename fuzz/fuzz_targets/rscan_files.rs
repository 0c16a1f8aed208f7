//! The 3RScan and 3DSSG files: the ascii label PLY, 3DSSG's `objects.json`,
//! `3dssg_to_scannet.json`, `semseg.v2.json` and rio's `visibility.txt` (the first byte picks).
//! Never a panic.
#![no_main]
#[path = "common.rs"]
mod common;

use std::path::Path;

use schema::rscan::{LabelMesh, ScanNetMapping, SemsegFile, SsgObjectsFile};

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Some((which, text)) = common::selector_and_text(data) else {
        return;
    };
    let path = Path::new("f");
    match which % 5 {
        0 => {
            if let Ok(mesh) = LabelMesh::parse(text, path) {
                LabelMesh::parse(&mesh.to_text(), path).expect("reads its own output");
            }
        }
        1 => {
            let _ = SsgObjectsFile::from_json_str(text, path);
        }
        2 => {
            let _ = ScanNetMapping::from_json_str(text, path);
        }
        3 => {
            let _ = SemsegFile::from_json_str(text, path);
        }
        _ => {
            if let Ok(rows) = schema::rscan::visibility::parse_visibility(text, path) {
                let again = schema::rscan::visibility::visibility_text(&rows);
                schema::rscan::visibility::parse_visibility(&again, path)
                    .expect("reads its own output");
            }
        }
    }
});
