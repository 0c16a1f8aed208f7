//! Property tests (issue 9, item 6): every writer of `schema` followed by its reader gives back
//! equal values, on generated values (proptest). The expected value is the input itself, except
//! where the format rounds on purpose (named at each test: `pose.txt` keeps float32, the
//! ORB-SLAM3 trajectory style `%.9f`, `slam.pose.txt` `%.10f`).

use std::collections::BTreeMap;
use std::path::Path;

use glam::{DMat3, DQuat, DVec3, Vec3};
use proptest::prelude::*;
use schema::coco::{CocoAnnotation, CocoCategory, CocoFile, CocoImage, FrameRelationship, RelFile};
use schema::instance_cloud::{InstanceCloud, InstancePoint};
use schema::objects::{ObjectEntry, ScanObjects};
use schema::predicted_2dsg::{Predicted2dsgFrame, PredictedBox, PredictedRelationship};
use schema::predictions::{
    KeyframeRecord, PredictedEdge, PredictedNode, PredictionOptions, Predictions, ScenePredictions,
};
use schema::relationships::ScanRelationships;
use schema::render_manifest::{FrameLog, FrameRecord, RenderSettings};
use schema::sequence::{DepthImage, InstanceBox, SequenceInfo};
use schema::slam::{
    Association, AssociationLine, LostPolicy, OrbSlamSettings, SlamImportRecord, TumPose, TumStyle,
    TumTrajectory,
};
use schema::trajectories::SceneTrajectory;
use schema::{
    ClassMapping, InstanceId, Intrinsics, Keyframe, ObjectsFile, Pose, PredicateIndex,
    Relationship, RelationshipsFile, SceneList, Split, Trajectories,
};

fn config() -> ProptestConfig {
    ProptestConfig::with_cases(64)
}

/// A finite double over many magnitudes (and signed zeros), as JSON and text writers meet them.
fn finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        -1e3..1e3_f64,
        any::<f64>().prop_filter("finite", |v| v.is_finite()),
        Just(0.0),
        Just(-0.0),
        Just(1e-300),
    ]
}

/// A scene name every reader accepts (`schema::layout::check_scene_name`).
fn scene_name() -> impl Strategy<Value = String> {
    "[a-z][a-z0-9_]{0,12}".prop_filter("valid scene name", |s| {
        schema::layout::check_scene_name(s).is_ok()
    })
}

/// Printable label text with quotes, backslashes and non-ASCII letters (JSON escapes).
fn label() -> impl Strategy<Value = String> {
    "[a-zA-Z0-9 _\\-\"\\\\éß]{1,16}"
}

fn temp_file(name: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join(name);
    (dir, path)
}

fn f32_widened() -> impl Strategy<Value = f64> {
    (-1e4_f32..1e4_f32).prop_map(f64::from)
}

