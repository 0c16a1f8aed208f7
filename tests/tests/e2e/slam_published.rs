//! `slam export` and `slam import` reproduce the published scripts' files byte for byte on the
//! fixture scenes `synth_room` and `synth_office` (80 frames each).
//!
//! How the expected bytes in `tests/fixtures/slam/published/<scene>/` were made (see
//! `tests/fixtures/slam/README.md`): the unmodified published scripts `generate_association.py` and
//! `convert_SLAM_trajectory.py` (FROSS commit 645153b) and `convert_to_SLAM_trajectory.py`
//! (ReplicaSSG commit 9419097), run with numpy 2.4.6 (OpenBLAS 0.3.31) and pyquaternion 0.9.9 on
//! a copy of `tests/fixtures/fross/data` (plus 16 copies of `synth_room`: the scripts insist on 18
//! scenes). `CameraTrajectory.txt` is a simulated ORB-SLAM3 trajectory (the ground truth in the
//! first camera's frame plus a seeded random walk, printed `%.6f` / `%.9f`), the input of
//! `convert_SLAM_trajectory.py`; `slam_poses.txt` is its 80 `frame-XXXXXX.slam.pose.txt` outputs
//! concatenated in frame order.

use std::path::Path;

use workspace_tests::{fixture_dataset, run_cli, tests_dir};

const SCENES: [&str; 2] = ["synth_room", "synth_office"];

fn expected(scene: &str, name: &str) -> Vec<u8> {
    let path = tests_dir()
        .join("fixtures/slam/published")
        .join(scene)
        .join(name);
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn assert_same(ours: &[u8], published: &[u8], what: &str) {
    if ours != published {
        let (a, b) = (
            String::from_utf8_lossy(ours),
            String::from_utf8_lossy(published),
        );
        let line = a
            .lines()
            .zip(b.lines())
            .position(|(x, y)| x != y)
            .map_or_else(|| "at the end".to_owned(), |i| format!("on line {}", i + 1));
        panic!("{what} differs from the published script's output {line}");
    }
}

#[test]
fn export_writes_the_published_association_and_ground_truth() {
    let dataset = fixture_dataset().expect("fixture copy");
    let root = dataset.path().display().to_string();
    run_cli(["slam", "export", "--dataset", &root]).expect("slam export");
    for scene in SCENES {
        let dir = dataset.path().join("data").join(scene);
        for name in ["association.txt", "trajectory_gt.txt"] {
            let ours = std::fs::read(dir.join(name)).expect("written");
            assert_same(&ours, &expected(scene, name), &format!("{scene}/{name}"));
        }
        // The settings carry the sequence's camera (its `_info.txt`: 192 x 144, fx = fy = 96 for
        // synth_room, 125.10963579275575 for synth_office).
        let settings = std::fs::read_to_string(dir.join("orbslam3_settings.yaml")).expect("yaml");
        let fx = if scene == "synth_room" {
            "96.0"
        } else {
            "125.10963579275575"
        };
        for line in [
            format!("Camera1.fx: {fx}"),
            format!("Camera1.fy: {fx}"),
            "Camera1.cx: 96.0".to_owned(),
            "Camera1.cy: 72.0".to_owned(),
            "Camera.width: 192".to_owned(),
            "Camera.height: 144".to_owned(),
            "Camera.fps: 30".to_owned(),
            "RGBD.DepthMapFactor: 1000.0".to_owned(),
        ] {
            assert!(
                settings.lines().any(|l| l == line),
                "{line} missing in {settings}"
            );
        }
    }
}

#[test]
fn import_writes_the_published_slam_poses() {
    let dataset = fixture_dataset().expect("fixture copy");
    let root = dataset.path().display().to_string();
    run_cli(["slam", "export", "--dataset", &root]).expect("slam export");
    for scene in SCENES {
        let trajectory = tests_dir()
            .join("fixtures/slam/published")
            .join(scene)
            .join("CameraTrajectory.txt");
        workspace_tests::slam_import(&root, scene, &trajectory, &[]).expect("slam import");
        let sequence = dataset.path().join("data").join(scene).join("sequence");
        let mut ours = Vec::new();
        for frame in 0..80 {
            let path = sequence.join(format!("frame-{frame:06}.slam.pose.txt"));
            ours.extend(std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())));
        }
        assert_same(
            &ours,
            &expected(scene, "slam_poses.txt"),
            &format!("{scene} slam.pose.txt"),
        );
        let record =
            workspace_tests::read_json(&sequence.join("../slam_import.json")).expect("record");
        assert_eq!(record["policy"], "error");
        assert_eq!(record["lost"], serde_json::json!([]));
    }
}

/// A scene with a missing frame file: the export names it (the published script would shift every
/// later timestamp instead).
#[test]
fn export_names_a_missing_frame_file() {
    let dataset = fixture_dataset().expect("fixture copy");
    let root = dataset.path().display().to_string();
    let missing = Path::new("data/synth_room/sequence/frame-000042.depth.pgm");
    std::fs::remove_file(dataset.path().join(missing)).expect("remove");
    let error = workspace_tests::error_text(run_cli([
        "slam",
        "export",
        "--dataset",
        &root,
        "--scene",
        "synth_room",
    ]));
    assert!(
        error.contains("frame-000042.depth.pgm: missing (frame 42 of the 80 frames"),
        "{error}"
    );
    let error = workspace_tests::error_text(run_cli([
        "slam",
        "export",
        "--dataset",
        &root,
        "--scene",
        "no_such_scene",
    ]));
    assert!(
        error.contains("no_such_scene/sequence/_info.txt"),
        "{error}"
    );
}
