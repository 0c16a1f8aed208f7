//! The trajectories of the published sequences: frame counts of the 18 real scenes and the
//! published cameras of room_1 (tests/fixtures/poses).

use glam::DVec3;
use renderer::trajectory::{
    Keyframe, Trajectory, TrajectoryOptions, frame_budget, pose_from_keyframe, sequence_poses,
};
use sha2::Digest as _;

fn read_json(path: &str) -> serde_json::Value {
    let text = std::fs::read_to_string(path).expect("file present");
    serde_json::from_str(&text).expect("JSON")
}

fn real_trajectories() -> Vec<(String, Vec<Keyframe>)> {
    let json = read_json(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../replica_ssg/data/trajectories.json"
    ));
    json.as_object()
        .expect("object")
        .iter()
        .map(|(scene, keyframes)| {
            let keyframes = keyframes
                .as_array()
                .expect("array")
                .iter()
                .map(|k| {
                    let t: Vec<f64> = k["translation"]
                        .as_array()
                        .expect("t")
                        .iter()
                        .map(|v| v.as_f64().expect("f"))
                        .collect();
                    let r: Vec<f64> = k["rotation"]
                        .as_array()
                        .expect("r")
                        .iter()
                        .map(|v| v.as_f64().expect("f"))
                        .collect();
                    Keyframe::from_arrays([t[0], t[1], t[2]], [r[0], r[1], r[2], r[3]])
                })
                .collect();
            (scene.clone(), keyframes)
        })
        .collect()
}

fn room_1_fixture() -> serde_json::Value {
    read_json(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tests/fixtures/poses/room_1.json"
    ))
}

fn usizes(v: &serde_json::Value) -> Vec<usize> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_u64().expect("int") as usize)
        .collect()
}

#[test]
fn frame_counts_of_the_18_real_scenes() {
    // docs/replica-format.md sections 6.1 (keyframes) and 6.2 (F per scene, numpy 1.26.4).
    let expected = [
        ("apartment_0", 99, 8997),
        ("apartment_1", 23, 3600),
        ("apartment_2", 33, 3600),
        ("frl_apartment_0", 43, 3599),
        ("frl_apartment_1", 44, 3601),
        ("frl_apartment_2", 51, 3603),
        ("frl_apartment_3", 44, 3596),
        ("frl_apartment_4", 47, 3599),
        ("frl_apartment_5", 43, 3598),
        ("hotel_0", 38, 3600),
        ("office_0", 11, 3601),
        ("office_1", 13, 3598),
        ("office_2", 18, 3602),
        ("office_3", 19, 3602),
        ("office_4", 17, 3600),
        ("room_0", 20, 3601),
        ("room_1", 17, 3599),
        ("room_2", 16, 3602),
    ];
    let scenes = real_trajectories();
    assert_eq!(scenes.len(), 18);
    for (scene, keyframe_count, frames) in expected {
        let (_, keyframes) = scenes
            .iter()
            .find(|(s, _)| s == scene)
            .expect("scene present");
        assert_eq!(keyframes.len(), keyframe_count, "{scene} keyframes");
        let options = TrajectoryOptions::published(scene);
        let total = options.total_frames().expect("positive");
        assert_eq!(total, if scene == "apartment_0" { 9000 } else { 3600 });
        let budget = frame_budget(keyframes, total).expect("valid");
        assert_eq!(budget.iter().sum::<usize>(), frames, "{scene} frames");
        let trajectory = Trajectory::new(keyframes, &options).expect("valid");
        assert_eq!(trajectory.num_frames(), frames, "{scene} frames");
    }
}

#[test]
fn room_1_budget_equals_the_published_one() {
    let fixture = room_1_fixture();
    let scenes = real_trajectories();
    let (_, keyframes) = scenes.iter().find(|(s, _)| s == "room_1").expect("room_1");
    let poses = sequence_poses(keyframes, &TrajectoryOptions::published("room_1")).expect("valid");
    assert_eq!(poses.num_frames, 3599);
    assert_eq!(
        poses.frames_per_keyframe,
        usizes(&fixture["frames_per_keyframe"])
    );
    assert_eq!(poses.frame_times, usizes(&fixture["frame_times"]));
}

