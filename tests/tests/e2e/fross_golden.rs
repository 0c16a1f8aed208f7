//! The golden fixture: `replica-ssg fross --gt-2dsg --sample-count published` and
//! `replica-ssg eval` on `tests/fixtures/fross` must reproduce the published FROSS predictions
//! (classes, points, edges and counts exactly; means, covariances and points to 1e-9 relative)
//! and the published `evaluate.py` recalls exactly, at Hellinger thresholds 0.85 and 0.7.

use std::path::PathBuf;

use ::fross::keyframe::KeyframeStrategy;
use replica_ssg::commands::eval::{self, EvalConfig};
use replica_ssg::commands::fross::{self, FrossConfig};
use serde_json::Value;
use workspace_tests::golden::{assert_ranks_match, assert_scene_matches};

fn fixture() -> PathBuf {
    workspace_tests::fross_fixture()
}

fn reference(name: &str) -> Value {
    let text = std::fs::read_to_string(fixture().join("reference").join(name))
        .expect("reference file of the fixture");
    serde_json::from_str(&text).expect("reference JSON")
}

/// The published code's settings, its sample-count bug included.
fn fross_args(hellinger: f64, out: PathBuf) -> FrossConfig {
    FrossConfig {
        hellinger,
        sample_count: ::fross::SampleCountMode::Published,
        ..FrossConfig::new(fixture(), out)
    }
}

fn f(v: &Value) -> f64 {
    v.as_f64().expect("a number")
}

fn check_predictions(hellinger: f64, reference_name: &str) -> PathBuf {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.keep().join("predictions.json");
    check_predictions_of(&fross_args(hellinger, out), reference_name)
}

/// Runs `args` and compares its predictions with `reference/<reference_name>`.
fn check_predictions_of(args: &FrossConfig, reference_name: &str) -> PathBuf {
    let out = args.out.clone();
    fross::run(args).expect("fross runs on the fixture");
    let predictions = schema::predictions::Predictions::read(&out).expect("predictions read back");
    let reference = reference(reference_name);
    assert_eq!(predictions.scenes.len(), 2);
    for scene in &predictions.scenes {
        assert_scene_matches(scene, &reference["scenes"][&scene.scene]);
    }
    out
}

fn check_eval(predictions: PathBuf, reference_name: &str) {
    let evaluation = eval::compute(&EvalConfig {
        json: true,
        ..EvalConfig::new(fixture(), predictions)
    })
    .expect("eval runs on the fixture");
    let ours = eval::json_report(&evaluation);
    let theirs = reference(reference_name);
    for key in [
        "object_recall_at_1",
        "predicate_recall_at_1",
        "relationship_recall_at_1",
    ] {
        assert_eq!(f(&ours[key]), f(&theirs[key]), "{key}");
    }
    // evaluate.py rounds the per-class values and their means to 3 decimals with Python's
    // round() (ties to even on the exact binary value, as Rust's formatting does: 0.5625 -> 0.562).
    let round = |v: f64| format!("{v:.3}").parse::<f64>().expect("formatted float");
    for key in ["object_mean_per_class", "predicate_mean_per_class"] {
        assert_eq!(round(f(&ours[key])), f(&theirs[key]), "{key}");
    }
    for key in ["object_per_class", "predicate_per_class"] {
        let o = ours[key].as_object().expect("per class");
        let t = theirs[key].as_object().expect("per class");
        assert_eq!(
            o.keys().collect::<Vec<_>>(),
            t.keys().collect::<Vec<_>>(),
            "{key}"
        );
        for (name, value) in t {
            assert_eq!(round(f(&o[name])), f(value), "{key}.{name}");
        }
    }
    assert_eq!(ours["gt_counts"], theirs["gt_counts"]);
    assert_ranks_match(&ours, &theirs);
    // The published figures quoted in the fixture README, at 0.85.
    if reference_name == "eval_hell0.85.json" {
        assert_eq!(f(&ours["object_recall_at_1"]), 29.0 / 34.0);
        assert_eq!(f(&ours["predicate_recall_at_1"]), 27.0 / 38.0);
        assert_eq!(f(&ours["relationship_recall_at_1"]), 27.0 / 38.0);
    }
    let text = eval::text_report(&evaluation);
    assert!(
        text.contains("Rel.    Obj.    Pred.   Obj.    Pred."),
        "{text}"
    );
}

