//! `frame-XXXXXX.bb.txt`: never a panic; an accepted file writes back to the same boxes.
#![no_main]
use std::path::Path;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(boxes) = schema::sequence::parse_boxes(text, Path::new("f.bb.txt")) {
        let again = schema::sequence::boxes_text(&boxes);
        let back = schema::sequence::parse_boxes(&again, Path::new("f.bb.txt"))
            .expect("reads its own output");
        assert_eq!(back, boxes);
    }
});
