//! `frame-XXXXXX.pose.txt` (and `slam.pose.txt`): never a panic; an accepted pose is finite.
#![no_main]
use std::path::Path;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(pose) = schema::sequence::parse_pose_txt(text, Path::new("f.pose.txt")) {
        assert!(pose.rotation.is_finite() && pose.translation.is_finite());
    }
});
