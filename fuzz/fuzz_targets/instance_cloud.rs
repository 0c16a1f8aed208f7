//! The ascii instance cloud `labels.instances.annotated.v2.ply`. Never a panic, never an
//! allocation beyond the text.
#![no_main]
use std::path::Path;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(cloud) = schema::instance_cloud::InstanceCloud::parse(text, Path::new("c.ply")) {
        assert!(cloud.points.iter().all(|p| p.position.is_finite()));
    }
});
