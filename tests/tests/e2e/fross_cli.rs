//! `replica-ssg fross` and `eval` from the command line: flags and defaults, predicted 2D scene
//! graph input (JSON Lines) and `--slam-poses`.

use std::path::{Path, PathBuf};

use clap::Parser;
use replica_ssg::cli::{Cli, Command};
use replica_ssg::commands::fross::{
    self, FrossConfig, FrossInput, JacobianArg, LoneSlotZeroArg, SampleCountArg, WeightsArg,
};
use replica_ssg::config::SplitArg;
use schema::predicted_2dsg::{Predicted2dsgFrame, PredictedBox, PredictedRelationship};

fn fixture() -> PathBuf {
    workspace_tests::fross_fixture()
}

fn parse(args: &[&str]) -> Result<Cli, clap::Error> {
    Cli::try_parse_from(std::iter::once("replica-ssg").chain(args.iter().copied()))
}

#[test]
fn fross_flags_and_defaults() {
    let cli = parse(&[
        "fross",
        "--dataset",
        "d",
        "--split",
        "test",
        "--gt-2dsg",
        "--out",
        "p.json",
    ])
    .expect("parses");
    let Command::Fross(a) = cli.command else {
        panic!("expected fross");
    };
    assert_eq!(a.hellinger, 0.85);
    assert_eq!(a.jacobian, JacobianArg::Published);
    assert_eq!(a.weights, WeightsArg::Points);
    assert_eq!(a.sample_count, SampleCountArg::Real);
    assert_eq!(a.lone_slot_zero, LoneSlotZeroArg::Published);
    assert_eq!(a.object_threshold, 0.7);
    assert_eq!(a.top_k_relationships, 10);
    assert!(!a.slam_poses);
    // The defaults are the published settings.
    let config = FrossConfig::try_from(a).expect("validates");
    assert_eq!(config, FrossConfig::new("d", "p.json"));
    let cli = parse(&[
        "fross",
        "--dataset",
        "d",
        "--split",
        "val",
        "--predictions",
        "f.jsonl",
        "--slam-poses",
        "--hellinger",
        "0.7",
        "--jacobian",
        "exact",
        "--weights",
        "detections",
        "--sample-count",
        "published",
        "--object-threshold",
        "0.5",
        "--top-k-relationships",
        "20",
        "--out",
        "p.json",
    ])
    .expect("parses");
    let Command::Fross(a) = cli.command else {
        panic!("expected fross");
    };
    assert_eq!(a.split, SplitArg::Val);
    assert_eq!(a.predictions, Some(PathBuf::from("f.jsonl")));
    assert!(a.slam_poses && !a.gt_2dsg);
    assert_eq!(
        (a.hellinger, a.jacobian, a.weights, a.sample_count),
        (
            0.7,
            JacobianArg::Exact,
            WeightsArg::Detections,
            SampleCountArg::Published
        )
    );
    assert_eq!((a.object_threshold, a.top_k_relationships), (0.5, 20));
    let config = FrossConfig::try_from(a).expect("validates");
    assert_eq!(
        config.input,
        FrossInput::Predictions(PathBuf::from("f.jsonl"))
    );
    assert_eq!(config.split, schema::Split::Validation);
    assert_eq!(config.jacobian, ::fross::JacobianMode::Exact);
    // A threshold that is not positive does not validate.
    let cli = parse(&[
        "fross",
        "--dataset",
        "d",
        "--split",
        "test",
        "--gt-2dsg",
        "--hellinger=-1",
        "--out",
        "p",
    ])
    .expect("parses");
    let Command::Fross(a) = cli.command else {
        panic!("expected fross");
    };
    let error = FrossConfig::try_from(a).expect_err("negative threshold");
    assert_eq!(
        error.to_string(),
        "--hellinger: expected a positive number, found -1"
    );
    // Exactly one input.
    assert!(parse(&["fross", "--dataset", "d", "--split", "test", "--out", "p"]).is_err());
    assert!(
        parse(&[
            "fross",
            "--dataset",
            "d",
            "--split",
            "test",
            "--gt-2dsg",
            "--predictions",
            "f",
            "--out",
            "p"
        ])
        .is_err()
    );
    assert!(
        parse(&[
            "fross",
            "--dataset",
            "d",
            "--split",
            "train",
            "--gt-2dsg",
            "--out",
            "p"
        ])
        .is_err()
    );
}

#[test]
fn eval_flags() {
    let cli = parse(&[
        "eval",
        "--dataset",
        "d",
        "--split",
        "test",
        "--predictions",
        "p.json",
        "--json",
    ])
    .expect("parses");
    let Command::Eval(a) = cli.command else {
        panic!("expected eval");
    };
    assert!(a.json);
    assert_eq!(a.predictions, PathBuf::from("p.json"));
}

fn gt_args(dataset: &Path) -> FrossConfig {
    FrossConfig::new(dataset, "unused.json")
}

