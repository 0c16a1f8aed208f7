//! `labels 3dssg-to-scannet` and `export-2dsg --label-set scannet20` on the fixture
//! `tests/fixtures/3rscan/input` (two scans written by `synth --format 3rscan` + `render-3rscan`,
//! raw frames replaced by 1 x 1 JPEGs, one `visibility.txt` emptied and one given an extra first
//! row so that its lines no longer pair with `bb.txt`'s). The expected files in
//! `tests/fixtures/3rscan/expected/` were written by the published `relationship2scannet.py` and
//! `boxes2coco.py --label_categories scannet` (FROSS 645153b) run on the same input in a scratch
//! Python environment; ours must be byte-identical.
//!
//! `fross --label-categories scannet` and `eval --label-categories scannet` on
//! `tests/fixtures/3rscan/fross/input` (two generated scans, 8 frames each) against the published
//! `Merging/main.py --use_gt_sg` and `Merging/evaluate.py --label_categories scannet` (FROSS
//! 645153b) run on the same root: `tests/fixtures/3rscan/fross/published/`, produced as that
//! folder's README says (`tests/fixtures/3rscan/README.md`).

use std::path::PathBuf;

use clap::Parser as _;
use replica_ssg::commands::eval::{self, EvalConfig};
use schema::LabelCategories;
use workspace_tests::golden::{assert_ranks_match, assert_scene_matches};

fn fixture() -> PathBuf {
    workspace_tests::tests_dir().join("fixtures/3rscan")
}

fn run(argv: &[&str]) {
    let cli = replica_ssg::cli::Cli::try_parse_from(argv).expect("arguments parse");
    replica_ssg::run(cli).expect("command runs");
}

#[test]
fn relationships20_and_2dsg20_equal_the_published_scripts() {
    let root = tempfile::tempdir().expect("temp dir");
    workspace_tests::copy_tree(&fixture().join("input"), root.path(), &|_| true)
        .expect("fixture copy");
    let path = root.path().to_str().expect("utf-8");
    workspace_tests::scannet_labels_and_export(path).expect("labels and export-2dsg");
    let expected = fixture().join("expected");
    for (ours, theirs) in [
        ("3DSSG_subset/relationships20.json", "relationships20.json"),
        ("2DSG20/train.json", "2DSG20/train.json"),
        ("2DSG20/val.json", "2DSG20/val.json"),
        ("2DSG20/test.json", "2DSG20/test.json"),
        ("2DSG20/rel.json", "2DSG20/rel.json"),
    ] {
        let ours_text = std::fs::read_to_string(root.path().join(ours)).expect("ours");
        let theirs_text = std::fs::read_to_string(expected.join(theirs)).expect("theirs");
        assert_eq!(ours_text, theirs_text, "{ours}");
    }
}

#[test]
fn a_label_missing_from_the_mapping_is_an_error_naming_it() {
    let root = tempfile::tempdir().expect("temp dir");
    workspace_tests::copy_tree(&fixture().join("input"), root.path(), &|_| true)
        .expect("fixture copy");
    let objects = root.path().join("3DSSG/objects.json");
    let text = std::fs::read_to_string(&objects).expect("objects");
    std::fs::write(
        &objects,
        text.replacen("\"label\": \"chair\"", "\"label\": \"no such class\"", 1),
    )
    .expect("write");
    let cli = replica_ssg::cli::Cli::try_parse_from([
        "replica-ssg",
        "labels",
        "3dssg-to-scannet",
        "--dataset",
        root.path().to_str().expect("utf-8"),
    ])
    .expect("parse");
    let message = format!("{:#}", replica_ssg::run(cli).expect_err("fails"));
    assert!(
        message.contains("no such class") && message.contains("3DSSG2NYUv2"),
        "{message}"
    );
}

fn fross_fixture() -> PathBuf {
    fixture().join("fross")
}

fn published(name: &str) -> serde_json::Value {
    let text = std::fs::read_to_string(fross_fixture().join("published").join(name))
        .expect("published output of the fixture");
    serde_json::from_str(&text).expect("JSON")
}

fn number(v: &serde_json::Value) -> f64 {
    v.as_f64().expect("a number")
}

