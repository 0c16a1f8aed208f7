//! `replica-ssg render --poses-only` on the vendored real trajectories: `_info.txt` and the right
//! number of `pose.txt` files for every scene, through the command line.

use std::path::Path;

use clap::Parser as _;

/// A dataset root whose `ReplicaSSG/trajectories.json` is the vendored published one.
fn real_root() -> tempfile::TempDir {
    let root = tempfile::tempdir().expect("temp dir");
    let annotations = root.path().join("ReplicaSSG");
    std::fs::create_dir_all(&annotations).expect("mkdir");
    std::fs::copy(
        workspace_tests::published_data().join("trajectories.json"),
        annotations.join("trajectories.json"),
    )
    .expect("copy trajectories.json");
    root
}

fn run(args: &[&str]) -> anyhow::Result<std::process::ExitCode> {
    let mut argv = vec!["replica-ssg", "render"];
    argv.extend_from_slice(args);
    replica_ssg::run(replica_ssg::cli::Cli::try_parse_from(argv)?)
}

fn frame_files(dir: &Path, suffix: &str) -> usize {
    std::fs::read_dir(dir)
        .expect("sequence dir")
        .filter(|e| {
            e.as_ref()
                .ok()
                .and_then(|e| {
                    e.file_name()
                        .to_str()
                        .map(|n| n.starts_with("frame-") && n.ends_with(suffix))
                })
                .unwrap_or(false)
        })
        .count()
}

#[test]
fn poses_only_knows_the_frame_count_of_all_18_scenes() {
    // Frame counts: docs/replica-format.md section 6.2 (F per scene, computed with numpy 1.26.4).
    // Each scene writes only its last frames (`--frames` past the end is clamped to the
    // sequence), so the test costs seconds instead of 70,000 files; every frame of a whole
    // scene is written and compared in `room_1_files_equal_the_published_ones`.
    let expected = [
        ("apartment_0", 8997),
        ("apartment_1", 3600),
        ("apartment_2", 3600),
        ("frl_apartment_0", 3599),
        ("frl_apartment_1", 3601),
        ("frl_apartment_2", 3603),
        ("frl_apartment_3", 3596),
        ("frl_apartment_4", 3599),
        ("frl_apartment_5", 3598),
        ("hotel_0", 3600),
        ("office_0", 3601),
        ("office_1", 3598),
        ("office_2", 3602),
        ("office_3", 3602),
        ("office_4", 3600),
        ("room_0", 3601),
        ("room_1", 3599),
        ("room_2", 3602),
    ];
    let root = real_root();
    let root_str = root.path().to_str().expect("utf-8 path");
    for (scene, frames) in expected {
        let range = format!("{}..{}", frames - 3, frames + 5);
        run(&[
            "--dataset",
            root_str,
            "--scene",
            scene,
            "--poses-only",
            "--frames",
            &range,
        ])
        .expect("render --poses-only");
        let dir = root.path().join("data").join(scene).join("sequence");
        assert_eq!(frame_files(&dir, ".pose.txt"), 3, "{scene}");
        assert_eq!(
            frame_files(&dir, ".color.jpg"),
            0,
            "{scene}: nothing rendered"
        );
        let info = std::fs::read_to_string(dir.join("_info.txt")).expect("_info.txt");
        assert!(
            info.ends_with(&format!("m_frames.size = {frames}\n")),
            "{scene}: {info}"
        );
        assert!(
            dir.join(format!("frame-{:06}.pose.txt", frames - 1))
                .is_file()
        );
        assert!(
            !dir.join(format!("frame-{frames:06}.pose.txt")).exists(),
            "{scene}: one too many"
        );
    }
}

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("fixture")).expect("JSON")
}