#[test]
fn room_1_agent_states_equal_the_published_ones() {
    let fixture = room_1_fixture();
    let scenes = real_trajectories();
    let (_, keyframes) = scenes.iter().find(|(s, _)| s == "room_1").expect("room_1");
    let poses = sequence_poses(keyframes, &TrajectoryOptions::published("room_1")).expect("valid");
    let states = &fixture["agent_states"];
    let frames = usizes(&states["frame_indices"]);
    let positions = states["position"].as_array().expect("array");
    let rotations = states["rotation_wxyz"].as_array().expect("array");
    let mut worst_position: f64 = 0.0;
    let mut worst_rotation: f64 = 0.0;
    for ((&f, p), r) in frames.iter().zip(positions).zip(rotations) {
        let p: Vec<f64> = p
            .as_array()
            .expect("p")
            .iter()
            .map(|v| v.as_f64().expect("f"))
            .collect();
        let r: Vec<f64> = r
            .as_array()
            .expect("r")
            .iter()
            .map(|v| v.as_f64().expect("f"))
            .collect();
        let h = poses.habitat[f];
        worst_position = worst_position.max(
            (h.position - DVec3::new(p[0], p[1], p[2]))
                .abs()
                .max_element(),
        );
        let q = [h.rotation.w, h.rotation.x, h.rotation.y, h.rotation.z];
        let d: f64 = q
            .iter()
            .zip(&r)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        worst_rotation = worst_rotation.max(d);
    }
    eprintln!(
        "agent states: worst position {worst_position:e}, worst quaternion {worst_rotation:e}"
    );
    assert!(worst_position < 1e-9, "{worst_position}");
    assert!(worst_rotation < 1e-9, "{worst_rotation}");
}

#[test]
fn room_1_poses_equal_the_published_cameras() {
    let fixture = room_1_fixture();
    let scenes = real_trajectories();
    let (_, keyframes) = scenes.iter().find(|(s, _)| s == "room_1").expect("room_1");
    let poses = sequence_poses(keyframes, &TrajectoryOptions::published("room_1")).expect("valid");
    let published = fixture["poses"].as_array().expect("poses");
    assert_eq!(published.len(), poses.poses.len());
    let mut worst: f64 = 0.0;
    let mut identical_frames = 0;
    let mut text = String::new();
    let mut published_text = String::new();
    let mut identical_text_frames = 0;
    for (pose, matrix) in poses.poses.iter().zip(published) {
        let start = text.len();
        let published_start = published_text.len();
        let m = pose.world_from_camera();
        let mut same = true;
        for (row, values) in matrix.as_array().expect("rows").iter().enumerate() {
            for (col, v) in values.as_array().expect("cols").iter().enumerate() {
                let v = v.as_f64().expect("number");
                let ours = m.col(col)[row];
                worst = worst.max((ours - v).abs());
                same &= ours == v;
            }
        }
        identical_frames += usize::from(same);
        for row in 0..3 {
            let line: Vec<String> = (0..4)
                .map(|col| schema::io::python_float_repr(m.col(col)[row]))
                .collect();
            text.push_str(&line.join(" "));
            text.push('\n');
            let rows = matrix.as_array().expect("rows");
            let line: Vec<String> = rows[row]
                .as_array()
                .expect("cols")
                .iter()
                .map(|v| schema::io::python_float_repr(v.as_f64().expect("number")))
                .collect();
            published_text.push_str(&line.join(" "));
            published_text.push('\n');
        }
        text.push_str("0 0 0 1\n");
        published_text.push_str("0 0 0 1\n");
        identical_text_frames += usize::from(text[start..] == published_text[published_start..]);
    }
    eprintln!(
        "room_1: worst pose difference {worst:e}, {identical_frames} of 3599 frames bit-identical, \
         {identical_text_frames} pose.txt texts identical"
    );
    assert!(worst < 1e-6, "worst difference {worst}");
    assert_eq!(identical_frames, identical_text_frames);
    // The pose.txt layout (Python repr of the widened float32 values, `0 0 0 1`) printed from the
    // published numbers gives the published bytes: the fixture's hash of all 3599 files in order.
    let hex = |text: &str| -> String {
        sha2::Sha256::digest(text.as_bytes())
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect()
    };
    let published_hash = fixture["pose_txt_sha256"].as_str().expect("hash");
    assert_eq!(hex(&published_text), published_hash);
    // Ours: the float32 chain reproduced bit for bit, so every pose.txt is byte-identical.
    assert_eq!(identical_frames, 3599);
    assert_eq!(hex(&text), published_hash);
}

#[test]
fn poses_at_keyframe_times_are_the_keyframes() {
    let scenes = real_trajectories();
    for (scene, keyframes) in &scenes {
        let options = TrajectoryOptions {
            jitter: false,
            ..TrajectoryOptions::published(scene)
        };
        let trajectory = Trajectory::new(keyframes, &options).expect("valid");
        for (k, &t) in keyframes.iter().zip(trajectory.knot_times()) {
            let ours = trajectory.pose_at(t as f64);
            let expected = pose_from_keyframe(k).expect("unit quaternion");
            assert!(
                (ours.translation - expected.translation).length() < 1e-12,
                "{scene} t={t}"
            );
            // Rotation matrices from normalised quaternions: equal to rounding.
            assert!(
                ours.rotation.abs_diff_eq(expected.rotation, 1e-6),
                "{scene} t={t}"
            );
        }
    }
    // With jitter, frame 0 and every frame f = 0 mod 40 has zero noise: frame 0 is keyframe 0.
    let (scene, keyframes) = &scenes[0];
    let trajectory =
        Trajectory::new(keyframes, &TrajectoryOptions::published(scene)).expect("valid");
    let first = pose_from_keyframe(&keyframes[0]).expect("unit");
    assert!((trajectory.pose_at(0.0).translation - first.translation).length() < 1e-12);
}
