//! `_info.txt`: never a panic; an accepted file has bounded sizes and writes back equal.
#![no_main]
use std::path::Path;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(info) = schema::sequence::SequenceInfo::parse(text, Path::new("_info.txt")) {
        assert!(info.depth.width <= schema::sequence::MAX_IMAGE_SIDE);
        let back = schema::sequence::SequenceInfo::parse(&info.to_text(), Path::new("_info.txt"))
            .expect("reads its own output");
        assert_eq!(back, info);
    }
});
