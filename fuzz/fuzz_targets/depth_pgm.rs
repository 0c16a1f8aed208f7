//! 16-bit PGM depth: never a panic, never an allocation beyond the file's own size.
#![no_main]
use std::path::Path;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Ok(image) = schema::sequence::DepthImage::parse_pgm(data, Path::new("d.pgm")) {
        assert!(image.depth_mm.len() * 2 <= data.len());
        let back = schema::sequence::DepthImage::parse_pgm(&image.to_pgm(), Path::new("d.pgm"))
            .expect("reads its own output");
        assert_eq!(back, image);
    }
});
