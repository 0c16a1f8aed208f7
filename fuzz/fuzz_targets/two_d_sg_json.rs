//! The ground-truth 2D scene graph files `2DSG/<split>.json` (COCO) and `2DSG/rel.json`: the
//! first byte picks the reader. Never a panic.
#![no_main]
#[path = "common.rs"]
mod common;

use std::path::Path;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Some((which, text)) = common::selector_and_text(data) else {
        return;
    };
    if which % 2 == 0 {
        let _ = schema::coco::CocoFile::from_json_str(text, Path::new("test.json"));
    } else {
        let _ = schema::coco::RelFile::from_json_str(text, Path::new("rel.json"));
    }
});
