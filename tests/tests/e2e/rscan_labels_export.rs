//! `labels 3dssg-to-scannet` and `export-2dsg --label-set scannet20` on the fixture
//! `tests/fixtures/3rscan/input` (two scans written by `synth --format 3rscan` + `render-3rscan`,
//! raw frames replaced by 1 x 1 JPEGs, one `visibility.txt` emptied and one given an extra first
//! row so that its lines no longer pair with `bb.txt`'s). The expected files in
//! `tests/fixtures/3rscan/expected/` were written by the published `relationship2scannet.py` and
//! `boxes2coco.py --label_categories scannet` (FROSS 645153b) run on the same input in a scratch
//! Python environment; ours must be byte-identical.

use std::path::{Path, PathBuf};

use clap::Parser as _;

fn fixture() -> PathBuf {
    workspace_tests::tests_dir().join("fixtures/3rscan")
}

fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("mkdir");
    for entry in std::fs::read_dir(from).expect("read dir") {
        let entry = entry.expect("entry");
        let target = to.join(entry.file_name());
        if entry.path().is_dir() {
            copy_tree(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).expect("copy");
        }
    }
}

fn run(argv: &[&str]) {
    let cli = replica_ssg::cli::Cli::try_parse_from(argv).expect("arguments parse");
    replica_ssg::run(cli).expect("command runs");
}

#[test]
fn relationships20_and_2dsg20_equal_the_published_scripts() {
    let root = tempfile::tempdir().expect("temp dir");
    copy_tree(&fixture().join("input"), root.path());
    let path = root.path().to_str().expect("utf-8");
    run(&[
        "replica-ssg",
        "labels",
        "3dssg-to-scannet",
        "--dataset",
        path,
    ]);
    run(&[
        "replica-ssg",
        "export-2dsg",
        "--dataset",
        path,
        "--label-set",
        "scannet20",
    ]);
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
    copy_tree(&fixture().join("input"), root.path());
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
