//! Every JSON annotation file of `ReplicaSSG/` and Replica's `info_semantic.json`, and the split
//! lists: the first byte picks the reader. Never a panic.
#![no_main]
#[path = "common.rs"]
mod common;

use std::path::Path;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Some((which, text)) = common::selector_and_text(data) else {
        return;
    };
    let path = Path::new("f.json");
    match which % 6 {
        0 => {
            let _ = schema::ObjectsFile::from_json_str(text, path);
        }
        1 => {
            let _ = schema::RelationshipsFile::from_json_str(text, path);
        }
        2 => {
            let _ = schema::ClassMapping::from_json_str(text, path);
        }
        3 => {
            let _ = schema::Trajectories::from_json_str(text, path);
        }
        4 => {
            let _ = schema::info_semantic::InfoSemantic::from_json_str(text, path);
        }
        _ => {
            if let Ok(list) = schema::SceneList::parse(text, Path::new("test_scans.txt")) {
                let back = schema::SceneList::parse(&list.to_text(), Path::new("test_scans.txt"))
                    .expect("reads its own output");
                assert_eq!(back, list);
            }
        }
    }
});
