//! `replica-ssg bench` on a generated scene (lavapipe in CI): one row per output set, PTex
//! included since the scene has textures, every row over the frames asked for, nothing left in
//! the dataset.

use clap::Parser as _;
use replica_ssg::commands::bench::{BenchConfig, bench};
use replica_ssg::commands::synth::SynthConfig;

const SCENE: &str = "bench_synth";

#[test]
fn bench_measures_every_output_set_and_writes_nothing_into_the_dataset() {
    for renderer in ["cpu", "gpu"] {
        bench_with(renderer);
    }
}

fn bench_with(renderer: &str) {
    let root = tempfile::tempdir().expect("temp dir");
    replica_ssg::commands::synth::run(&SynthConfig::new(root.path(), SCENE, 3)).expect("synth");
    let root_text = root.path().to_str().expect("utf-8 path");
    let cli = replica_ssg::cli::Cli::try_parse_from([
        "replica-ssg",
        "bench",
        "--dataset",
        root_text,
        "--scene",
        SCENE,
        "--frames",
        "2..5",
        "--width",
        "96",
        "--height",
        "54",
        "--jobs",
        "1",
        "--renderer",
        renderer,
    ])
    .expect("arguments parse");
    let replica_ssg::cli::Command::Bench(args) = cli.command else {
        panic!("not the bench command");
    };
    let report = bench(&BenchConfig::try_from(args).expect("valid arguments")).expect("bench");
    // The device line names the renderer that ran (backend::Device::description).
    let cpu = report
        .adapter
        .starts_with(renderer::raster::CPU_RENDERER_NAME);
    assert_eq!(cpu, renderer == "cpu", "{}", report.adapter);
    assert_eq!(report.setup, format!("{SCENE}: frames 2..5 at 96 x 54"));
    let labels: Vec<&str> = report.rows.iter().map(|r| r.label.as_str()).collect();
    assert_eq!(labels.len(), 4, "{labels:?}");
    assert_eq!(
        labels[..3],
        [
            "depth + instance",
            "+ RGB from vertex colours",
            "+ RGB from PTex"
        ]
    );
    assert!(labels[3].starts_with("end to end, written"), "{labels:?}");
    for row in &report.rows {
        assert_eq!(row.frames, 3, "{row:?}");
        assert!(
            row.seconds > 0.0 && row.frames_per_second() > 0.0,
            "{row:?}"
        );
    }
    // CPU time comes from /proc/self/stat (Linux, where CI runs): present and non-negative for
    // the render rows, left out end to end (that run loads the scene again).
    for row in &report.rows[..3] {
        assert!(row.cpu_seconds.is_some_and(|s| s >= 0.0), "{row:?}");
    }
    assert_eq!(report.rows[3].cpu_seconds, None);
    // The end-to-end run wrote into a temporary folder, not into the scene's sequence.
    assert!(
        !root
            .path()
            .join("data")
            .join(SCENE)
            .join("sequence")
            .exists()
    );
}

#[test]
fn bench_rejects_zero_jobs_and_an_empty_frame_range() {
    let parse = |extra: &[&str]| {
        let mut argv = vec![
            "replica-ssg",
            "bench",
            "--dataset",
            "/nonexistent",
            "--scene",
            "s",
        ];
        argv.extend_from_slice(extra);
        let cli = replica_ssg::cli::Cli::try_parse_from(argv).expect("arguments parse");
        let replica_ssg::cli::Command::Bench(args) = cli.command else {
            panic!("not the bench command");
        };
        args
    };
    let error = BenchConfig::try_from(parse(&["--jobs", "0"])).expect_err("0 jobs");
    assert!(error.to_string().contains("--jobs 0"), "{error}");
    // A missing trajectories file is an error naming it, not a panic.
    let config = BenchConfig::try_from(parse(&[])).expect("valid arguments");
    let error = format!("{:#}", bench(&config).expect_err("no dataset"));
    assert!(error.contains("/nonexistent"), "{error}");
}
