//! The render manifest `_render.json` and the frame log `_frames.jsonl` (the first byte
//! picks). Never a panic; an accepted manifest writes back and reads back equal.
#![no_main]
use std::path::Path;

use schema::render_manifest::{FrameLog, RenderSettings};

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Some((&which, rest)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else {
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
