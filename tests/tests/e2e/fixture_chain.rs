//! The command line on the golden fixture dataset: `export-2dsg` reproduces the published
//! `2DSG/` files byte for byte.

use workspace_tests::{
    exported_fixture, fixture_dataset, fross_fixture, fross_test_split, run_cli,
};

#[test]
fn export_2dsg_reproduces_the_published_files() {
    let dataset = fixture_dataset().expect("fixture copy");
    let root = dataset.path().display().to_string();
    run_cli(["export-2dsg", "--dataset", &root]).expect("export-2dsg");
    for name in ["train.json", "val.json", "test.json", "rel.json"] {
        let ours = std::fs::read(dataset.path().join("2DSG").join(name)).expect("written");
        let published = std::fs::read(fross_fixture().join("2DSG").join(name)).expect("fixture");
        assert!(
            ours == published,
            "2DSG/{name} differs from the published file"
        );
    }
}

/// The published pipeline end to end on the fixture through the command line: `export-2dsg`,
/// then `fross --gt-2dsg` with the published sample count (the fixture hits the published
/// sample-count bug), then `eval`: the recalls and every object's and triplet's rank are those
/// of the published `evaluate.py` (`reference/eval_hell0.85.json`, threshold 0.85).
#[test]
fn export_fross_eval_reproduce_the_published_evaluation_at_0_85() {
    check_published_evaluation("0.85", "reference/eval_hell0.85.json");
}

/// As above at the Hellinger threshold 0.7 (`reference/eval_hell0.7.json`).
#[test]
fn export_fross_eval_reproduce_the_published_evaluation_at_0_7() {
    check_published_evaluation("0.7", "reference/eval_hell0.7.json");
}

fn check_published_evaluation(hellinger: &str, reference_file: &str) {
    use std::collections::HashMap;

    use replica_ssg::cli::{Cli, Command};
    use workspace_tests::read_json;

    let (dataset, root) = exported_fixture().expect("fixture copy with 2DSG/");
    let predictions = dataset.path().join("fross_test.json");
    let options = [
        "--gt-2dsg",
        "--sample-count",
        "published",
        "--hellinger",
        hellinger,
    ];
    fross_test_split(&root, &options, &predictions).expect("fross");
    let predictions = predictions.display().to_string();
    let eval_line = [
        "replica-ssg",
        "eval",
        "--dataset",
        &root,
        "--split",
        "test",
        "--predictions",
        &predictions,
    ];
    let Command::Eval(eval_args) = <Cli as clap::Parser>::parse_from(eval_line).command else {
        panic!("eval parsed as another command");
    };
    run_cli(&eval_line[1..]).expect("eval prints its table");
    let eval_config = replica_ssg::commands::eval::EvalConfig::try_from(eval_args).expect("valid");
    let evaluation = replica_ssg::commands::eval::compute(&eval_config).expect("eval");
    let report = &evaluation.report;

    let reference = read_json(&fross_fixture().join(reference_file)).expect("reference");
    let number = |key: &str| reference[key].as_f64().expect("number");
    assert_eq!(report.object_recall(), number("object_recall_at_1"));
    assert_eq!(report.predicate_recall(), number("predicate_recall_at_1"));
    assert_eq!(
        report.relationship_recall(),
        number("relationship_recall_at_1")
    );
    // The reference rounds the class means to 3 decimals.
    assert!((report.mean_object_recall() - number("object_mean_per_class")).abs() < 5e-4);
    assert!((report.mean_predicate_recall() - number("predicate_mean_per_class")).abs() < 5e-4);

    let object_ranks: HashMap<(String, u64), u64> = reference["ranks"]["objects"]
        .as_array()
        .expect("objects")
        .iter()
        .map(|o| {
            let scan = o["scan"].as_str().expect("scan").to_owned();
            (
                (scan, o["id"].as_u64().expect("id")),
                o["rank"].as_u64().expect("rank"),
            )
        })
        .collect();
    assert_eq!(report.objects.len(), object_ranks.len());
    for object in &report.objects {
        let key = (
            evaluation.scenes[object.scene].clone(),
            u64::from(object.id),
        );
        assert_eq!(
            Some(&(object.rank as u64)),
            object_ranks.get(&key),
            "object {key:?}"
        );
    }
    let triplet_ranks: Vec<((String, u64, u64), u64)> = reference["ranks"]["relationships"]
        .as_array()
        .expect("relationships")
        .iter()
        .map(|t| {
            let scan = t["scan"].as_str().expect("scan").to_owned();
            let key = (
                scan,
                t["subject_id"].as_u64().expect("subject"),
                t["object_id"].as_u64().expect("object"),
            );
            (key, t["predicate_rank"].as_u64().expect("rank"))
        })
        .collect();
    assert_eq!(report.triplets.len(), triplet_ranks.len());
    for (triplet, (key, rank)) in report.triplets.iter().zip(&triplet_ranks) {
        let ours = (
            evaluation.scenes[triplet.scene].clone(),
            u64::from(triplet.subject_id),
            u64::from(triplet.object_id),
        );
        assert_eq!(&ours, key);
        assert_eq!(triplet.predicate_rank as u64, *rank, "triplet {key:?}");
    }
    // `--explain`: one diagnosis per triplet, recalled exactly where the published evaluation
    // counts a relationship hit (its `relationship_recall_at_1` over the fixture's triplets).
    let mut explain_line = eval_line.to_vec();
    explain_line.push("--explain");
    let Command::Eval(explain_args) = <Cli as clap::Parser>::parse_from(&explain_line).command
    else {
        panic!("eval parsed as another command");
    };
    run_cli(&explain_line[1..]).expect("eval --explain prints the missed relationships");
    let explain_config =
        replica_ssg::commands::eval::EvalConfig::try_from(explain_args).expect("valid");
    assert!(explain_config.explain);
    let explained = replica_ssg::commands::eval::compute(&explain_config).expect("eval");
    assert_eq!(explained.diagnoses.len(), report.triplets.len());
    for (t, d) in report.triplets.iter().zip(&explained.diagnoses) {
        assert_eq!(t.relationship_hit(), d.is_recalled(), "{t:?}: {d:?}");
    }
    let total = triplet_ranks.len();
    let hits = (number("relationship_recall_at_1") * total as f64).round() as usize;
    let text = replica_ssg::commands::eval::missed_report(&explained);
    assert!(
        text.starts_with(&format!(
            "Missed relationships: {} of {total}\n",
            total - hits
        )),
        "{text}"
    );
    assert_eq!(text.lines().count(), 1 + total - hits);
}
