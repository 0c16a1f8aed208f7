//! The SLAM path end to end on the fixture dataset (two generated scenes, 80 frames each at 192 x
//! 144): `slam export`, `slam simulate` with lost frames, `slam import` under each `--lost`
//! policy, `fross --gt-2dsg --slam-poses`, `eval` and `slam error`, beside the same run on the
//! ground-truth poses.

use std::path::Path;

use replica_ssg::cli::{Cli, Command};
use replica_ssg::commands::fross::RunSummary;
use workspace_tests::{error_text, fixture_dataset, read_json, run_cli};

/// Runs `fross` and `eval` through the library (same parsing as the command line); returns the
/// run summary and `(relationship, object, predicate)` recall.
fn fross_eval(root: &str, slam: bool, out: &str) -> (RunSummary, [f64; 3]) {
    let mut line = vec![
        "replica-ssg",
        "fross",
        "--dataset",
        root,
        "--split",
        "test",
        "--gt-2dsg",
        "--out",
        out,
    ];
    if slam {
        line.push("--slam-poses");
    }
    let Command::Fross(args) = <Cli as clap::Parser>::parse_from(&line).command else {
        panic!("fross parsed as another command");
    };
    let config: replica_ssg::commands::fross::FrossConfig = args.try_into().expect("fross config");
    let (predictions, summary) = replica_ssg::commands::fross::compute(&config).expect("fross");
    predictions
        .write(Path::new(out))
        .expect("write predictions");
    let eval_line = [
        "replica-ssg",
        "eval",
        "--dataset",
        root,
        "--split",
        "test",
        "--predictions",
        out,
    ];
    let Command::Eval(eval_args) = <Cli as clap::Parser>::parse_from(eval_line).command else {
        panic!("eval parsed as another command");
    };
    let eval_config: replica_ssg::commands::eval::EvalConfig =
        eval_args.try_into().expect("eval config");
    let r = replica_ssg::commands::eval::compute(&eval_config)
        .expect("eval")
        .report;
    (
        summary,
        [
            r.relationship_recall(),
            r.object_recall(),
            r.predicate_recall(),
        ],
    )
}

fn simulate(root: &str, scene: &str, extra: &[&str]) {
    let mut line = vec![
        "slam",
        "simulate",
        "--dataset",
        root,
        "--scene",
        scene,
        "--seed",
        "5",
    ];
    line.extend_from_slice(extra);
    run_cli(line).expect("slam simulate");
}

fn import(
    root: &str,
    scene: &str,
    policy: &str,
    anchor: &str,
) -> anyhow::Result<std::process::ExitCode> {
    let trajectory = Path::new(root)
        .join("data")
        .join(scene)
        .join("CameraTrajectory.txt");
    workspace_tests::slam_import(
        root,
        scene,
        &trajectory,
        &["--lost", policy, "--anchor", anchor],
    )
}

fn slam_pose(root: &str, scene: &str, frame: usize) -> std::path::PathBuf {
    Path::new(root)
        .join("data")
        .join(scene)
        .join("sequence")
        .join(format!("frame-{frame:06}.slam.pose.txt"))
}

