//! Sequence files: the fixture sequences in `tests/fixtures/fross/data/*/sequence` (written by
//! the published ReplicaSSG scripts) and the published poses of `room_1`.

use std::path::{Path, PathBuf};

use sha2::{Digest as _, Sha256};

use schema::sequence::{self, DepthImage, SequenceInfo};
use schema::{FrameFile, Pose};

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures")
}

fn sequence_dir(scene: &str) -> PathBuf {
    fixtures().join("fross/data").join(scene).join("sequence")
}

#[test]
fn fixture_sequences_round_trip_byte_identical() {
    // fx from tests/fixtures/fross/fixture_manifest.json (hfov 90 and 75 degrees).
    for (scene, fx) in [("synth_room", 96.0), ("synth_office", 125.10963579275575)] {
        let dir = sequence_dir(scene);
        let info_path = dir.join("_info.txt");
        let info = SequenceInfo::read(&info_path).unwrap();
        assert_eq!(info.to_text(), std::fs::read_to_string(&info_path).unwrap());
        // The fixture README: 192 x 144, 80 frames.
        assert_eq!((info.color.width, info.color.height), (192, 144));
        assert_eq!(info.num_frames, 80);
        assert_eq!(info.color.fx, fx);
        assert_eq!((info.color.cx, info.color.cy), (96.0, 72.0));
        for frame in 0..info.num_frames {
            let pose_path = dir.join(FrameFile::Pose.file_name(frame));
            let text = std::fs::read_to_string(&pose_path).unwrap();
            let pose = sequence::read_pose_txt(&pose_path).unwrap();
            assert_eq!(sequence::pose_txt(&pose), text, "{pose_path:?}");

            let boxes_path = dir.join(FrameFile::Boxes.file_name(frame));
            let boxes = sequence::read_boxes(&boxes_path).unwrap();
            assert_eq!(
                sequence::boxes_text(&boxes),
                std::fs::read_to_string(&boxes_path).unwrap()
            );
            // Ascending ids, as numpy.unique gives them.
            assert!(boxes.windows(2).all(|pair| pair[0].id < pair[1].id));

            let depth_path = dir.join(FrameFile::DepthPgm.file_name(frame));
            let depth = DepthImage::read_pgm(&depth_path).unwrap();
            assert_eq!((depth.width, depth.height), (192, 144));
            assert_eq!(depth.to_pgm(), std::fs::read(&depth_path).unwrap());
        }
    }
}

/// Rebuilds a pose from the fixture's 4 x 4 rows.
fn pose_from_rows(rows: &serde_json::Value) -> Pose {
    let cell = |r: usize, c: usize| rows[r][c].as_f64().expect("fixture poses are numbers");
    Pose {
        rotation: glam::DMat3::from_cols(
            glam::DVec3::new(cell(0, 0), cell(1, 0), cell(2, 0)),
            glam::DVec3::new(cell(0, 1), cell(1, 1), cell(2, 1)),
            glam::DVec3::new(cell(0, 2), cell(1, 2), cell(2, 2)),
        ),
        translation: glam::DVec3::new(cell(0, 3), cell(1, 3), cell(2, 3)),
    }
}

#[test]
fn published_room_1_pose_txt_bytes() {
    let path = fixtures().join("poses/room_1.json");
    let fixture: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let poses = fixture["poses"].as_array().unwrap();
    assert_eq!(poses.len(), 3599);

    // Frame 0 as the published pose.txt holds it (the fixture's numbers, repr-printed).
    let first = sequence::pose_txt(&pose_from_rows(&poses[0]));
    assert_eq!(
        first,
        "0.4640135169029236 0.3029710650444031 -0.8324061632156372 0.9034707546234131\n\
         0.8858281373977661 -0.15870197117328644 0.43603000044822693 -0.1977563500404358\n\
         -1.9637338866118625e-08 -0.9396926164627075 -0.3420201539993286 -0.007953771390020847\n\
         0 0 0 1\n"
    );
    assert_eq!(
        sequence::parse_pose_txt(&first, Path::new("frame-000000.pose.txt")).unwrap(),
        pose_from_rows(&poses[0])
    );

    // `pose_txt_sha256` is the SHA-256 of all 3599 pose.txt files concatenated in frame order.
    let mut hasher = Sha256::new();
    for rows in poses {
        hasher.update(sequence::pose_txt(&pose_from_rows(rows)).as_bytes());
    }
    let digest: String = hasher
        .finalize()
        .iter()
        .map(|byte| format!("{byte:02x}"))
        .collect();
    assert_eq!(digest, fixture["pose_txt_sha256"].as_str().unwrap());

    // `info_txt` is the exact `_info.txt` text for 3599 frames.
    let info_text = fixture["info_txt"].as_str().unwrap();
    let info = SequenceInfo::parse(info_text, Path::new("_info.txt")).unwrap();
    assert_eq!(info.num_frames, 3599);
    assert_eq!(info.to_text(), info_text);
}