#[test]
fn golden_fixture_at_hellinger_085() {
    let predictions = check_predictions(0.85, "fross_hell0.85.json");
    check_eval(predictions, "eval_hell0.85.json");
}

#[test]
fn golden_fixture_at_hellinger_07() {
    let predictions = check_predictions(0.7, "fross_hell0.7.json");
    check_eval(predictions, "eval_hell0.7.json");
}

#[test]
fn the_fixed_slot_zero_rule_changes_the_fixture_result() {
    // Without the published quirk the first scene's table merges at frame 1 (Hellinger 0.59):
    // the reference cannot be reproduced, which is why `published` is the default.
    let mut args = fross_args(0.85, PathBuf::from("unused.json"));
    args.lone_slot_zero = ::fross::LoneSlotZero::Fixed;
    let (predictions, _) = fross::compute(&args).expect("fross runs");
    let room = &predictions.scenes[0];
    let reference = reference("fross_hell0.85.json");
    let expected = reference["scenes"]["synth_room"]["objects"]
        .as_array()
        .expect("objects");
    let classes: Vec<u64> = room.nodes.iter().map(|n| u64::from(n.class)).collect();
    let expected: Vec<u64> = expected
        .iter()
        .map(|o| o["class"].as_u64().expect("c"))
        .collect();
    assert_ne!(classes, expected);
}

/// The published keyframe runs (`reference/kf/`): `main.py --use_gt_sg` with
/// `keyframes_options` as recorded in each file, Hellinger 0.85.
fn check_keyframes(
    strategy: KeyframeStrategy,
    name: &str,
    frames_and_keyframes: (u64, u64),
) -> PathBuf {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut args = fross_args(0.85, dir.keep().join("predictions.json"));
    args.keyframes = strategy;
    let reference = reference(&format!("kf/fross_{name}.json"));
    let options = &reference["keyframes_options"];
    assert_eq!(options["kf_strategy"], strategy.name());
    assert_eq!(
        (
            reference["frames"].as_u64().expect("frames"),
            reference["keyframes"].as_u64().expect("keyframes")
        ),
        frames_and_keyframes
    );
    let out = check_predictions_of(&args, &format!("kf/fross_{name}.json"));
    let predictions = schema::predictions::Predictions::read(&out).expect("read back");
    assert_eq!(
        (predictions.frame_count, predictions.keyframe_count),
        frames_and_keyframes,
        "frames and keyframes (main.py's \"Number of frames: .., keyframes: ..\")"
    );
    assert_eq!(predictions.options.keyframes.strategy, strategy.name());
    out
}

#[test]
fn published_periodic_keyframes_every_4th_frame() {
    // 40 of 160 frames; relationship recall 0.3684 (fixture README).
    let out = check_keyframes(
        KeyframeStrategy::Periodic { interval: 4 },
        "periodic4",
        (160, 40),
    );
    check_eval(out, "kf/eval_periodic4.json");
    let theirs = reference("kf/eval_periodic4.json");
    assert!((f(&theirs["relationship_recall_at_1"]) - 0.3684).abs() < 5e-5);
}

#[test]
fn published_spatial_keyframes() {
    // --kf_translation 0.2 --kf_rotation 0.1: 92 keyframes, relationship recall 0.6579.
    let out = check_keyframes(
        KeyframeStrategy::Spatial {
            translation: 0.2,
            rotation: 0.1,
        },
        "spatial",
        (160, 92),
    );
    check_eval(out, "kf/eval_spatial.json");
    let theirs = reference("kf/eval_spatial.json");
    assert!((f(&theirs["relationship_recall_at_1"]) - 0.6579).abs() < 5e-5);
}

#[test]
fn published_dynamic_keyframes() {
    // --kf_translation 0.2 --kf_rotation 0.1 --kf_iou_thresh 0.5: 95 keyframes, relationship
    // recall 0.6579.
    let out = check_keyframes(
        KeyframeStrategy::Dynamic {
            translation: 0.2,
            rotation: 0.1,
            iou_threshold: 0.5,
        },
        "dynamic",
        (160, 95),
    );
    check_eval(out, "kf/eval_dynamic.json");
    let theirs = reference("kf/eval_dynamic.json");
    assert!((f(&theirs["relationship_recall_at_1"]) - 0.6579).abs() < 5e-5);
}
