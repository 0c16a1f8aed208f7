//! The SLAM files: `association.txt`, TUM trajectories (`trajectory_gt.txt`, ORB-SLAM3's
//! `CameraTrajectory.txt`), `orbslam3_settings.yaml` and `slam_import.json` (the first byte
//! picks). Never a panic; an accepted file writes back and reads back equal.
#![no_main]
#[path = "common.rs"]
mod common;

use std::path::Path;

use schema::slam::{Association, OrbSlamSettings, SlamImportRecord, TumStyle, TumTrajectory};

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Some((which, text)) = common::selector_and_text(data) else {
        return;
    };
    let path = Path::new("f");
    match which % 4 {
        0 => {
            if let Ok(a) = Association::parse(text, path) {
                // Timestamps are written `%.6f` (the published format rounds): one write
                // rounds, a second one changes nothing.
                let once = Association::parse(&a.to_text(), path).expect("reads its own output");
                let twice = Association::parse(&once.to_text(), path).expect("and again");
                assert_eq!(twice, once);
                let names = |a: &Association| -> Vec<(String, String)> {
                    a.lines
                        .iter()
                        .map(|l| (l.rgb.clone(), l.depth.clone()))
                        .collect()
                };
                assert_eq!(names(&once), names(&a));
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