/// Runs `fross` and `eval` through the command line on a copy of the fixture and compares them
/// with the published outputs at `hellinger`: graphs (classes, point counts, means, covariances,
/// points in slot order; edges with their raw predicate counts) and evaluation (the three
/// recalls and the per-class recalls exactly, every ground-truth object's and triplet's rank).
fn check_against_published(hellinger: &str) {
    let root = tempfile::tempdir().expect("temp dir");
    workspace_tests::copy_tree(&fross_fixture().join("input"), root.path(), &|_| true)
        .expect("fixture copy");
    let path = root.path().to_str().expect("utf-8");
    let predictions = root.path().join("predictions.json");
    run(&[
        "replica-ssg",
        "fross",
        "--dataset",
        path,
        "--split",
        "test",
        "--gt-2dsg",
        "--label-categories",
        "scannet",
        "--sample-count",
        "published",
        "--hellinger",
        hellinger,
        "--no-progress",
        "--out",
        predictions.to_str().expect("utf-8"),
    ]);
    let ours = schema::predictions::Predictions::read(&predictions).expect("predictions");
    let theirs = published(&format!("fross_hell{hellinger}.json"));
    assert_eq!(
        ours.scenes
            .iter()
            .map(|s| s.scene.as_str())
            .collect::<Vec<_>>(),
        ["scan-a", "scan-b"]
    );
    for scene in &ours.scenes {
        assert_scene_matches(scene, &theirs["scenes"][&scene.scene]);
    }

    let mut config = EvalConfig::new(root.path(), &predictions);
    config.label_categories = LabelCategories::Scannet;
    let ours = eval::json_report(&eval::compute(&config).expect("eval"));
    let theirs = published(&format!("eval_hell{hellinger}.json"));
    // The recalls recorded from evaluate.py's ranks are the ones it printed (Object, Predicate,
    // Relationship, in that order, full precision).
    let stdout = theirs["stdout"].as_str().expect("stdout");
    let printed: Vec<f64> = stdout
        .lines()
        .filter_map(|l| l.trim().strip_prefix("Recall@1: "))
        .map(|v| v.parse().expect("a printed recall"))
        .collect();
    assert_eq!(
        printed,
        [
            number(&theirs["object_recall_at_1"]),
            number(&theirs["predicate_recall_at_1"]),
            number(&theirs["relationship_recall_at_1"]),
        ]
    );
    for key in [
        "object_recall_at_1",
        "predicate_recall_at_1",
        "relationship_recall_at_1",
        "object_mean_per_class",
        "predicate_mean_per_class",
    ] {
        assert_eq!(number(&ours[key]), number(&theirs[key]), "{key}");
    }
    for key in ["object_per_class", "predicate_per_class"] {
        let (o, t) = (
            ours[key].as_object().expect("per class"),
            theirs[key].as_object().expect("per class"),
        );
        assert_eq!(
            o.keys().collect::<Vec<_>>(),
            t.keys().collect::<Vec<_>>(),
            "{key}"
        );
        for (name, value) in t {
            assert_eq!(number(&o[name]), number(value), "{key}.{name}");
        }
    }
    assert_ranks_match(&ours, &theirs);
}

#[test]
fn fross_and_eval_on_3dssg_equal_the_published_code_at_hellinger_085() {
    check_against_published("0.85");
    // The published evaluate.py's figures on this fixture: 50 ground-truth triplets (25 per
    // scan), 10 recalled; 28 objects (14 per scan), 18 matched with their class.
    let theirs = published("eval_hell0.85.json");
    assert_eq!(number(&theirs["relationship_recall_at_1"]), 10.0 / 50.0);
    assert_eq!(number(&theirs["object_recall_at_1"]), 18.0 / 28.0);
}

#[test]
fn fross_and_eval_on_3dssg_equal_the_published_code_at_hellinger_07() {
    check_against_published("0.7");
}

#[test]
fn kim_on_3rscan_needs_colour_frames_of_the_rendered_size() {
    // The fixture's raw colour frames are 1 x 1 JPEGs: Kim's merger names the file (frames are
    // read in parallel: any of the first scan's) and the size it needs (the portrait rendered
    // depth, 540 x 960).
    let root = tempfile::tempdir().expect("temp dir");
    workspace_tests::copy_tree(&fross_fixture().join("input"), root.path(), &|_| true)
        .expect("fixture copy");
    let cli = replica_ssg::cli::Cli::try_parse_from([
        "replica-ssg",
        "fross",
        "--dataset",
        root.path().to_str().expect("utf-8"),
        "--split",
        "test",
        "--gt-2dsg",
        "--label-categories",
        "scannet",
        "--merger",
        "kim",
        "--no-progress",
        "--out",
        root.path().join("kim.json").to_str().expect("utf-8"),
    ])
    .expect("parse");
    let message = format!("{:#}", replica_ssg::run(cli).expect_err("fails"));
    assert!(
        message.contains("scan-a/sequence/frame-0000")
            && message.contains(".color.jpg")
            && message.contains("1 x 1")
            && message.contains("540 x 960"),
        "{message}"
    );
}