#[test]
fn room_1_files_equal_the_published_ones() {
    let fixture = read_json(&workspace_tests::tests_dir().join("fixtures/poses/room_1.json"));
    let root = real_root();
    let root_str = root.path().to_str().expect("utf-8 path");
    run(&["--dataset", root_str, "--scene", "room_1", "--poses-only"])
        .expect("render --poses-only");
    let dir = root.path().join("data/room_1/sequence");
    // _info.txt: byte-identical to the published one.
    let info = std::fs::read_to_string(dir.join("_info.txt")).expect("_info.txt");
    assert_eq!(info, fixture["info_txt"].as_str().expect("text"));
    // Every pose.txt to 1e-6 of the published matrix, and byte-identical to the published text
    // (Python's repr of each float32 value, then `0 0 0 1`).
    let poses = fixture["poses"].as_array().expect("poses");
    let mut worst: f64 = 0.0;
    let mut identical = 0;
    for (frame, matrix) in poses.iter().enumerate() {
        let path = dir.join(format!("frame-{frame:06}.pose.txt"));
        let mut published = String::new();
        for row in &matrix.as_array().expect("rows")[..3] {
            let numbers: Vec<String> = row
                .as_array()
                .expect("cols")
                .iter()
                .map(|v| schema::io::python_float_repr(v.as_f64().expect("number")))
                .collect();
            published.push_str(&numbers.join(" "));
            published.push('\n');
        }
        published.push_str("0 0 0 1\n");
        identical += usize::from(std::fs::read_to_string(&path).expect("pose.txt") == published);
        let pose = schema::sequence::read_pose_txt(&path).expect("pose.txt parses");
        let m = pose.world_from_camera();
        for (row, values) in matrix.as_array().expect("rows").iter().enumerate() {
            for (col, v) in values.as_array().expect("cols").iter().enumerate() {
                worst = worst.max((m.col(col)[row] - v.as_f64().expect("number")).abs());
            }
        }
    }
    assert!(worst < 1e-6, "worst difference {worst}");
    assert_eq!(identical, 3599, "byte-identical pose.txt files");
}

#[test]
fn frame_ranges_shard_a_scene_and_the_vendored_folder_layout_works() {
    let root = real_root();
    let root_str = root.path().to_str().expect("utf-8 path");
    let dir = root.path().join("data/office_0/sequence");
    // Two shards of a job array; the last asks for more than there is (clamped to 3601).
    run(&[
        "--dataset",
        root_str,
        "--scene",
        "office_0",
        "--poses-only",
        "--frames",
        "0..2000",
    ])
    .expect("shard 0");
    assert_eq!(frame_files(&dir, ".pose.txt"), 2000);
    run(&[
        "--dataset",
        root_str,
        "--scene",
        "office_0",
        "--poses-only",
        "--frames",
        "2000..4000",
    ])
    .expect("shard 1");
    assert_eq!(frame_files(&dir, ".pose.txt"), 3601);
    // A range past the end is an error naming the frame count.
    let error = run(&[
        "--dataset",
        root_str,
        "--scene",
        "office_0",
        "--poses-only",
        "--frames",
        "3601..",
    ])
    .expect_err("empty range");
    assert!(format!("{error:#}").contains("0..3601"), "{error:#}");
    // An unknown scene names the file and the scenes it has.
    let error = run(&["--dataset", root_str, "--scene", "office_9", "--poses-only"])
        .expect_err("unknown scene");
    let message = format!("{error:#}");
    assert!(
        message.contains("office_9")
            && message.contains("trajectories.json")
            && message.contains("room_1"),
        "{message}"
    );
    // A folder holding the annotation files directly (the layout of replica_ssg/data).
    let flat = tempfile::tempdir().expect("temp dir");
    for name in ["trajectories.json", "relationships.json"] {
        std::fs::copy(
            workspace_tests::published_data().join(name),
            flat.path().join(name),
        )
        .expect("copy");
    }
    let flat_str = flat.path().to_str().expect("utf-8 path");
    run(&[
        "--dataset",
        flat_str,
        "--scene",
        "office_1",
        "--poses-only",
        "--seconds",
        "1",
    ])
    .expect("flat layout");
    let dir = flat.path().join("data/office_1/sequence");
    // 60 fps x 1 s = 60 frames requested; 12 segments of at least one frame each.
    let info = std::fs::read_to_string(dir.join("_info.txt")).expect("_info.txt");
    let frames = frame_files(&dir, ".pose.txt");
    assert!(info.ends_with(&format!("m_frames.size = {frames}\n")));
    assert!((55..=65).contains(&frames), "{frames}");
}

#[test]
fn other_settings_in_the_same_folder_are_refused() {
    let root = real_root();
    let root_str = root.path().to_str().expect("utf-8 path");
    run(&[
        "--dataset",
        root_str,
        "--scene",
        "room_2",
        "--poses-only",
        "--frames",
        "0..10",
    ])
    .expect("first");
    let error = run(&[
        "--dataset",
        root_str,
        "--scene",
        "room_2",
        "--poses-only",
        "--width",
        "640",
        "--frames",
        "0..10",
    ])
    .expect_err("other width");
    assert!(format!("{error:#}").contains("--overwrite"), "{error:#}");
    run(&[
        "--dataset",
        root_str,
        "--scene",
        "room_2",
        "--poses-only",
        "--width",
        "640",
        "--frames",
        "0..10",
        "--overwrite",
    ])
    .expect("with --overwrite");
}