/// Writes the fixture's ground-truth 2D scene graphs as a predicted JSON Lines file: one-hot
/// class and predicate scores, plus a low-score box per frame that the threshold drops.
fn write_predicted_2dsg(path: &Path) {
    let coco: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(fixture().join("2DSG/test.json")).expect("test.json"),
    )
    .expect("json");
    let rel: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(fixture().join("2DSG/rel.json")).expect("rel.json"),
    )
    .expect("json");
    let mut lines = String::new();
    for image in coco["images"].as_array().expect("images") {
        let id = image["id"].as_u64().expect("id");
        let name = image["file_name"].as_str().expect("name");
        let (scene, frame) = name
            .trim_end_matches(".jpg")
            .rsplit_once('-')
            .expect("name");
        let mut boxes = Vec::new();
        for a in coco["annotations"].as_array().expect("annotations") {
            if a["image_id"].as_u64() != Some(id) {
                continue;
            }
            let b: Vec<f64> = a["bbox"]
                .as_array()
                .expect("bbox")
                .iter()
                .map(|v| v.as_f64().expect("number"))
                .collect();
            let mut scores = vec![0.0; 150];
            scores[a["category_id"].as_u64().expect("category") as usize - 1] = 1.0;
            boxes.push(PredictedBox {
                corners: [b[0], b[1], b[0] + b[2], b[1] + b[3]],
                scores,
            });
        }
        let relationships: Vec<PredictedRelationship> = rel["test"][id.to_string()]
            .as_array()
            .map(|v| {
                v.iter()
                    .map(|r| {
                        let mut scores = vec![0.0; 50];
                        scores[r[2].as_u64().expect("p") as usize] = 1.0;
                        PredictedRelationship {
                            subject: r[0].as_u64().expect("s") as u32,
                            object: r[1].as_u64().expect("o") as u32,
                            scores,
                        }
                    })
                    .collect()
            })
            .unwrap_or_default();
        // A distractor below the 0.7 threshold, last so indices above stay valid.
        let mut scores = vec![0.0; 150];
        scores[3] = 0.6;
        boxes.push(PredictedBox {
            corners: [10.0, 10.0, 60.0, 60.0],
            scores,
        });
        let frame = Predicted2dsgFrame {
            scene: scene.to_owned(),
            frame: frame.parse().expect("frame index"),
            boxes,
            relationships,
        };
        lines.push_str(&frame.to_line().expect("finite"));
        lines.push('\n');
    }
    std::fs::write(path, lines).expect("write jsonl");
}

#[test]
fn predicted_input_with_one_hot_scores_equals_the_ground_truth_run() {
    let dir = tempfile::tempdir().expect("temp dir");
    let jsonl = dir.path().join("2dsg.jsonl");
    write_predicted_2dsg(&jsonl);
    let (expected, _) = fross::compute(&gt_args(&fixture())).expect("gt run");
    let mut args = gt_args(&fixture());
    args.input = FrossInput::Predictions(jsonl);
    // The earlier triplets rule (the published one fills up to k with zero-score pairs):
    // one-hot triplets all score 1: keep them all (no frame has 1000).
    args.predicted_filter = ::fross::predicted::PredictedFilter::Triplets;
    args.top_k_relationships = 1000;
    let (predicted, summary) = fross::compute(&args).expect("predicted run");
    assert_eq!(summary.frames, 160);
    assert_eq!(predicted.input, "predictions");
    assert_eq!(predicted.scenes, expected.scenes);
    // Top-k cuts relationships: fewer votes in total.
    args.top_k_relationships = 2;
    let (cut, _) = fross::compute(&args).expect("predicted run");
    let votes = |p: &schema::predictions::Predictions| -> u64 {
        p.scenes
            .iter()
            .flat_map(|s| &s.edges)
            .flat_map(|e| &e.counts)
            .map(|&c| u64::from(c))
            .sum()
    };
    assert!(votes(&cut) < votes(&expected));
    assert!(votes(&cut) <= 2 * 160);
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("mkdir");
    for entry in std::fs::read_dir(from).expect("read dir") {
        let entry = entry.expect("entry");
        let target = to.join(entry.file_name());
        if entry.file_type().expect("type").is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), target).expect("copy");
        }
    }
}

#[test]
fn slam_poses_are_read_from_slam_pose_txt() {
    // A copy of the fixture whose slam.pose.txt files are the poses moved by (1, -2, 0.5) m:
    // every mean and point moves by that, covariances stay.
    let dir = tempfile::tempdir().expect("temp dir");
    copy_dir(&fixture(), dir.path());
    for scene in ["synth_room", "synth_office"] {
        let sequence = dir.path().join("data").join(scene).join("sequence");
        for frame in 0..80 {
            let pose = sequence.join(format!("frame-{frame:06}.pose.txt"));
            let text = std::fs::read_to_string(&pose).expect("pose");
            let mut rows: Vec<Vec<f64>> = text
                .lines()
                .map(|l| {
                    l.split_whitespace()
                        .map(|v| v.parse().expect("number"))
                        .collect()
                })
                .collect();
            for (row, shift) in rows.iter_mut().zip([1.0, -2.0, 0.5]) {
                row[3] += shift;
            }
            let shifted: String = rows
                .iter()
                .map(|r| r.iter().map(f64::to_string).collect::<Vec<_>>().join(" ") + "\n")
                .collect();
            std::fs::write(
                sequence.join(format!("frame-{frame:06}.slam.pose.txt")),
                shifted,
            )
            .expect("write slam pose");
        }
    }
    let (gt, _) = fross::compute(&gt_args(dir.path())).expect("gt poses");
    let mut args = gt_args(dir.path());
    args.slam_poses = true;
    let (slam, _) = fross::compute(&args).expect("slam poses");
    assert_eq!(slam.poses, "slam");
    for (a, b) in gt.scenes.iter().zip(&slam.scenes) {
        assert_eq!(a.nodes.len(), b.nodes.len());
        for (p, q) in a.nodes.iter().zip(&b.nodes) {
            assert_eq!(p.class, q.class);
            for (axis, shift) in [1.0, -2.0, 0.5].iter().enumerate() {
                assert!((q.mean[axis] - p.mean[axis] - shift).abs() < 1e-9);
                for col in 0..3 {
                    assert!((q.covariance[axis][col] - p.covariance[axis][col]).abs() < 1e-12);
                }
            }
        }
    }
}