#[test]
fn simulated_slam_through_import_fross_eval_and_error() {
    let dataset = fixture_dataset().expect("fixture copy");
    let root = dataset.path().display().to_string();
    let out = |name: &str| dataset.path().join(name).display().to_string();
    run_cli(["export-2dsg", "--dataset", &root]).expect("export-2dsg");
    run_cli(["slam", "export", "--dataset", &root]).expect("slam export");
    let (gt_summary, gt_recall) = fross_eval(&root, false, &out("gt.json"));
    assert_eq!(gt_summary.slam_skipped, None);

    // synth_room loses frames 20..30 in the middle; synth_office the first 5 (ORB-SLAM3's world
    // is then frame 5's camera: --anchor first-tracked).
    simulate(&root, "synth_room", &["--lost", "20..30"]);
    simulate(
        &root,
        "synth_office",
        &["--lost", "..5", "--lost", "70..=72"],
    );

    // --lost error, the published behaviour, refuses.
    let error = error_text(import(&root, "synth_room", "error", "first-frame"));
    assert!(
        error.contains("no pose for 10 of the 80 frames of scene synth_room"),
        "{error}"
    );
    assert!(error.contains("first lost: frame 20"), "{error}");
    assert!(
        !slam_pose(&root, "synth_room", 0).exists(),
        "nothing written on error"
    );

    // --lost skip: no pose for the lost frames, fross does not fuse them.
    import(&root, "synth_room", "skip", "first-frame").expect("import skip");
    import(&root, "synth_office", "skip", "first-tracked").expect("import skip");
    assert!(!slam_pose(&root, "synth_room", 25).exists());
    assert!(slam_pose(&root, "synth_room", 30).exists());
    let record =
        read_json(&dataset.path().join("data/synth_office/slam_import.json")).expect("record");
    assert_eq!(
        record["lost"],
        serde_json::json!([0, 1, 2, 3, 4, 70, 71, 72])
    );
    let (skip_summary, skip_recall) = fross_eval(&root, true, &out("skip.json"));
    assert_eq!(skip_summary.slam_skipped, Some(18));
    assert_eq!(skip_summary.slam_held, 0);
    assert_eq!(skip_summary.frames, gt_summary.frames - 18);
    let predictions = read_json(Path::new(&out("skip.json"))).expect("predictions");
    assert_eq!(predictions["poses"], "slam");

    // slam error: the lost frames are left out; the drift is there but small.
    let Command::Slam(slam_args) = <Cli as clap::Parser>::parse_from([
        "replica-ssg",
        "slam",
        "error",
        "--dataset",
        &root,
        "--align",
        "se3",
    ])
    .command
    else {
        panic!("slam parsed as another command");
    };
    let replica_ssg::commands::slam::SlamConfig::Error(config) =
        slam_args.try_into().expect("config")
    else {
        panic!("not slam error");
    };
    let room =
        replica_ssg::commands::slam::error::scene_error(&config, "synth_room").expect("error");
    assert_eq!((room.tracked, room.frames), (70, 80));
    assert!(
        room.ate.rmse > 1e-4 && room.ate.rmse < 0.2,
        "{:?}",
        room.ate
    );
    run_cli(["slam", "error", "--dataset", &root, "--json"]).expect("slam error --json");

    // --lost hold: every frame has a pose; the lost ones are fused with a held pose.
    import(&root, "synth_room", "hold", "first-frame").expect("import hold");
    import(&root, "synth_office", "hold", "first-tracked").expect("import hold");
    assert_eq!(
        std::fs::read(slam_pose(&root, "synth_room", 25)).expect("held"),
        std::fs::read(slam_pose(&root, "synth_room", 19)).expect("last tracked")
    );
    assert_eq!(
        std::fs::read(slam_pose(&root, "synth_office", 0)).expect("held"),
        std::fs::read(slam_pose(&root, "synth_office", 5)).expect("first tracked")
    );
    let (hold_summary, hold_recall) = fross_eval(&root, true, &out("hold.json"));
    assert_eq!(hold_summary.slam_skipped, Some(0));
    assert_eq!(hold_summary.slam_held, 18);
    assert_eq!(hold_summary.frames, gt_summary.frames);

    // A noiseless simulation: the imported poses equal the ground truth to the 1e-9 of the
    // trajectory's `%.9f`, the unaligned ATE is below 1e-6 m, and FROSS gives the same recalls.
    for scene in ["synth_room", "synth_office"] {
        simulate(
            &root,
            scene,
            &[
                "--drift",
                "0",
                "--rot-drift",
                "0",
                "--noise",
                "0",
                "--rot-noise",
                "0",
            ],
        );
        import(&root, scene, "error", "first-frame").expect("import");
    }
    let config = replica_ssg::commands::slam::error::ErrorConfig {
        align: replica_ssg::commands::slam::error::AlignArg::None,
        ..config
    };
    for scene in ["synth_room", "synth_office"] {
        let exact = replica_ssg::commands::slam::error::scene_error(&config, scene).expect("error");
        assert!(exact.ate.max < 1e-6, "{scene}: {:?}", exact.ate);
    }
    let (_, exact_recall) = fross_eval(&root, true, &out("exact.json"));
    assert_eq!(exact_recall, gt_recall);

    println!(
        "recalls (rel, obj, pred): gt poses {gt_recall:?}, slam skip {skip_recall:?}, slam hold {hold_recall:?}"
    );
}

/// `slam import` without `slam export` first, and a trajectory whose timestamps match no frame.
#[test]
fn import_errors_name_the_file() {
    let dataset = fixture_dataset().expect("fixture copy");
    let root = dataset.path().display().to_string();
    let trajectory = dataset.path().join("CameraTrajectory.txt");
    std::fs::write(
        &trajectory,
        "0.000000 0 0 0 0 0 0 1\n0.516000 0 0 0 0 0 0 1\n",
    )
    .expect("write");
    let t = trajectory.display().to_string();
    let line = [
        "slam",
        "import",
        "--dataset",
        &root,
        "--scene",
        "synth_room",
        "--trajectory",
        &t,
    ];
    let error = error_text(run_cli(line));
    assert!(
        error.contains("synth_room/association.txt: missing"),
        "{error}"
    );
    run_cli([
        "slam",
        "export",
        "--dataset",
        &root,
        "--scene",
        "synth_room",
    ])
    .expect("export");
    let error = error_text(run_cli(line));
    assert!(
        error.contains("pose 2 (timestamp 0.516000): expected the timestamp of a frame"),
        "{error}"
    );
}