proptest! {
    #![proptest_config(config())]

    /// `pose.txt` keeps float32 (the published chain's precision): a pose of float32 values
    /// reads back exactly.
    #[test]
    fn pose_txt(values in prop::array::uniform12(f32_widened())) {
        let pose = Pose {
            rotation: DMat3::from_cols_array(&values[..9].try_into().expect("9")),
            translation: DVec3::from_slice(&values[9..]),
        };
        let (_dir, path) = temp_file("frame-000000.pose.txt");
        schema::sequence::write_pose_txt(&path, &pose).expect("write");
        prop_assert_eq!(schema::sequence::read_pose_txt(&path).expect("read"), pose);
    }

    /// `slam.pose.txt` is `%.10f`: a pose of multiples of 2^-10 (exact in ten decimals) reads
    /// back exactly through the `pose.txt` reader that `fross --slam-poses` uses.
    #[test]
    fn slam_pose_txt(values in prop::array::uniform12(-1_000_000_i64..1_000_000)) {
        let values = values.map(|v| v as f64 / 1024.0);
        let pose = Pose {
            rotation: DMat3::from_cols_array(&values[..9].try_into().expect("9")),
            translation: DVec3::from_slice(&values[9..]),
        };
        let (_dir, path) = temp_file("frame-000000.slam.pose.txt");
        schema::slam::write_slam_pose_txt(&path, &pose).expect("write");
        prop_assert_eq!(schema::sequence::read_pose_txt(&path).expect("read"), pose);
    }

    #[test]
    fn info_txt(
        color in (1..=schema::sequence::MAX_IMAGE_SIDE, 1..=schema::sequence::MAX_IMAGE_SIDE,
                  prop::array::uniform4(finite())),
        depth in (1..=schema::sequence::MAX_IMAGE_SIDE, 1..=schema::sequence::MAX_IMAGE_SIDE,
                  prop::array::uniform4(finite())),
        depth_shift in 1..u32::MAX,
        extrinsics in prop::array::uniform16(finite()),
        num_frames in any::<usize>(),
    ) {
        // The reader wants fx, fy > 0.
        let camera = |(width, height, [fx, fy, cx, cy]): (u32, u32, [f64; 4])| Intrinsics {
            width, height, fx: fx.abs().max(1e-3), fy: fy.abs().max(1e-3), cx, cy,
        };
        let info = SequenceInfo {
            color: camera(color),
            depth: camera(depth),
            depth_shift,
            color_extrinsic: extrinsics,
            depth_extrinsic: extrinsics.map(|v| -v),
            num_frames,
        };
        let (_dir, path) = temp_file("_info.txt");
        info.write(&path).expect("write");
        prop_assert_eq!(SequenceInfo::read(&path).expect("read"), info);
    }

    #[test]
    fn bb_txt(boxes in prop::collection::vec(
        (any::<u32>(), any::<u32>(), any::<u32>(), any::<u32>(), any::<u32>()), 0..20)) {
        let boxes: Vec<InstanceBox> = boxes
            .into_iter()
            .map(|(id, a, b, c, d)| InstanceBox {
                id: InstanceId(id),
                x1: a.min(c),
                y1: b.min(d),
                x2: a.max(c),
                y2: b.max(d),
            })
            .collect();
        let (_dir, path) = temp_file("frame-000000.bb.txt");
        schema::sequence::write_boxes(&path, &boxes).expect("write");
        prop_assert_eq!(schema::sequence::read_boxes(&path).expect("read"), boxes);
    }

    #[test]
    fn depth_pgm((width, height, depth_mm) in (1_u32..24, 1_u32..24).prop_flat_map(|(w, h)| {
        (Just(w), Just(h), prop::collection::vec(any::<u16>(), (w * h) as usize))
    })) {
        let image = DepthImage { width, height, depth_mm };
        let (_dir, path) = temp_file("frame-000000.depth.pgm");
        image.write_pgm(&path).expect("write");
        prop_assert_eq!(DepthImage::read_pgm(&path).expect("read"), image);
    }

    #[test]
    fn objects_json(scans in prop::collection::vec(
        (scene_name(), prop::collection::vec(label(), 0..6)), 0..4)) {
        let file = ObjectsFile {
            scans: scans
                .into_iter()
                .map(|(scan, labels)| ScanObjects {
                    scan,
                    objects: labels
                        .into_iter()
                        .enumerate()
                        .map(|(i, label)| ObjectEntry { id: InstanceId(i as u32), label })
                        .collect(),
                })
                .collect(),
        };
        let (_dir, path) = temp_file("objects.json");
        file.write(&path).expect("write");
        prop_assert_eq!(ObjectsFile::read(&path).expect("read"), file);
    }

    #[test]
    fn relationships_json(scans in prop::collection::vec(
        (scene_name(), prop::collection::vec((any::<u32>(), any::<u32>(), 0_usize..40, label()), 0..6)),
        0..4)) {
        let file = RelationshipsFile {
            scans: scans
                .into_iter()
                .map(|(scan, list)| ScanRelationships {
                    scan,
                    relationships: list
                        .into_iter()
                        .map(|(s, o, p, predicate)| Relationship {
                            subject: InstanceId(s),
                            object: InstanceId(o),
                            predicate_index: PredicateIndex(p),
                            predicate,
                        })
                        .collect(),
                })
                .collect(),
        };
        let (_dir, path) = temp_file("relationships.json");
        file.write(&path).expect("write");
        prop_assert_eq!(RelationshipsFile::read(&path).expect("read"), file);
    }

    #[test]
    fn mapping_json(
        replica in prop::collection::btree_map(label(), label(), 0..6),
        classes in prop::collection::btree_set(label(), 0..6),
        predicates in prop::collection::btree_set(label(), 0..6),
    ) {
        let mapping = ClassMapping::new(
            replica.into_iter().collect(),
            classes.into_iter().collect(),
            predicates.into_iter().collect(),
            Path::new("m.json"),
        )
        .expect("unique names");
        let (_dir, path) = temp_file("replica_to_visual_genome.json");
        mapping.write(&path).expect("write");
        prop_assert_eq!(ClassMapping::read(&path).expect("read"), mapping);
    }

    #[test]
    fn trajectories_json(scenes in prop::collection::btree_map(
        scene_name(),
        prop::collection::vec((prop::array::uniform3(finite()), prop::array::uniform4(finite())), 0..5),
        0..4)) {
        let trajectories = Trajectories {
            scenes: scenes
                .into_iter()
                .map(|(scene, keyframes)| SceneTrajectory {
                    scene,
                    keyframes: keyframes
                        .into_iter()
                        .map(|(t, r)| Keyframe::from_arrays(t, r))
                        .collect(),
                })
                .collect(),
        };
        let (_dir, path) = temp_file("trajectories.json");
        trajectories.write(&path).expect("write");
        prop_assert_eq!(Trajectories::read(&path).expect("read"), trajectories);
    }

    #[test]
    fn split_list(scenes in prop::collection::btree_set(scene_name(), 0..8)) {
        let list = SceneList::new(scenes.into_iter().collect());
        let (_dir, path) = temp_file("test_scans.txt");
        list.write(&path).expect("write");
        prop_assert_eq!(SceneList::read(&path).expect("read"), list);
    }

    #[test]
    fn coco_json(
        images in prop::collection::vec((any::<u64>(), scene_name(), 0..10_000_u32, 0..10_000_u32), 0..5),
        annotations in prop::collection::vec(
            (any::<u64>(), 1..150_u32, any::<u64>(), any::<u64>(), prop::array::uniform4(0..10_000_u32)),
            0..8),
        categories in prop::collection::vec(label(), 0..5),
    ) {
        let file = CocoFile {
            images: images
                .into_iter()
                .map(|(id, scene, width, height)| CocoImage {
                    id,
                    file_name: format!("{scene}-000000.jpg"),
                    width,
                    height,
                })
                .collect(),
            annotations: annotations
                .into_iter()
                .map(|(id, category_id, image_id, area, bbox)| CocoAnnotation {
                    id,
                    category_id,
                    iscrowd: 0,
                    image_id,
                    area,
                    bbox,
                })
                .collect(),
            categories: categories
                .into_iter()
                .enumerate()
                .map(|(i, name)| CocoCategory { id: i as u32 + 1, name })
                .collect(),
        };
        let (_dir, path) = temp_file("test.json");
        file.write(&path).expect("write");
        prop_assert_eq!(CocoFile::read(&path).expect("read"), file);
    }

    #[test]
    fn rel_json(
        splits in prop::array::uniform3(prop::collection::btree_map(
            any::<u64>(),
            prop::collection::vec((0..50_usize, 0..50_usize, 0..50_usize), 0..4),
            0..4)),
        predicates in prop::collection::vec(label(), 0..5),
    ) {
        let mut file = RelFile { rel_categories: predicates, ..RelFile::default() };
        for (split, images) in Split::ALL.into_iter().zip(splits) {
            let map: BTreeMap<u64, Vec<FrameRelationship>> = images
                .into_iter()
                .map(|(image, list)| {
                    let list = list
                        .into_iter()
                        .map(|(subject, object, predicate_index)| FrameRelationship {
                            subject,
                            object,
                            predicate_index,
                        })
                        .collect();
                    (image, list)
                })
                .collect();
            *file.split_mut(split) = map;
        }
        let (_dir, path) = temp_file("rel.json");
        file.write(&path).expect("write");
        prop_assert_eq!(RelFile::read(&path).expect("read"), file);
    }

    /// A predicted 2D scene graph line (JSON Lines), through `to_line` and `read`.
    #[test]
    fn predicted_2dsg(frames in prop::collection::btree_map(
        (scene_name(), any::<u32>()),
        (
            prop::collection::vec((prop::array::uniform4(finite()), prop::collection::vec(finite(), 3)), 1..4),
            prop::collection::vec((0..4_u32, 0..4_u32, prop::collection::vec(finite(), 2)), 0..3),
        ),
        1..4)) {
        let frames: Vec<Predicted2dsgFrame> = frames
            .into_iter()
            .map(|((scene, frame), (boxes, relationships))| {
                let n = boxes.len() as u32;
                Predicted2dsgFrame {
                    scene,
                    frame,
                    boxes: boxes
                        .into_iter()
                        .map(|([a, b, c, d], scores)| PredictedBox {
                            // The reader wants x1 <= x2 and y1 <= y2.
                            corners: [a.min(c), b.min(d), a.max(c), b.max(d)],
                            scores,
                        })
                        .collect(),
                    relationships: relationships
                        .into_iter()
                        .map(|(s, o, scores)| PredictedRelationship {
                            subject: s % n,
                            object: o % n,
                            scores,
                        })
                        .collect(),
                }
            })
            .collect();
        let text: String = frames
            .iter()
            .map(|f| f.to_line().expect("finite") + "\n")
            .collect();
        let (_dir, path) = temp_file("predicted.jsonl");
        std::fs::write(&path, text).expect("write");
        let back = schema::predicted_2dsg::read(&path, 3, 2).expect("read");
        let back: Vec<Predicted2dsgFrame> = back
            .into_iter()
            .map(|f| match f {
                schema::predicted_2dsg::PredictedFrame::V1(f) => f,
                schema::predicted_2dsg::PredictedFrame::V2(_) => panic!("version 1 written"),
            })
            .collect();
        prop_assert_eq!(back, frames);
    }

    #[test]
    fn predictions(scenes in prop::collection::btree_map(
        scene_name(),
        (any::<u64>(), prop::collection::vec(
            (0..3_u32, prop::array::uniform3(finite()), prop::array::uniform3(prop::array::uniform3(finite())),
             finite(), any::<u64>(), prop::collection::vec(prop::array::uniform3(finite()), 0..3),
             any::<bool>()),
            0..4)),
        0..3),
        thresholds in (finite(), finite()),
    ) {
        let scenes: Vec<ScenePredictions> = scenes
            .into_iter()
            .map(|(scene, (frames, nodes))| {
                let n = nodes.len() as u64;
                let nodes: Vec<PredictedNode> = nodes
                    .into_iter()
                    .enumerate()
                    .map(|(i, (class, mean, covariance, weight, detections, points, scores))| PredictedNode {
                        id: i as u64 * 7,
                        class,
                        mean,
                        covariance,
                        weight,
                        detections,
                        points,
                        class_scores: scores.then(|| vec![0.25, 0.5, 0.25]),
                    })
                    .collect();
                let edges = (0..n.saturating_sub(1))
                    .map(|i| PredictedEdge { subject: i * 7, object: (i + 1) * 7, counts: vec![i as u32, 1] })
                    .collect();
                ScenePredictions { scene, frames, nodes, edges }
            })
            .collect();
        let predictions = Predictions {
            format: schema::predictions::FORMAT.into(),
            version: schema::predictions::VERSION,
            split: "test".into(),
            input: "gt-2dsg".into(),
            poses: "gt".into(),
            options: PredictionOptions {
                hellinger_threshold: thresholds.0,
                jacobian: "published".into(),
                weights: "published".into(),
                sample_count: "published".into(),
                lone_slot_zero: "published".into(),
                object_threshold: thresholds.1,
                top_k_relationships: 3,
                merger: "gaussian".into(),
                predicted_filter: "published".into(),
                keyframes: KeyframeRecord::default(),
            },
            num_object_classes: 3,
            num_predicates: 2,
            object_classes: vec!["a".into(), "b".into(), "c".into()],
            predicates: vec!["on".into(), "near".into()],
            frame_count: 10,
            keyframe_count: 4,
            scenes,
        };
        let (_dir, path) = temp_file("predictions.json");
        predictions.write(&path).expect("write");
        prop_assert_eq!(Predictions::read(&path).expect("read"), predictions);
    }

    #[test]
    fn render_manifest(
        size in (1..=schema::sequence::MAX_IMAGE_SIDE, 1..=schema::sequence::MAX_IMAGE_SIDE),
        numbers in prop::array::uniform3(finite()),
        num_frames in any::<usize>(),
        jitter in any::<bool>(),
        color in prop_oneof![Just("ptex"), Just("vertex")],
        renderer in prop_oneof![Just(None), Just(Some("cpu".to_owned())), Just(Some("gpu".to_owned()))],
        keyframes in prop::collection::vec((prop::array::uniform3(finite()), prop::array::uniform4(finite())), 0..4),
    ) {
        let settings = RenderSettings {
            format: schema::render_manifest::FORMAT.into(),
            version: schema::render_manifest::VERSION,
            toolkit_version: "0.1.0".into(),
            width: size.0,
            height: size.1,
            hfov: numbers[0],
            fps: numbers[1],
            seconds: numbers[2],
            num_frames,
            color: color.into(),
            jitter,
            trajectory_hash: schema::render_manifest::trajectory_hash(&keyframes),
            renderer,
        };
        let (_dir, path) = temp_file("_render.json");
        settings.write(&path).expect("write");
        prop_assert_eq!(RenderSettings::read_if_exists(&path).expect("read"), Some(settings));
    }

    #[test]
    fn frame_log(records in prop::collection::btree_map(
        any::<usize>(),
        prop::collection::btree_map("[a-z]{1,6}\\.[a-z]{3}", (any::<u64>(), any::<u32>()), 0..4),
        0..6)) {
        let (_dir, path) = temp_file("_frames.jsonl");
        let mut expected = FrameLog::default();
        for (frame, files) in records {
            let crc32 = files.iter().map(|(name, &(_, crc))| (name.clone(), crc)).collect();
            let files = files.into_iter().map(|(name, (size, _))| (name, size)).collect();
            let record = FrameRecord { frame, files, crc32 };
            FrameLog::append(&path, &record).expect("append");
            expected.frames.insert(frame, record);
        }
        prop_assert_eq!(FrameLog::read(&path).expect("read"), (expected, 0));
    }

    #[test]
    fn instance_cloud(points in prop::collection::vec(
        (prop::array::uniform3(-1e4_f32..1e4), any::<[u8; 3]>(), any::<u16>()), 0..20)) {
        let cloud = InstanceCloud {
            points: points
                .into_iter()
                .map(|(p, color, object_id)| InstancePoint {
                    position: Vec3::from_array(p),
                    color,
                    object_id,
                })
                .collect(),
        };
        let (_dir, path) = temp_file("labels.instances.annotated.v2.ply");
        cloud.write(&path).expect("write");
        prop_assert_eq!(InstanceCloud::read(&path).expect("read"), cloud);
    }

    #[test]
    fn association_txt(lines in prop::collection::vec((0..1_000_000_u32, 0..1_000_000_u32), 0..6)) {
        let association = Association {
            lines: lines
                .into_iter()
                .enumerate()
                .map(|(i, (a, b))| AssociationLine {
                    rgb_time: f64::from(a) / 8.0,
                    rgb: format!("frame-{i:06}.color.jpg"),
                    depth_time: f64::from(b) / 8.0,
                    depth: format!("frame-{i:06}.depth.pgm"),
                })
                .collect(),
        };
        let (_dir, path) = temp_file("association.txt");
        association.write(&path).expect("write");
        prop_assert_eq!(Association::read(&path).expect("read"), association);
    }

    /// The published ground-truth style is Python `repr` (exact); ORB-SLAM3's is `%.6f` /
    /// `%.9f`, exact for multiples of 2^-6 (timestamps) and 2^-9 (values) of moderate size.
    #[test]
    fn tum_trajectory(poses in prop::collection::vec(
        (0..1_000_000_i64, prop::array::uniform7(-1_000_000_i64..1_000_000)), 0..6)) {
        let trajectory = TumTrajectory {
            poses: poses
                .into_iter()
                .map(|(t, v)| {
                    let v = v.map(|v| v as f64 / 512.0);
                    TumPose {
                        timestamp: t as f64 / 64.0,
                        translation: DVec3::new(v[0], v[1], v[2]),
                        // The reader wants a non-zero quaternion.
                        rotation: DQuat::from_xyzw(v[3], v[4], v[5], v[6].abs() + 1.0),
                    }
                })
                .collect(),
        };
        for style in [TumStyle::PublishedGroundTruth, TumStyle::OrbSlam3] {
            let (_dir, path) = temp_file("trajectory.txt");
            trajectory.write(&path, style).expect("write");
            prop_assert_eq!(TumTrajectory::read(&path).expect("read"), trajectory.clone());
        }
    }

    #[test]
    fn orbslam_settings(
        k in prop::array::uniform4(f32_widened()),
        size in (1..=schema::sequence::MAX_IMAGE_SIDE, 1..=schema::sequence::MAX_IMAGE_SIDE),
        fps in 1..1000_u32,
        factor in f32_widened(),
    ) {
        let settings = OrbSlamSettings {
            fx: k[0], fy: k[1], cx: k[2], cy: k[3],
            width: size.0, height: size.1, fps, depth_map_factor: factor,
        };
        let (_dir, path) = temp_file("orbslam3_settings.yaml");
        settings.write(&path).expect("write");
        prop_assert_eq!(OrbSlamSettings::read(&path).expect("read"), settings);
    }

    #[test]
    fn slam_import_record(
        frames in 0..10_000_usize,
        lost in prop::collection::btree_set(0..10_000_usize, 0..6),
        policy in prop_oneof![Just(LostPolicy::Error), Just(LostPolicy::Skip), Just(LostPolicy::Hold)],
    ) {
        let record = SlamImportRecord {
            trajectory: "CameraTrajectory.txt".into(),
            policy,
            // The reader wants lost frames below the frame count.
            frames: frames.max(lost.last().map_or(0, |l| l + 1)),
            lost: lost.into_iter().collect(),
        };
        let (_dir, path) = temp_file("slam_import.json");
        record.write(&path).expect("write");
        prop_assert_eq!(SlamImportRecord::read(&path).expect("read"), record);
    }
}

/// The `pose.txt` writer refuses what its reader refuses (float32 `inf`, `nan`), so a written
/// pose always reads back. Before: 1e300 was written as `inf`.
#[test]
fn pose_txt_writer_refuses_non_finite_float32() {
    let (_dir, path) = temp_file("frame-000000.pose.txt");
    for bad in [
        1e300,
        f64::NAN,
        f64::NEG_INFINITY,
        f64::from(f32::MAX) * 2.0,
    ] {
        let pose = Pose {
            rotation: DMat3::IDENTITY,
            translation: DVec3::new(0.0, bad, 0.0),
        };
        assert!(!schema::sequence::pose_is_writable(&pose));
        let message = schema::sequence::write_pose_txt(&path, &pose)
            .expect_err("refused")
            .to_string();
        assert!(message.contains("finite float32"), "{message}");
        assert!(!path.exists());
    }
    let edge = Pose {
        rotation: DMat3::IDENTITY,
        translation: DVec3::new(f64::from(f32::MAX), 0.0, 0.0),
    };
    schema::sequence::write_pose_txt(&path, &edge).expect("float32 max is finite");
    assert_eq!(schema::sequence::read_pose_txt(&path).expect("read"), edge);
}
