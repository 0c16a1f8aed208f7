//! The render manifest `_render.json` and the frame log `_frames.jsonl` (the first byte
//! picks). Never a panic; an accepted manifest writes back and reads back equal.
#![no_main]
#[path = "common.rs"]
mod common;

use std::path::Path;

use schema::render_manifest::{FrameLog, RenderSettings};

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Some((which, text)) = common::selector_and_text(data) else {
        return;
    };
    if which % 2 == 0 {
        let path = Path::new("_render.json");
        if let Ok(settings) = RenderSettings::parse(text, path) {
            let back =
                RenderSettings::parse(&settings.to_text(), path).expect("reads its own output");
            assert_eq!(back, settings);
        }
    } else {
        let _ = FrameLog::parse(text);
    }
});
