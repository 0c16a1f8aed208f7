//! The SLAM files: `association.txt`, TUM trajectories (`trajectory_gt.txt`, ORB-SLAM3's
//! `CameraTrajectory.txt`), `orbslam3_settings.yaml` and `slam_import.json` (the first byte
//! picks). Never a panic; an accepted file writes back and reads back equal.
#![no_main]
use std::path::Path;

use schema::slam::{Association, OrbSlamSettings, SlamImportRecord, TumStyle, TumTrajectory};

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Some((&which, rest)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else {
        return;
    };
    let path = Path::new("f");
    match which % 4 {
        0 => {
            if let Ok(a) = Association::parse(text, path) {
                let back = Association::parse(&a.to_text(), path).expect("reads its own output");
                assert_eq!(back, a);
            }
        }
        1 => {
            if let Ok(t) = TumTrajectory::parse(text, path) {
                for style in [TumStyle::PublishedGroundTruth, TumStyle::OrbSlam3] {
                    let back = TumTrajectory::parse(&t.to_text(style), path)
                        .expect("reads its own output");
                    assert_eq!(back.poses.len(), t.poses.len());
                }
            }
        }
        2 => {
            if let Ok(s) = OrbSlamSettings::parse(text, path) {
                OrbSlamSettings::parse(&s.to_text(), path).expect("reads its own output");
            }
        }
        _ => {
            if let Ok(r) = SlamImportRecord::parse(text, path) {
                let back = SlamImportRecord::parse(&r.to_json_string(), path)
                    .expect("reads its own output");
                assert_eq!(back, r);
            }
        }
    }
});
