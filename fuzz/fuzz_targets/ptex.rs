//! The PTex inputs: `textures/parameters.json`, `habitat/sorted_faces.bin` and a
//! `<i>-color-ptex.hdr` atlas (the first byte picks). Never a panic.
#![no_main]
#[path = "common.rs"]
mod common;

use std::path::Path;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Some((&which, rest)) = data.split_first() else {
        return;
    };
    match which % 3 {
        0 => {
            if let Ok(text) = std::str::from_utf8(rest) {
                let _ = renderer::ptex::PtexParameters::parse(text, Path::new("parameters.json"));
            }
        }
        1 => {
            let _ = renderer::ptex::parse_sorted_faces(rest, Path::new("sorted_faces.bin"));
        }
        _ => {
            if let Some(path) = common::write_input("0-color-ptex.hdr", rest) {
                let _ = renderer::ptex::PtexAtlas::read(&path);
            }
        }
    }
});
